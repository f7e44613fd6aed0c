// The node on a live LCM bus: its input channels subscribed raw (decoding stays in the node,
// so a malformed message is counted and named there), its output published on the same LCM,
// and the host's wall clock as the node's time.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "node.hpp"

namespace apvt_bus {

/// Host wall clock [us since 1970-01-01 UTC].
int64_t host_time_us();

class LcmOutput : public Output {
 public:
  explicit LcmOutput(lcm::LCM &lcm) : lcm_(lcm) {}
  bool publish(const std::string &channel, const std::vector<uint8_t> &data,
               int64_t time_us) override;

 private:
  lcm::LCM &lcm_;
};

/// Subscribes the node's input channels on lcm for as long as it lives.
class LcmBinding {
 public:
  LcmBinding(lcm::LCM &lcm, Node &node);
  ~LcmBinding();
  LcmBinding(const LcmBinding &) = delete;
  LcmBinding &operator=(const LcmBinding &) = delete;
  bool ok() const { return ok_; }

 private:
  // A plain function with the binding as context, not LCM's member-function subscribe: GCC 12
  // with -fsanitize=vptr miscompiles the call through a pointer to member that LCM's header
  // makes in that case (the check reads a register set only when the member is virtual), and
  // the sanitizer build crashed on the first message (docs/SANITIZERS.md).
  static void on_message(const lcm::ReceiveBuffer *rb, const std::string &channel,
                         LcmBinding *self);
  lcm::LCM &lcm_;
  Node &node_;
  std::vector<lcm::Subscription *> subs_;
  bool ok_ = true;
};

/// Runs the node until stop_fd becomes readable (the self-pipe of the signal handler):
/// waits on the LCM socket and stop_fd together, lets the node's time pass (held epochs,
/// status on time), and sends the final status on the way out. Returns 0 on a clean stop,
/// 1 if LCM fails.
int run_node(lcm::LCM &lcm, Node &node, int stop_fd);

}  // namespace apvt_bus
