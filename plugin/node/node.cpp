#include "node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "apvt/baro_t.hpp"
#include "apvt/channel_stats_t.hpp"
#include "apvt/ephemeris_t.hpp"
#include "apvt/iono_t.hpp"
#include "apvt/obs_epoch_t.hpp"
#include "apvt/pvt_t.hpp"
#include "apvt/status_t.hpp"
#include "convert.hpp"
#include "decode.hpp"

namespace apvt_bus {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kLogLinesPerSecond = 20;
constexpr double kWeek_s = 604800.0;
// Barometer intervals kept for the stream's median sample interval.
constexpr size_t kIntervals = 9;

double gps_seconds(int32_t week, double tow_s) {
  return week * kWeek_s + tow_s;
}

}  // namespace

struct Node::Held {
  apvt_obs_epoch epoch;
  int64_t obs_sequence = 0;
  int64_t arrived_us = 0;
  double t_s = 0;
};

Node::Node(const apvt_config &cfg, const BusConfig &bus, Output &out, int64_t start_us)
    : bus_(bus), out_(out), last_tow_s_(kNaN), start_us_(start_us), next_status_us_(start_us),
      log_window_us_(start_us) {
  const Channels &c = bus_.channels;
  eph_.channel = c.ephemeris;
  iono_.channel = c.iono;
  obs_.channel = c.obs;
  baro_.channel = c.baro;
  pvt_.channel = c.pvt;
  status_.channel = c.status;
  const apvt_status st = apvt_create(&cfg, &engine_);
  if (st != APVT_OK) {
    init_error_ = std::string("cannot create the engine: ") + apvt_status_str(st);
    engine_ = nullptr;
  }
}

Node::~Node() {
  apvt_destroy(engine_);
}

std::vector<std::string> Node::input_channels() const {
  return {eph_.channel, iono_.channel, obs_.channel, baro_.channel};
}

const ChannelStats &Node::stats(const std::string &channel) const {
  for (const ChannelStats *c : {&eph_, &iono_, &obs_, &baro_, &pvt_, &status_})
    if (c->channel == channel) return *c;
  static const ChannelStats none;
  return none;
}

bool Node::handle(const std::string &channel, const void *data, size_t size, int64_t now_us) {
  if (channel == obs_.channel)
    on_obs(data, size, now_us);
  else if (channel == baro_.channel)
    on_baro(data, size, now_us);
  else if (channel == eph_.channel)
    on_ephemeris(data, size, now_us);
  else if (channel == iono_.channel)
    on_iono(data, size, now_us);
  else
    return false;
  // The epochs a new sample completes go out now.
  release(now_us, false);
  return true;
}

void Node::reject(ChannelStats &cs, const std::string &what, int64_t now_us) {
  ++cs.rejected;
  last_error_ = cs.channel + ": " + what;
  // The text may quote the refused message's own strings: a NUL would cut the status
  // message's string (LCM encodes up to it) and control bytes would reach the terminal.
  for (char &c : last_error_)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  last_error_us_ = now_us;
  have_error_ = true;
  if (quiet_) return;
  if (now_us - log_window_us_ >= 1000000) {
    if (log_suppressed_)
      std::fprintf(stderr, "apvt-node: (%d more problems not shown)\n", log_suppressed_);
    log_window_us_ = now_us;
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
bool Node::decode(const void *data, size_t size, ChannelStats &cs, const char *type, T &msg,
                  int64_t now_us) {
  ++cs.received;
  if (!decode_message(msg, data, size)) {
    reject(cs,
           "message " + std::to_string(cs.received) + ": " + std::to_string(size) +
               " bytes do not decode as " + type +
               " (another type, another version of the type, or truncated)",
           now_us);
    return false;
  }
  // Every message of this version carries a valid sequence number, also one whose content is
  // refused below: refused is not lost.
  if (msg.version == T::VERSION) count_sequence(cs, msg.sequence);
  return true;
}

template <class T>
void Node::send(ChannelStats &cs, const T &msg, int64_t now_us) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) < 0) return;
  if (out_.publish(cs.channel, buf, now_us)) ++cs.published;
}

