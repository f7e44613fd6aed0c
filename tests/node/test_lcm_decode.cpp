// The generated C++ types decode untrusted bytes (the bus): a string whose length field is not
// positive must be undecodable (decode() < 0), never an exception or undefined behaviour.
// lcm-gen 1.5.3's own code computed length - 1 (INT_MIN overflowed, found by fuzz_lcm_obs) and
// threw std::length_error for 0 or negative lengths; lcm_types/checked_strings.cmake adds the
// check to the headers every reader includes.
#include <cstring>
#include <vector>

#include "apvt/baro_t.hpp"
#include "cmocka_wrap.hpp"

// baro_t with the sensor_id length field (after the 8-byte hash, version, host time and
// sequence) set to len.
static std::vector<uint8_t> baro_with_string_length(int32_t len) {
  apvt::baro_t m{};
  m.version = apvt::baro_t::VERSION;
  m.sensor_id = "ms5611";
  m.gps_week = 2111;
  std::vector<uint8_t> buf(m.getEncodedSize());
  assert_true(m.encode(buf.data(), 0, static_cast<int>(buf.size())) > 0);
  const size_t at = 8 + 2 + 8 + 8;
  for (int i = 0; i < 4; ++i) buf[at + i] = static_cast<uint8_t>(static_cast<uint32_t>(len) >> (24 - 8 * i));
  return buf;
}

static void test_string_length_not_positive(void **) {
  {
    // The unmodified length decodes: the offset above is the field's.
    const std::vector<uint8_t> ok = baro_with_string_length(7);
    apvt::baro_t m;
    assert_true(m.decode(ok.data(), 0, static_cast<int>(ok.size())) > 0);
    assert_string_equal(m.sensor_id.c_str(), "ms5611");
  }
  for (int32_t len : {0, -1, -5, INT32_MIN}) {
    const std::vector<uint8_t> bad = baro_with_string_length(len);
    apvt::baro_t m;
    int r = 0;
    try {
      r = m.decode(bad.data(), 0, static_cast<int>(bad.size()));
    } catch (...) {
      fail_msg("decode threw for string length %d", len);
    }
    assert_true(r < 0);
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_string_length_not_positive),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
