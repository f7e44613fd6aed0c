// RINEX observation reader on arbitrary text: header, then every epoch it yields.
#include <string>

#include "formats/rinex_obs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  apvt::Diagnostics diag;
  apvt::RinexObsReader r;
  if (!r.open_text("fuzz.obs", std::string(reinterpret_cast<const char *>(data), size), diag))
    return 0;
  apvt::ObsEpoch e;
  double sum = 0;
  while (r.next(e, diag))
    for (const apvt::SatObs &s : e.sats)
      for (const char *code : {"C1C", "L1C", "C2I", "S1C"}) sum += s.get(code);
  (void)sum;
  return 0;
}
