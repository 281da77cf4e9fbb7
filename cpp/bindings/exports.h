#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace floes::bindings {

void export_simulation(pybind11::module_& m);
void export_bonds(pybind11::module_& m);
void export_state(pybind11::module_& m);  // adds methods to Simulation: after export_simulation
void export_forcing(pybind11::module_& m);  // adds forcing_* methods to Simulation: after export_simulation
void export_layout(pybind11::module_& m);  // h5md_layout: the H5MD layout of outputs
void export_profile(pybind11::module_& m);  // adds profiling methods to Simulation: after export_simulation

}  // namespace floes::bindings
