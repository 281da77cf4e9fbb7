"""Studies: parameter sweeps of a case file, run on Dask from one machine to a cluster
(docs/studies.md).

- :class:`Study` (``floes.Study``): ``Study.from_toml("study.toml").run(out="DIR")`` → the results
  table; ``floes sweep study.toml -o DIR`` on the command line.
- :func:`read_results`, :func:`plot_study`: the table of a study folder and a metric against a
  parameter (``floes plot DIR --x KEY --y METRIC``).

Needs the ``study`` extra (``pip install floes[study]``: dask[distributed], xarray).
"""

from .results import plot_study, read_results
from .spec import Point, StudyError, StudySpec, set_key_path, split_key_path
from .sweep import Study

__all__ = [
    "Point",
    "Study",
    "StudyError",
    "StudySpec",
    "plot_study",
    "read_results",
    "set_key_path",
    "split_key_path",
]
