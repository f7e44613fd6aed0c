#include "lcm_node.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace apvt_bus {

int64_t host_time_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool LcmOutput::publish(const std::string &channel, const std::vector<uint8_t> &data, int64_t) {
  return lcm_.publish(channel, data.data(), static_cast<unsigned>(data.size())) == 0;
}

LcmBinding::LcmBinding(lcm::LCM &lcm, Node &node) : lcm_(lcm), node_(node) {
  if (!lcm_.good()) {
    ok_ = false;
    return;
  }
  for (const std::string &channel : node_.input_channels()) {
    lcm::Subscription *s = lcm_.subscribeFunction(channel, &LcmBinding::on_message, this);
    if (!s) {
      ok_ = false;
      continue;
    }
    // Ephemerides come in bursts at start-up; the default depth of 30 would drop them.
    s->setQueueCapacity(100000);
    subs_.push_back(s);
  }
}

LcmBinding::~LcmBinding() {
  for (lcm::Subscription *s : subs_) lcm_.unsubscribe(s);
}

void LcmBinding::on_message(const lcm::ReceiveBuffer *rb, const std::string &channel,
                            LcmBinding *self) {
  self->node_.handle(channel, rb->data, rb->data_size, host_time_us());
}

int run_node(lcm::LCM &lcm, Node &node, int stop_fd) {
  const int lcm_fd = lcm.getFileno();
  for (;;) {
    const int64_t wait_us = node.tick(host_time_us());
    pollfd fds[2] = {{lcm_fd, POLLIN, 0}, {stop_fd, POLLIN, 0}};
    const int timeout_ms =
        static_cast<int>(std::min<int64_t>(60000, (std::max<int64_t>(0, wait_us) + 999) / 1000));
    const int r = poll(fds, 2, timeout_ms);
    if (r < 0 && errno != EINTR) {
      std::perror("apvt-node: poll");
      node.flush(host_time_us());
      node.publish_status(true, host_time_us());
      return 1;
    }
    if (r > 0 && (fds[1].revents & (POLLIN | POLLHUP))) break;
    if (r > 0 && (fds[0].revents & POLLIN)) {
      if (lcm.handleTimeout(0) < 0) {
        std::fprintf(stderr, "apvt-node: LCM receive failed\n");
        node.flush(host_time_us());
        node.publish_status(true, host_time_us());
        return 1;
      }
    }
  }
  // Nothing accepted is lost: epochs still waiting for a sample are answered before the end.
  node.flush(host_time_us());
  node.publish_status(true, host_time_us());
  return 0;
}

}  // namespace apvt_bus
