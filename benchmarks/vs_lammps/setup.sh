#!/usr/bin/env bash
# Makes benchmarks/vs_lammps/.venv (git-ignored) with LAMMPS from PyPI (the `lammps[mpi]` wheel,
# which brings MPICH and its mpiexec) and checks that the wheel has what the benchmark uses:
# atom style bpm/sphere, bond style bpm/rotational, pair style granular, fix nve/bpm/sphere.
# floes is not installed here: run.py runs floes with the Python that runs run.py (the installed
# floes package) and LAMMPS with this environment's Python, in separate processes.
#
#     bash benchmarks/vs_lammps/setup.sh && python benchmarks/vs_lammps/run.py
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "lammps[mpi]==2025.7.22.4.0" numpy
# The wheel's liblammps needs the mpich wheel's libmpi.so.12 (in .venv/lib): run.py sets
# LD_LIBRARY_PATH the same way.
export LD_LIBRARY_PATH="$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
lmp="$("$venv/bin/python" -c 'import os, lammps; print(os.path.join(os.path.dirname(lammps.__file__), "lmp"))')"
[ -x "$venv/bin/mpiexec" ] || { echo "setup.sh: no mpiexec in $venv/bin (the mpich wheel)" >&2; exit 1; }
help="$("$lmp" -h)"
# the style tables of `lmp -h` list names separated by blanks
for style in bpm/sphere bpm/rotational granular nve/bpm/sphere; do
    grep -qE "(^| )$style( |$)" <<<"$help" || { echo "setup.sh: this LAMMPS lacks style $style" >&2; exit 1; }
done
grep -E "^Large-scale|^MPI v" <<<"$help"
echo "setup.sh: ready ($venv)"
