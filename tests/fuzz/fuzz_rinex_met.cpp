// RINEX meteorological reader on arbitrary text, then the transplant of its series.
#include <string>

#include "formats/rinex_met.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  apvt::Diagnostics diag;
  apvt::MetData met;
  apvt::LineReader in;
  in.open_text("fuzz.met", std::string(reinterpret_cast<const char *>(data), size));
  if (!apvt::read_rinex_met_lines(in, met, diag) || met.samples.empty()) return 0;
  apvt::transplant_to_day(met.samples, apvt::GpsTime{1306, 345600.0});
  return 0;
}
