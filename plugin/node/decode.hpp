// Decoding a bus message that nobody vouches for. The C++ code lcm-gen 1.5.3 generates
// throws std::length_error from decode() when a string's length field is zero or negative
// (it assigns length - 1 characters, as a size_t): one such datagram would end any program
// that decodes it with a bare decode(). Found by fuzzing (tests/fuzz/regressions/lcm_*).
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
