// One message on the node's APVT_OBS channel from raw bytes: decoded by the generated
// obs_epoch_t code and handled by apvt_bus::Node as lcm_node.cpp hands it over,
// between the real ephemerides of the USNO golden input and its first epochs.
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  apvt_fuzz::node_run("APVT_OBS", data, size);
  return 0;
}
