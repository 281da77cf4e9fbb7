cmake_minimum_required(VERSION 3.18)
project(floes VERSION 0.1.0 LANGUAGES CXX)

option(FLOES_BUILD_PYTHON "Build the pybind11 extension floes._core" ON)
option(FLOES_BUILD_TESTS "Build the C++ tests (needs Catch2)" OFF)
option(FLOES_BUILD_APP "Build the standalone executable floes-sim" ON)
option(FLOES_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---- Eigen: the PyPI package cmeel-eigen first (it registers no CMake entry point), system Eigen3 second
find_package(Python COMPONENTS Interpreter QUIET)
if(Python_EXECUTABLE)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import importlib.metadata as m; print(m.distribution('cmeel-eigen').locate_file('cmeel.prefix'))"
    OUTPUT_VARIABLE FLOES_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
    RESULT_VARIABLE _cmeel_rc)
  if(_cmeel_rc EQUAL 0 AND EXISTS "${FLOES_CMEEL_PREFIX}")
    list(APPEND CMAKE_PREFIX_PATH "${FLOES_CMEEL_PREFIX}")
    message(STATUS "floes: looking for Eigen under cmeel-eigen at ${FLOES_CMEEL_PREFIX}")
  endif()
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
message(STATUS "floes: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")

# ---- OpenMP: optional; without it the build is single-threaded and says so
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  message(STATUS "floes: OpenMP ${OpenMP_CXX_VERSION} found: multi-threaded build")
else()
  message(WARNING "floes: OpenMP not found: building single-threaded")
endif()

# ---- HDF5 C library: optional, for the case files and output of the standalone executable
find_package(HDF5 COMPONENTS C QUIET)
if(HDF5_FOUND)
  message(STATUS "floes: HDF5 ${HDF5_VERSION} found: floes-sim reads prepared cases")
else()
  message(STATUS "floes: HDF5 C library not found: floes-sim is built without case-file support")
endif()

# ---- the core library
file(GLOB_RECURSE FLOES_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/floes/*.cc)
add_library(floes_core STATIC ${FLOES_CORE_SOURCES})
target_include_directories(floes_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(floes_core PUBLIC Eigen3::Eigen)
target_compile_definitions(floes_core PUBLIC FLOES_VERSION="${PROJECT_VERSION}"
  EIGEN_DONT_PARALLELIZE)
if(OpenMP_CXX_FOUND)
  target_link_libraries(floes_core PUBLIC OpenMP::OpenMP_CXX)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # No -ffast-math: results must be reproducible and IEEE; contraction off keeps them identical
  # between the kernels inlined in different places.
  target_compile_options(floes_core PUBLIC -ffp-contract=off -fno-math-errno -Wall -Wextra)
  # The wave kernels pass 8-lane vectors only between always-inlined functions: GCC's note on
  # the vector ABI of out-of-line calls does not apply.
  set_source_files_properties(cpp/floes/forcing/Waves.cc PROPERTIES COMPILE_OPTIONS -Wno-psabi)
  # The bond and contact loops and the kick are written branch-free so that they vectorise across
  # pairs and grains; GCC speculates their divisions and comparisons only when told that they do
  # not trap (floes never reads the floating-point exception flags; no value changes).
  set_source_files_properties(cpp/floes/bond/ParallelBond.cc cpp/floes/contact/GrainContacts.cc
                              cpp/floes/integrate/VelocityVerlet.cc
                              PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
  if(FLOES_NATIVE)
    target_compile_options(floes_core PUBLIC -march=native)
  endif()
endif()
target_compile_definitions(floes_core PUBLIC
  FLOES_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

# ---- the Python extension
if(FLOES_BUILD_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB FLOES_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cc)
  pybind11_add_module(_core MODULE ${FLOES_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE floes_core)
  install(TARGETS _core DESTINATION floes)
endif()

# ---- the standalone executable
if(FLOES_BUILD_APP)
  add_subdirectory(cpp/app)
endif()

# ---- C++ tests
if(FLOES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
