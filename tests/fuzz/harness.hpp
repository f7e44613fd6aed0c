// Shared by the fuzz targets (tests/fuzz/fuzz_*.cpp): the fixed context some targets start
// from, and the check that turns a broken invariant into a finding. Every target is also
// linked with replay_main.cpp into a plain program that ctest runs on the committed inputs.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "apvt/apvt.h"
#include "log.hpp"

namespace apvt_fuzz {

/// A finding that is not a crash: print what and stop the run (libFuzzer keeps the input).
[[noreturn]] inline void finding(const char *what) {
  std::fprintf(stderr, "apvt fuzz finding: %s\n", what);
  std::abort();
}

/// The events of the committed USNO golden input (tests/replay/golden/usno.in.lcmlog), read
/// once: real ephemerides, ionosphere, barometer samples and epochs of 2005-01-20.
const std::vector<apvt_replay::Event> &golden_events();

/// The golden input's ephemeris and iono messages, then the first `epochs` observation
/// epochs with the barometer samples around them: the start of a real session.
struct Context {
  std::vector<const apvt_replay::Event *> setup;  ///< ephemerides and iono
  std::vector<const apvt_replay::Event *> tail;   ///< baro and obs, in log order
};
const Context &golden_context();

/// The golden input's ephemerides as C API structs (for the engine targets).
const std::vector<apvt_ephemeris> &golden_ephemerides();

/// One message on `channel` through a fresh node (default configuration, GPS): the
/// context's ephemerides and iono first, then the message, then the context's first epochs
/// with their barometer samples, then a flush and a status. The node's output must decode.
void node_run(const std::string &channel, const uint8_t *data, size_t size);

}  // namespace apvt_fuzz
