// SP3 reader on arbitrary text, then interpolation at, between and around its epochs.
#include <string>

#include "formats/sp3.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  apvt::Diagnostics diag;
  apvt::Sp3 sp3;
  apvt::LineReader in;
  in.open_text("fuzz.sp3", std::string(reinterpret_cast<const char *>(data), size));
  if (!sp3.read(in, diag)) return 0;
  const std::vector<apvt::GpsTime> epochs = sp3.epochs();
  apvt::Sp3State st;
  for (const apvt::SatId &sat : sp3.satellites()) {
    int n = 0;
    for (const apvt::GpsTime &t : epochs) {
      if (++n > 40) break;
      for (double dt_s : {-450.0, 0.0, 1.0, 450.0}) sp3.interpolate(sat, t + dt_s, st);
    }
  }
  return 0;
}