void Node::on_ephemeris(const void *data, size_t size, int64_t now_us) {
  apvt::ephemeris_t m;
  if (!decode(data, size, eph_, "apvt.ephemeris_t", m, now_us)) return;
  apvt_ephemeris e;
  std::string why;
  if (!to_api(m, e, why)) {
    reject(eph_, why, now_us);
    return;
  }
  const apvt_status st = apvt_add_ephemeris(engine_, &e);
  if (st != APVT_OK) {
    const bool supported = m.system == APVT_SYS_GPS || m.system == APVT_SYS_BDS;
    reject(eph_,
           sat_name(m.system, m.prn) + ": " +
               (supported ? std::string("refused by the engine: ")
                          : system_name(m.system) + " is not used by the engine yet: ") +
               apvt_status_str(st),
           now_us);
  }
}

void Node::on_iono(const void *data, size_t size, int64_t now_us) {
  apvt::iono_t m;
  if (!decode(data, size, iono_, "apvt.iono_t", m, now_us)) return;
  apvt_system sys;
  double alpha[4], beta[4];
  std::string why;
  if (!to_api(m, sys, alpha, beta, why)) {
    reject(iono_, why, now_us);
    return;
  }
  const apvt_status st = apvt_set_klobuchar(engine_, sys, alpha, beta);
  if (st != APVT_OK)
    reject(iono_, std::string("refused by the engine: ") + apvt_status_str(st), now_us);
}

void Node::on_baro(const void *data, size_t size, int64_t now_us) {
  apvt::baro_t m;
  if (!decode(data, size, baro_, "apvt.baro_t", m, now_us)) return;
  std::string why;
  if (!check_baro(m, why)) {
    reject(baro_, why, now_us);
    return;
  }
  // The stream has reached this time whatever the engine makes of the value.
  const double t = gps_seconds(m.gps_week, m.gps_tow_s);
  if (have_baro_ && t > baro_last_s_) {
    baro_intervals_s_.push_back(t - baro_last_s_);
    if (baro_intervals_s_.size() > kIntervals) baro_intervals_s_.pop_front();
  }
  if (!have_baro_ || t > baro_last_s_) baro_last_s_ = t;
  have_baro_ = true;
  const apvt_status st =
      apvt_add_baro_sample(engine_, m.gps_week, m.gps_tow_s, m.pressure_pa, m.temperature_k);
  if (st != APVT_OK) {
    reject(baro_,
           "sample " + gps_time_text(m.gps_week, m.gps_tow_s) +
               (st == APVT_ERR_REJECTED
                    ? " refused by the engine's conditioner (pressure or temperature out of "
                      "range, spike, duplicate or out of order)"
                    : std::string(": ") + apvt_status_str(st)),
           now_us);
    return;
  }
  // A sensor at the antenna measures the air the signals cross last: the troposphere model
  // takes it (a transplanted series says it is not at the antenna).
  if (m.at_antenna)
    apvt_set_surface_met(engine_, m.pressure_pa, m.temperature_k, m.humidity_pct);
}

void Node::on_obs(const void *data, size_t size, int64_t now_us) {
  apvt::obs_epoch_t m;
  if (!decode(data, size, obs_, "apvt.obs_epoch_t", m, now_us)) return;
  auto h = std::make_unique<Held>();
  std::string why;
  if (!to_api(m, h->epoch, why)) {
    reject(obs_, why, now_us);
    return;
  }
  h->t_s = gps_seconds(m.gps_week, m.gps_tow_s);
  if (have_arrived_ && !(h->t_s > arrived_s_)) {
    reject(obs_,
           "epoch " + gps_time_text(m.gps_week, m.gps_tow_s) + " is not after the last one (" +
               gps_time_text(static_cast<int32_t>(std::floor(arrived_s_ / kWeek_s)),
                             std::fmod(arrived_s_, kWeek_s)) +
               ")",
           now_us);
    return;
  }
  have_arrived_ = true;
  arrived_s_ = h->t_s;
  h->obs_sequence = m.sequence;
  h->arrived_us = now_us;
  held_.push_back(std::move(h));
}

bool Node::baro_behind(double t_s) const {
  if (!have_baro_ || baro_last_s_ >= t_s || baro_intervals_s_.empty()) return false;
  std::vector<double> iv(baro_intervals_s_.begin(), baro_intervals_s_.end());
  std::nth_element(iv.begin(), iv.begin() + static_cast<long>(iv.size() / 2), iv.end());
  const double interval = iv[iv.size() / 2];
  const double gap = t_s - baro_last_s_;
  // A sample was due by t (a tenth of the interval, at most 0.1 s, of jitter allowed) and the
  // stream has not stalled: one at or before t may still be on its way. A stalled sensor is
  // not waited for: the engine's own sample-age limit deals with it.
  const double jitter = std::min(0.1 * interval, 0.1);
  return gap >= interval - jitter && gap <= 3.0 * interval;
}

