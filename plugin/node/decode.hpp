// Decoding a bus message that nobody vouches for. The C++ code lcm-gen 1.5.3 generates threw
// std::length_error from decode() when a string's length field was zero or negative (found
// by fuzzing, tests/fuzz/regressions/lcm_*); the headers built here refuse such lengths
// (lcm_types/checked_strings.cmake). The node still catches what decode() may throw (a
// failed allocation): one datagram must never end it.
#pragma once

#include <cstddef>
#include <exception>

namespace apvt_bus {

/// msg.decode() of the whole buffer: false when it does not decode, or decoding threw.
template <class T>
bool decode_message(T &msg, const void *data, size_t size) {
  try {
    return msg.decode(data, 0, static_cast<int>(size)) >= 0;
  } catch (const std::exception &) {
    return false;
  }
}

}  // namespace apvt_bus
