// Helpers of the in-process bus tests: one memq:// LCM instance carries the publishers'
// messages to the node and the node's answers to the test, all on one thread, so every
// message is handled in a known order and nothing depends on timing.
#pragma once

#include <functional>
#include <lcm/lcm-cpp.hpp>

#include "apvt/pvt_t.hpp"
#include "apvt/status_t.hpp"
// Last: cmocka's macros must not reach the headers above.
#include "cmocka_wrap.hpp"

namespace bus_test {

/// Collects what the node publishes. Handlers are plain functions with the collector as
/// context: LCM's member-function subscribe is miscompiled by GCC 12 under -fsanitize=vptr
/// (see apvt_bus::LcmBinding::on_message).
struct Collector {
  std::vector<apvt::pvt_t> pvts;
  std::vector<apvt::status_t> statuses;
  static void on_pvt(const lcm::ReceiveBuffer *, const std::string &, const apvt::pvt_t *m,
                     Collector *self) {
    self->pvts.push_back(*m);
  }
  static void on_status(const lcm::ReceiveBuffer *, const std::string &,
                        const apvt::status_t *m, Collector *self) {
    self->statuses.push_back(*m);
  }
  void subscribe(lcm::LCM &lcm, const std::string &pvt, const std::string &status) {
    lcm.subscribeFunction(pvt, &Collector::on_pvt, this)->setQueueCapacity(1000000);
    lcm.subscribeFunction(status, &Collector::on_status, this)->setQueueCapacity(1000);
  }
};

/// Handles everything queued (memq delivers inside handle calls only).
inline void drain(lcm::LCM &lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

}  // namespace bus_test