void Node::release(int64_t now_us, bool all) {
  const int64_t budget_us = static_cast<int64_t>(std::llround(bus_.sensor_wait_s * 1e6));
  while (!held_.empty()) {
    Held &h = *held_.front();
    if (!all && baro_behind(h.t_s)) {
      if (now_us - h.arrived_us < budget_us) break;
      ++wait_expired_;
    }
    solve(h, now_us);
    held_.pop_front();
  }
}

void Node::solve(Held &h, int64_t now_us) {
  apvt_solution sol;
  const apvt_status st = apvt_solve(engine_, &h.epoch, &sol);
  // The solution is filled on success and on the solver's own failures (published, mode
  // NONE, flags saying why); any other status (a bad epoch, no memory, an internal error)
  // leaves it unwritten.
  const bool filled = st == APVT_OK || st == APVT_ERR_TOO_FEW_SATS ||
                      st == APVT_ERR_NOT_CONVERGED || st == APVT_ERR_GEOMETRY ||
                      st == APVT_ERR_RESIDUALS;
  if (!filled) {
    reject(obs_,
           "epoch " + gps_time_text(h.epoch.week, h.epoch.tow_s) +
               (st == APVT_ERR_OUT_OF_ORDER
                    ? " is not after the last one (" + gps_time_text(last_week_, last_tow_s_) + ")"
                    : std::string(": ") + apvt_status_str(st)),
           now_us);
    return;
  }
  apvt_sat sats[APVT_MAX_OBS];
  apvt_sat_info view[APVT_MAX_OBS];
  const uint32_t n = std::min<uint32_t>(apvt_last_sats_used(engine_, sats, APVT_MAX_OBS),
                                        APVT_MAX_OBS);
  const uint32_t nv = std::min<uint32_t>(apvt_last_sat_info(engine_, view, APVT_MAX_OBS),
                                         APVT_MAX_OBS);
  apvt::pvt_t p;
  to_message(sol, st, sats, n, view, nv, p);
  p.version = apvt::pvt_t::VERSION;
  p.host_time_us = now_us;
  p.sequence = pvt_.published;
  p.obs_sequence = h.obs_sequence;
  ++epochs_;
  fixes_ += sol.mode != APVT_MODE_NONE;
  last_week_ = h.epoch.week;
  last_tow_s_ = h.epoch.tow_s;
  send(pvt_, p, now_us);
}

void Node::publish_status(bool stopping, int64_t now_us) {
  apvt::status_t s;
  s.version = apvt::status_t::VERSION;
  s.host_time_us = now_us;
  s.sequence = status_.published;
  s.node = "apvt-node";
  s.uptime_s = (now_us - start_us_) * 1e-6;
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
  s.epochs_held = static_cast<int64_t>(held_.size());
  s.sensor_wait_expired = wait_expired_;
  s.last_gps_week = last_week_;
  s.last_gps_tow_s = last_tow_s_;
  s.last_error = last_error_;
  s.last_error_age_s = have_error_ ? (now_us - last_error_us_) * 1e-6 : kNaN;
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
  send(status_, s, now_us);
}

int64_t Node::tick(int64_t now_us) {
  release(now_us, false);
  if (now_us >= next_status_us_) {
    publish_status(false, now_us);
    const int64_t period = static_cast<int64_t>(std::llround(bus_.status_period_s * 1e6));
    // Keep the period's grid; after a stall, restart it from now rather than bursting.
    next_status_us_ += period;
    if (next_status_us_ <= now_us) next_status_us_ = now_us + period;
  }
  int64_t next = next_status_us_ - now_us;
  if (!held_.empty()) {
    const int64_t budget_us = static_cast<int64_t>(std::llround(bus_.sensor_wait_s * 1e6));
    next = std::min(next, std::max<int64_t>(0, held_.front()->arrived_us + budget_us - now_us));
  }
  return next;
}

void Node::flush(int64_t now_us) {
  release(now_us, true);
}

}  // namespace apvt_bus
