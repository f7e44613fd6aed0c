// RINEX navigation reader on arbitrary text, then the ionosphere choice over what it read.
#include <string>

#include "formats/rinex_nav.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  apvt::Diagnostics diag;
  apvt::NavData nav;
  apvt::LineReader in;
  in.open_text("fuzz.nav", std::string(reinterpret_cast<const char *>(data), size));
  if (!apvt::read_rinex_nav_lines(in, nav, diag)) return 0;
  if (!nav.ephemerides.empty()) apvt::choose_klobuchar({nav}, nav.ephemerides.front().toe);
  return 0;
}
