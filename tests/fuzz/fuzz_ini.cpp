// The INI configuration on arbitrary text, through both readers (the library's
// apvt_config_load and the node's load_config), then an engine created from what they accepted.
#include <sstream>
#include <string>

#include "api/config.hpp"
#include "bus_config.hpp"
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string text(reinterpret_cast<const char *>(data), size);
  for (int reader = 0; reader < 2; ++reader) {
    apvt_config cfg;
    apvt_config_default(&cfg);
    std::istringstream in(text);
    std::string err;
    bool ok;
    if (reader == 0) {
      ok = apvt::load_config_stream(cfg, in, "fuzz.ini", err) == APVT_OK;
    } else {
      apvt_bus::BusConfig bus;
      ok = apvt_bus::load_config(in, "fuzz.ini", cfg, bus, err);
    }
    if (!ok) {
      if (err.empty()) apvt_fuzz::finding("a refused configuration without a message");
      continue;
    }
    // What a loader accepted, the engine must accept.
    apvt_engine *engine = nullptr;
    if (apvt_create(&cfg, &engine) != APVT_OK)
      apvt_fuzz::finding("apvt_create refuses a configuration the loader accepted");
    apvt_destroy(engine);
  }
  return 0;
}
