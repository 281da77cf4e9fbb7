// Comparisons a test could not make on this machine or in this build are reported, not passed
// silently. FLOES_NO_SKIP=1 (CI) turns those a build choice explains (no OpenMP) into failures;
// those a CPU explains (an instruction set it lacks: "hardware") stay warnings.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

namespace floes_test {

inline bool no_skip() {
  const char* e = std::getenv("FLOES_NO_SKIP");
  return e != nullptr && *e != '\0' && std::string(e) != "0";
}

/// A comparison this build cannot make (e.g. without OpenMP): a failure under FLOES_NO_SKIP=1.
#define FLOES_NOT_COMPARED(what)                                            \
  do {                                                                      \
    if (floes_test::no_skip()) FAIL("FLOES_NO_SKIP=1: not compared: " << what); \
    WARN("skipped: not compared: " << what);                                \
  } while (0)

/// A comparison this CPU cannot make (an instruction set it lacks): always a warning.
#define FLOES_NOT_COMPARED_HARDWARE(what) WARN("skipped (hardware): not compared: " << what)

}  // namespace floes_test
