#include "node.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>

#include "apvt/channel_stats_t.hpp"
#include "apvt/status_t.hpp"
#include "convert.hpp"

namespace apvt_bus {

namespace {

int64_t host_time_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kLogLinesPerSecond = 20;

}  // namespace

Node::Node(lcm::LCM &lcm, const apvt_config &cfg, const BusConfig &bus)
    : lcm_(lcm), bus_(bus), last_tow_s_(kNaN) {
  start_ = Clock::now();
  next_status_ = start_;
  log_window_ = start_;
  const Channels &c = bus_.channels;
  eph_.channel = c.ephemeris;
  iono_.channel = c.iono;
  obs_.channel = c.obs;
  baro_.channel = c.baro;
  pvt_.channel = c.pvt;
  status_.channel = c.status;
  if (!lcm_.good()) {
    init_error_ = "LCM is not initialised (bad --lcm-url or LCM_DEFAULT_URL?)";
    return;
  }
  const apvt_status st = apvt_create(&cfg, &engine_);
  if (st != APVT_OK) {
    init_error_ = std::string("cannot create the engine: ") + apvt_status_str(st);
    engine_ = nullptr;
    return;
  }
  // Raw handlers: decoding here is what lets a malformed message be counted and named
  // instead of being dropped silently inside LCM.
  subs_.push_back(lcm_.subscribe(c.ephemeris, &Node::on_ephemeris, this));
  subs_.push_back(lcm_.subscribe(c.iono, &Node::on_iono, this));
  subs_.push_back(lcm_.subscribe(c.obs, &Node::on_obs, this));
  subs_.push_back(lcm_.subscribe(c.baro, &Node::on_baro, this));
  for (lcm::Subscription *s : subs_)
    // Ephemerides come in bursts at start-up; the default depth of 30 would drop them.
    if (s) s->setQueueCapacity(100000);
}

Node::~Node() {
  for (lcm::Subscription *s : subs_)
    if (s) lcm_.unsubscribe(s);
  apvt_destroy(engine_);
}

const ChannelStats &Node::stats(const std::string &channel) const {
  for (const ChannelStats *c : {&eph_, &iono_, &obs_, &baro_, &pvt_, &status_})
    if (c->channel == channel) return *c;
  static const ChannelStats none;
  return none;
}

void Node::reject(ChannelStats &cs, const std::string &what) {
  ++cs.rejected;
  last_error_ = cs.channel + ": " + what;
  last_error_time_ = Clock::now();
  have_error_ = true;
  if (quiet_) return;
  const Clock::time_point now = last_error_time_;
  if (now - log_window_ >= std::chrono::seconds(1)) {
    if (log_suppressed_)
      std::fprintf(stderr, "apvt-node: (%d more problems not shown)\n", log_suppressed_);
    log_window_ = now;
    log_lines_ = log_suppressed_ = 0;
  }
  if (log_lines_++ < kLogLinesPerSecond)
    std::fprintf(stderr, "apvt-node: %s (skipped)\n", last_error_.c_str());
  else
    ++log_suppressed_;
}

void Node::count_sequence(ChannelStats &cs, int64_t sequence) {
  // A sequence that restarts (publisher restarted) or repeats is not loss.
  if (cs.last_sequence >= 0 && sequence > cs.last_sequence + 1)
    cs.lost += sequence - cs.last_sequence - 1;
  cs.last_sequence = sequence;
}

template <class T>
bool Node::decode(const lcm::ReceiveBuffer *rb, ChannelStats &cs, const char *type, T &msg) {
  ++cs.received;
  if (msg.decode(rb->data, 0, rb->data_size) < 0) {
    reject(cs, "message " + std::to_string(cs.received) + ": " + std::to_string(rb->data_size) +
                   " bytes do not decode as " + type +
                   " (another type, another version of the type, or truncated)");
    return false;
  }
  // Every message of this version carries a valid sequence number, also one whose content is
  // refused below: refused is not lost.
  if (msg.version == T::VERSION) count_sequence(cs, msg.sequence);
  return true;
}

void Node::on_ephemeris(const lcm::ReceiveBuffer *rb, const std::string &) {
  apvt::ephemeris_t m;
  if (!decode(rb, eph_, "apvt.ephemeris_t", m)) return;
  apvt_ephemeris e;
  std::string why;
  if (!to_api(m, e, why)) {
    reject(eph_, why);
    return;
  }
  const apvt_status st = apvt_add_ephemeris(engine_, &e);
  if (st != APVT_OK) {
    const bool supported = m.system == APVT_SYS_GPS || m.system == APVT_SYS_BDS;
    reject(eph_, sat_name(m.system, m.prn) + ": " +
                     (supported ? std::string("refused by the engine: ")
                                : system_name(m.system) + " is not used by the engine yet: ") +
                     apvt_status_str(st));
    return;
  }
}

void Node::on_iono(const lcm::ReceiveBuffer *rb, const std::string &) {
  apvt::iono_t m;
  if (!decode(rb, iono_, "apvt.iono_t", m)) return;
  apvt_system sys;
  double alpha[4], beta[4];
  std::string why;
  if (!to_api(m, sys, alpha, beta, why)) {
    reject(iono_, why);
    return;
  }
  const apvt_status st = apvt_set_klobuchar(engine_, sys, alpha, beta);
  if (st != APVT_OK) {
    reject(iono_, std::string("refused by the engine: ") + apvt_status_str(st));
    return;
  }
}

void Node::on_baro(const lcm::ReceiveBuffer *rb, const std::string &) {
  apvt::baro_t m;
  if (!decode(rb, baro_, "apvt.baro_t", m)) return;
  std::string why;
  if (!check_baro(m, why)) {
    reject(baro_, why);
    return;
  }
  const apvt_status st =
      apvt_add_baro_sample(engine_, m.gps_week, m.gps_tow_s, m.pressure_pa, m.temperature_k);
  if (st != APVT_OK) {
    reject(baro_, "sample " + gps_time_text(m.gps_week, m.gps_tow_s) +
                      " refused by the engine's conditioner (pressure or temperature out of "
                      "range, spike, duplicate or out of order)");
    return;
  }
  if (bus_.baro_troposphere) apvt_set_surface_met(engine_, m.pressure_pa, m.temperature_k, kNaN);
}

void Node::on_obs(const lcm::ReceiveBuffer *rb, const std::string &) {
  apvt::obs_epoch_t m;
  if (!decode(rb, obs_, "apvt.obs_epoch_t", m)) return;
  // apvt_obs_epoch holds APVT_MAX_OBS observations (~5 kB): kept off the handler's stack.
  static thread_local apvt_obs_epoch epoch;
  std::string why;
  if (!to_api(m, epoch, why)) {
    reject(obs_, why);
    return;
  }
  apvt_solution sol;
  const apvt_status st = apvt_solve(engine_, &epoch, &sol);
  if (st == APVT_ERR_OUT_OF_ORDER || st == APVT_ERR_ARGUMENT) {
    reject(obs_, "epoch " + gps_time_text(m.gps_week, m.gps_tow_s) +
                     (st == APVT_ERR_OUT_OF_ORDER ? " is not after the last one (" +
                                                        gps_time_text(last_week_, last_tow_s_) + ")"
                                                  : std::string(": ") + apvt_status_str(st)));
    return;
  }
  apvt_sat sats[APVT_MAX_OBS];
  const uint32_t n = apvt_last_sats_used(engine_, sats, APVT_MAX_OBS);
  apvt::pvt_t p;
  to_message(sol, st, sats, n < APVT_MAX_OBS ? n : APVT_MAX_OBS, p);
  p.version = apvt::pvt_t::VERSION;
  p.host_time_us = host_time_us();
  p.sequence = pvt_.published;
  p.obs_sequence = m.sequence;
  ++epochs_;
  fixes_ += sol.mode != APVT_MODE_NONE;
  last_week_ = m.gps_week;
  last_tow_s_ = m.gps_tow_s;
  if (lcm_.publish(pvt_.channel, &p) == 0) ++pvt_.published;
}

void Node::publish_status(bool stopping) {
  const Clock::time_point now = Clock::now();
  apvt::status_t s;
  s.version = apvt::status_t::VERSION;
  s.host_time_us = host_time_us();
  s.sequence = status_.published;
  s.node = "apvt-node";
  s.uptime_s = std::chrono::duration<double>(now - start_).count();
  s.stopping = stopping;
  for (const ChannelStats *c : {&eph_, &iono_, &obs_, &baro_, &pvt_, &status_}) {
    apvt::channel_stats_t cs;
    cs.channel = c->channel;
    cs.received = c->received;
    cs.rejected = c->rejected;
    cs.lost = c->lost;
    cs.published = c->published + (c == &status_ ? 1 : 0);  // this message included
    s.channels.push_back(cs);
  }
  s.n_channels = static_cast<int16_t>(s.channels.size());
  s.epochs = epochs_;
  s.fixes = fixes_;
  s.last_gps_week = last_week_;
  s.last_gps_tow_s = last_tow_s_;
  s.last_error = last_error_;
  s.last_error_age_s =
      have_error_ ? std::chrono::duration<double>(now - last_error_time_).count() : kNaN;
  apvt_aiding_info a;
  if (apvt_aiding_status(engine_, &a) == APVT_OK) {
    s.clock_predictor = a.clock_predictor;
    s.clock_noise = a.clock_noise;
    s.clock_b1 = a.clock_b1;
    s.clock_jumps = a.clock_jumps;
    s.calibrations = a.calibrations;
    s.baro_accepted = a.baro_accepted;
    s.baro_rejected = a.baro_rejected;
    s.baro_drift_mps = a.baro_drift_mps;
    s.smoothing_restarts = a.smoothing_restarts;
  } else {
    s.clock_b1 = s.baro_drift_mps = kNaN;
    s.clock_jumps = s.calibrations = s.baro_accepted = s.baro_rejected = s.smoothing_restarts = 0;
  }
  if (lcm_.publish(status_.channel, &s) == 0) ++status_.published;
}

double Node::tick() {
  const Clock::time_point now = Clock::now();
  if (now >= next_status_) {
    publish_status(false);
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(bus_.status_period_s));
    // Keep the 1 Hz grid; after a stall, restart it from now rather than bursting.
    next_status_ += period;
    if (next_status_ <= now) next_status_ = now + period;
  }
  return std::chrono::duration<double>(next_status_ - now).count();
}

int run_node(lcm::LCM &lcm, Node &node, int stop_fd) {
  const int lcm_fd = lcm.getFileno();
  for (;;) {
    const double wait_s = node.tick();
    pollfd fds[2] = {{lcm_fd, POLLIN, 0}, {stop_fd, POLLIN, 0}};
    const int timeout_ms = static_cast<int>(std::ceil(std::max(0.0, wait_s) * 1000.0));
    const int r = poll(fds, 2, timeout_ms);
    if (r < 0 && errno != EINTR) {
      std::perror("apvt-node: poll");
      node.publish_status(true);
      return 1;
    }
    if (r > 0 && (fds[1].revents & (POLLIN | POLLHUP))) break;
    if (r > 0 && (fds[0].revents & POLLIN)) {
      if (lcm.handleTimeout(0) < 0) {
        std::fprintf(stderr, "apvt-node: LCM receive failed\n");
        node.publish_status(true);
        return 1;
      }
    }
  }
  node.publish_status(true);
  return 0;
}

}  // namespace apvt_bus
