find_package(Catch2 REQUIRED)
add_library(floes_test_main STATIC main.cc)
target_link_libraries(floes_test_main PUBLIC Catch2::Catch2 floes_core)
file(GLOB FLOES_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
foreach(src ${FLOES_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE floes_test_main)
  add_test(NAME ${name} COMMAND ${name})
  # passive waiting keeps 2-thread tests fast on a busy machine; results do not depend on it
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")
endforeach()
if(TARGET floes-sim)
  add_test(NAME floes_sim_benchmark_mode
           COMMAND floes-sim --benchmark --grains 2000 --steps 20 --threads 2)
  set_tests_properties(floes_sim_benchmark_mode PROPERTIES PASS_REGULAR_EXPRESSION "grain-steps/s [0-9]")
endif()
if(TARGET floes-sim)
  # prepared cases: a missing case file is reported (the bitwise comparison of floes-sim with
  # `floes run` needs Python to prepare the case: tests/python/test_cli.py)
  add_test(NAME floes_sim_missing_case COMMAND floes-sim no-such-case.h5 -o out.h5)
  set_tests_properties(floes_sim_missing_case PROPERTIES
                       PASS_REGULAR_EXPRESSION "no-such-case.h5: no such file|built without the HDF5 C library")
endif()
