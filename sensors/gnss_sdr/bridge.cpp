#include "bridge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "api/config.hpp"
#include "apvt/bridge_status_t.hpp"
#include "apvt/receiver_pvt_t.hpp"
#include "gnss/constants.hpp"
#include "gnss/ephemeris.hpp"
#include "gnss/geodesy.hpp"
#include "lnav.hpp"
#include "messages.hpp"
#include "proto/galileo_ephemeris.pb.h"
#include "proto/gps_ephemeris.pb.h"
#include "proto/monitor_pvt.pb.h"
#include "proto/nav_message.pb.h"
#include "proto/synchro.pb.h"

namespace apvt_gnss_sdr {

using apvt::GpsTime;
using apvt::SatId;
using apvt::Sys;

namespace {

// A channel that went quiet must not hold an epoch open for long: 60 ms is three receiver
// epochs (20 ms), far below the output interval.
constexpr double kEpochWait_s = 0.06;
// A channel that has sent nothing for this long (host time: rx_time steps at the first fix)
// no longer holds epochs open; nor does an epoch this much older than the newest one.
constexpr int64_t kActiveChannel_us = 100000;
constexpr double kActiveChannel_s = 0.1;
// The receiver's clock correction at its first fix steps rx_time forward by 0.24-0.28 s;
// consecutive epochs are 20 ms apart.
constexpr double kFixStep_s = 0.1;
// A receiver whose clock is steered to GPS time reports offsets of nanoseconds; before its
// first fix 0.0.17 sends one solution with tens of milliseconds.
constexpr double kSteeredClock_s = 1e-3;
// Ground to GPS/Galileo/BeiDou MEO and IGSO/GEO: 19,100-42,000 km; relative pseudoranges before
// the fix were -3.5e6..+7.5e6 m.
constexpr double kMinRange_m = 1.8e7, kMaxRange_m = 4.4e7;
// A carrier that moved more than this against the integrated Doppler has slipped (clean
// tracking stays within 0.11 cycles per 20 ms).
constexpr double kSlipCycles = 0.5;
constexpr double kMaxContinuityGap_s = 1.0;
constexpr double kWeek_s = 604800.0;
constexpr int64_t kGpsEpochUnix_s = 315964800;

// Drop reasons: one name per rule, as they appear in bridge_status_t.
const char *const kNoDecode = "does not decode";
const char *const kStale = "stale or repeated rx_time on its channel";
const char *const kBadItem = "bad channel id or rx_time";
const char *const kBeforeFix = "before the receiver's first fix (relative pseudorange)";
const char *const kIdle = "idle channel";
const char *const kInvalidPr = "pseudorange not valid";
const char *const kUnknownSystem = "unknown system";
const char *const kSystemNotUsed = "system not solved (PVT.systems)";
const char *const kUnknownSignal = "signal not known or not in PVT.signal_*";
const char *const kUnhealthy = "satellite unhealthy (ephemeris health)";
const char *const kImplausible = "pseudorange not plausible";
const char *const kTwice = "satellite on two channels";
const char *const kLate = "late for its epoch";
const char *const kNoWeek = "epoch before the GPS week is known";
const char *const kNoPosition = "blocked epoch without a receiver position";
const char *const kBetween = "epoch between output times (--rate-hz)";
const char *const kRepeatedEph = "repeated ephemeris";
const char *const kBadEph = "unusable ephemeris";
const char *const kOtherSystemEph = "ephemeris of a system not decoded";
const char *const kPvtNotSteered = "receiver fix before its clock was steered";
const char *const kPvtBad = "receiver fix not plausible";
const char *const kPvtBetween = "receiver fix between output times";
const char *const kNavBad = "navigation subframe malformed";
const char *const kNavOtherSystem = "navigation data of a system not decoded";
const char *const kRepeatedIono = "repeated Klobuchar set";

struct SignalName {
  char system;
  const char *receiver;  // GNSS-SDR's signal name
  const char *rinex;     // RINEX 3 code of its pseudorange
};
// GNSS-SDR's signal names (Channel.signal) to RINEX 3 codes, as the receiver's own RINEX
// writer names them.
const SignalName kSignals[] = {
    {'G', "1C", "C1C"}, {'G', "2S", "C2S"}, {'G', "L5", "C5Q"}, {'E', "1B", "C1C"},
    {'E', "5X", "C5Q"}, {'E', "7X", "C7Q"}, {'C', "B1", "C2I"}, {'C', "B3", "C6I"},
    {'C', "B2", "C7I"}, {'R', "1G", "C1C"}, {'R', "2G", "C2C"},
};

const char *rinex_code(char system, const std::string &signal) {
  for (const SignalName &s : kSignals)
    if (s.system == system && signal == s.receiver) return s.rinex;
  return nullptr;
}

// The C strings GNSS-SDR sends for idle channels are NULs.
std::string printable(const std::string &s) {
  std::string o;
  for (char c : s) o += (c >= 32 && c < 127) ? c : '?';
  return o;
}

std::string tow_text(double tow_s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", tow_s);
  return b;
}

bool finite_all(std::initializer_list<double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

const char *stream_name(Stream s) {
  static const char *const kNames[] = {"monitor", "ephemeris", "pvt", "navdata"};
  return kNames[static_cast<int>(s)];
}

struct Bridge::Item {
  int channel;
  SatId sat;
  const char *code;
  double rx_s, pseudorange_m, carrier_cycles, doppler_hz, cn0_dbhz;
  bool half_cycle;
};

struct Bridge::Pending {
  double rx_s;
  int64_t last_us;
  std::vector<Item> items;
};

struct Bridge::Track {
  SatId sat;
  uint64_t acq_stamp;
  double rx_s, phase_cycles, doppler_hz;
};

Bridge::Bridge(const BridgeOptions &o, Sink sink, int64_t start_us)
    : o_(o), sink_(std::move(sink)), start_us_(start_us) {
  next_status_us_ = start_us + static_cast<int64_t>(o.status_period_s * 1e6);
  apvt::EngineConfig ec;
  std::string why;
  if (!apvt::engine_config_from(o.cfg, ec, why)) {
    error_ = why;
    return;
  }
  spp_ = ec.spp;
  if (!(o.rate_hz > 0 && o.rate_hz <= 50)) {
    error_ = "--rate-hz must be in (0, 50] (the receiver's epochs are 20 ms apart)";
    return;
  }
  if (!o.scenario.empty()) {
    apvt::ScenarioSpec spec;
    if (!apvt::parse_scenario_options(o.scenario, o.scenario_every, spec, why)) {
      error_ = why;
      return;
    }
    spec_ = spec;
  }
}

Bridge::~Bridge() = default;

int64_t Bridge::drops(const std::string &reason) const {
  const auto it = drops_.find(reason);
  return it == drops_.end() ? 0 : it->second;
}

void Bridge::drop(const std::string &reason, const std::string &detail, int64_t n) {
  int64_t &c = drops_[reason];
  const bool first = c == 0;
  c += n;
  // What every healthy receiver stream has is counted, but is no "last problem".
  static const std::set<std::string> kRoutine = {kIdle,        kBetween,       kPvtBetween,
                                                 kRepeatedEph, kRepeatedIono,  kBeforeFix,
                                                 kUnhealthy,   kSystemNotUsed, kPvtNotSteered};
  const std::string what = reason + (detail.empty() ? "" : ": " + detail);
  if (!kRoutine.count(reason)) last_error_ = what;
  if (first && on_new_reason_) on_new_reason_(what);
}

void Bridge::reject(Stream s, const std::string &reason, const std::string &detail) {
  ++streams_[static_cast<int>(s)].rejected;
  drop(std::string(stream_name(s)) + ": " + reason, detail);
}

template <class T>
void Bridge::send(const std::string &channel, T &msg, int64_t now_us) {
  int64_t &seq = sequence_[channel];
  apvt_sensors::stamp(msg, seq++, now_us);
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  sink_(channel, bytes, now_us);
}

void Bridge::feed(Stream s, const uint8_t *data, size_t size, int64_t now_us) {
  ++streams_[static_cast<int>(s)].received;
  switch (s) {
    case Stream::Monitor:
      on_monitor(data, size, now_us);
      break;
    case Stream::Ephemeris:
      on_ephemeris(data, size, now_us);
      break;
    case Stream::Pvt:
      on_pvt(data, size, now_us);
      break;
    case Stream::NavData:
      on_navdata(data, size, now_us);
      break;
  }
}

// ---- time ----------------------------------------------------------------------------------

int Bridge::resolve_week10(int w) const {
  if (w >= 1024) return w;  // already continuous
  int start = o_.week_window_start;
  if (start < 0) {
    // The window that ends at the host's week: a live signal is never from the future.
    const int host_week = static_cast<int>((start_us_ / 1000000 - kGpsEpochUnix_s) / 604800);
    start = host_week - 1023;
  }
  return start + (((w - start) % 1024) + 1024) % 1024;
}

void Bridge::set_week_reference(int week, double tow_s) {
  have_week_ = true;
  ref_week_ = week;
  ref_tow_s_ = tow_s;
}

bool Bridge::week_at(double tow_s, int &week) const {
  if (!have_week_) return false;
  const double d = tow_s - ref_tow_s_;
  week = ref_week_ + (d < -kWeek_s / 2 ? 1 : d > kWeek_s / 2 ? -1 : 0);
  return true;
}

bool Bridge::on_grid(double tow_s) const {
  const double x = tow_s * o_.rate_hz;
  return std::fabs(x - std::round(x)) < 1e-6 * o_.rate_hz;
}

// ---- Monitor -------------------------------------------------------------------------------

void Bridge::on_monitor(const uint8_t *data, size_t size, int64_t now_us) {
  apvt::gnss_sdr::Observables msg;
  if (!msg.ParseFromArray(data, static_cast<int>(size))) {
    reject(Stream::Monitor, kNoDecode, std::to_string(size) + " bytes");
    return;
  }
  if (msg.observable_size() == 0) {
    reject(Stream::Monitor, kNoDecode, "no observation in the datagram");
    return;
  }
  for (const apvt::gnss_sdr::Synchro &g : msg.observable()) {
    const double rx = g.rx_time_s();
    if (g.channel_id() < 0 || g.channel_id() > 1023 || !std::isfinite(rx) || rx < 0 ||
        rx >= kWeek_s) {
      drop(kBadItem, "channel " + std::to_string(g.channel_id()) + " rx_time " + tow_text(rx));
      continue;
    }
    // The receiver repeats old items of its ring buffer: per channel, time only moves on.
    const auto last = last_rx_.find(g.channel_id());
    if (last != last_rx_.end() && !(rx > last->second)) {
      drop(kStale, "channel " + std::to_string(g.channel_id()) + " rx_time " + tow_text(rx));
      continue;
    }
    last_rx_[g.channel_id()] = rx;
    last_report_us_[g.channel_id()] = now_us;
    if (!fixed_ && have_rx_ && rx - max_rx_ > kFixStep_s) {
      fixed_ = true;
      first_fix_tow_s_ = rx;
    }
    if (!have_rx_) first_rx_ = rx;
    if (have_rx_ && rx > max_rx_ + 1e-9) previous_max_rx_ = max_rx_;
    have_rx_ = true;
    max_rx_ = std::max(max_rx_, rx);
    if (!fixed_ || rx < first_fix_tow_s_) {
      drop(kBeforeFix, "rx_time " + tow_text(rx));
      continue;
    }
    if (have_closed_ && rx <= closed_rx_ + 1e-9) {
      drop(kLate, "channel " + std::to_string(g.channel_id()) + " rx_time " + tow_text(rx));
      continue;
    }
    // Keyed by receive time in microseconds: every channel of an epoch carries the same
    // rx_time, and during the Monitor's floods the channels of consecutive epochs interleave.
    std::unique_ptr<Pending> &slot = pending_[std::llround(rx * 1e6)];
    if (!slot) {
      slot = std::make_unique<Pending>();
      slot->rx_s = rx;
    }
    Pending &pend = *slot;
    pend.last_us = now_us;

    const std::string &sys = g.system();
    const bool idle = sys.empty() || sys[0] == '\0' || g.prn() == 0;
    auto lose_track = [&] {
      const auto t = tracks_.find(g.channel_id());
      if (t == tracks_.end()) return;
      slipped_.insert(t->second->sat);
      tracks_.erase(t);
    };
    if (idle || !g.pseudorange_valid()) {
      lose_track();
      drop(idle ? kIdle : kInvalidPr, "channel " + std::to_string(g.channel_id()));
      continue;
    }
    const std::string which = "channel " + std::to_string(g.channel_id()) + " " + printable(sys) +
                              std::to_string(g.prn()) + " rx_time " + tow_text(rx);
    const Sys s = sys.size() == 1 ? apvt::sys_from_letter(sys[0]) : Sys::Unknown;
    if (s == Sys::Unknown || g.prn() > 255) {
      lose_track();
      drop(kUnknownSystem, which);
      continue;
    }
    const SatId sat{s, static_cast<int>(g.prn())};
    // Continuity of the carrier, checked at the receiver's full rate so that a slip between
    // two output epochs is still seen: same satellite, no re-acquisition, no long gap, and
    // the phase moved as the Doppler says.
    const double phase_cycles = g.carrier_phase_rad() / (2 * M_PI);
    auto &tr = tracks_[g.channel_id()];
    if (tr && tr->sat == sat) {
      const double dt = rx - tr->rx_s;
      const double moved = phase_cycles - tr->phase_cycles;
      const double expected = -0.5 * (g.carrier_doppler_hz() + tr->doppler_hz) * dt;
      if (tr->acq_stamp != g.acq_samplestamp_samples() || dt > kMaxContinuityGap_s ||
          !(std::fabs(moved - expected) <= kSlipCycles))
        slipped_.insert(sat);
    } else {
      if (tr) slipped_.insert(tr->sat);
      slipped_.insert(sat);
      tr = std::make_unique<Track>();
      tr->sat = sat;
    }
    tr->acq_stamp = g.acq_samplestamp_samples();
    tr->rx_s = rx;
    tr->phase_cycles = phase_cycles;
    tr->doppler_hz = g.carrier_doppler_hz();

    if (apvt::system_slot(s, spp_) < 0) {
      drop(kSystemNotUsed, which);
      continue;
    }
    const char *code = rinex_code(sys[0], g.signal());
    const std::vector<std::string> &prio = s == Sys::GPS ? spp_.gps_codes : spp_.bds_codes;
    if (!code || std::find(prio.begin(), prio.end(), code) == prio.end()) {
      drop(kUnknownSignal, which + " signal '" + printable(g.signal()) + "'");
      continue;
    }
    if (s == Sys::GPS) {
      const auto h = health_.find(sat.prn);
      if (h != health_.end() && h->second != 0) {
        drop(kUnhealthy, which + " health " + std::to_string(h->second));
        continue;
      }
    }
    const double pr = g.pseudorange_m();
    if (!(pr > kMinRange_m && pr < kMaxRange_m)) {
      drop(kImplausible, which + " " + std::to_string(pr) + " m");
      continue;
    }
    if (!on_grid(rx)) continue;  // not published: counted once per epoch when it closes
    Item it{g.channel_id(),         sat,          code,           rx, pr, phase_cycles,
            g.carrier_doppler_hz(), g.cn0_dbhz(), !g.word_valid()};
    if (!std::isfinite(it.carrier_cycles)) it.carrier_cycles = apvt::kNaN;
    bool twice = false;
    for (const Item &o : pend.items) twice = twice || o.sat == sat;
    if (twice) {
      drop(kTwice, which);
      continue;
    }
    pend.items.push_back(it);
  }
  close_complete(now_us);
}

void Bridge::close_complete(int64_t now_us) {
  // The oldest open epoch is complete once every channel still reporting has moved on to its
  // receive time or beyond: an item for it arriving later would fail the per-channel filter.
  // Still reporting: it reported for the receive time before the newest, or for the last
  // epoch closed, or just now (the stream pauses for 100 ms and more during the Monitor's
  // floods and at the first fix, when rx_time also steps). The
  // first epoch the bridge sees cannot know the channels yet; it, and one far behind the
  // newest, are closed when a later epoch is far enough ahead (or by the timeout in tick).
  while (!pending_.empty()) {
    const double t = pending_.begin()->second->rx_s;
    bool complete = t < max_rx_ - kActiveChannel_s;
    if (!complete && first_rx_ < t - 1e-9) {
      complete = true;
      for (const auto &c : last_rx_) {
        const bool active = now_us - last_report_us_[c.first] < kActiveChannel_us ||
                            c.second >= previous_max_rx_ - 1e-9 ||
                            (have_closed_ && c.second >= closed_rx_ - 1e-9);
        if (active && c.second < t - 1e-9) complete = false;
      }
    }
    if (!complete) return;
    close_epoch(now_us);
  }
}

void Bridge::close_epoch(int64_t now_us) {
  if (pending_.empty()) return;
  std::unique_ptr<Pending> p = std::move(pending_.begin()->second);
  pending_.erase(pending_.begin());
  have_closed_ = true;
  closed_rx_ = p->rx_s;
  if (!on_grid(p->rx_s)) {
    drop(kBetween, "", 1);
    return;
  }
  publish_epoch(*p, now_us);
}

void Bridge::publish_epoch(Pending &p, int64_t now_us) {
  int week;
  if (!week_at(p.rx_s, week)) {
    drop(kNoWeek, "rx_time " + tow_text(p.rx_s));
    return;
  }
  apvt::ObsEpoch epoch;
  epoch.time = GpsTime{week, p.rx_s};
  std::sort(p.items.begin(), p.items.end(),
            [](const Item &a, const Item &b) { return a.sat < b.sat; });
  for (const Item &it : p.items) {
    apvt::SatObs so;
    so.sat = it.sat;
    auto value = [&](char kind, double v, uint8_t lli) {
      apvt::ObsValue ov;
      ov.code = {kind, it.code[1], it.code[2], 0};
      ov.value = v;
      ov.lli = lli;
      so.values.push_back(ov);
    };
    const uint8_t lli =
        static_cast<uint8_t>((slipped_.count(it.sat) ? 1 : 0) | (it.half_cycle ? 2 : 0));
    value('C', it.pseudorange_m, 0);
    value('L', it.carrier_cycles, lli);
    value('D', it.doppler_hz, 0);
    value('S', it.cn0_dbhz, 0);
    epoch.sats.push_back(so);
  }
  apvt::Phase phase = apvt::Phase::Outside;
  int window = -1;
  if (spec_) {
    if (!scenario_) {
      // A live run has no end: windows are planned a week ahead of the first epoch.
      scenario_ = std::make_unique<apvt::Scenario>(*spec_, epoch.time, epoch.time + kWeek_s);
      if (scenario_->windows().empty() && !scenario_warned_) {
        scenario_warned_ = true;
        last_error_ = "scenario: no window starts after the first epoch";
      }
    }
    phase = scenario_->phase_at(epoch.time, window);
    const std::optional<Eigen::Vector3d> &pos =
        o_.position_m ? o_.position_m : receiver_position_m_;
    if (phase == apvt::Phase::Blocked && !scenario_->windows()[window].chosen && !pos) {
      drop(kNoPosition, "rx_time " + tow_text(p.rx_s));
      return;
    }
    phase = scenario_->apply(epoch, window, nav_, spp_, pos ? *pos : Eigen::Vector3d::Zero());
  }
  for (const apvt::SatObs &so : epoch.sats) slipped_.erase(so.sat);
  apvt::obs_epoch_t m = apvt_sensors::obs_message(epoch, spp_, o_.receiver);
  send(o_.channels.obs, m, now_us);
  ++epochs_;
  ++streams_[static_cast<int>(Stream::Monitor)].published;
  max_publish_delay_s_ = std::max(max_publish_delay_s_, (now_us - p.last_us) * 1e-6);
  if (o_.record_timing) timings_.push_back({p.rx_s, p.last_us, now_us});
  if (spec_) {
    static const std::vector<SatId> kNone;
    apvt::scenario_t sm = apvt_sensors::scenario_message(
        epoch.time, phase, window, window >= 0 ? scenario_->windows()[window].kept : kNone);
    send(o_.channels.scenario, sm, now_us);
  }
}

// ---- ephemerides ---------------------------------------------------------------------------

void Bridge::on_ephemeris(const uint8_t *data, size_t size, int64_t now_us) {
  if (size < 1) {
    reject(Stream::Ephemeris, kNoDecode, "empty datagram");
    return;
  }
  const char letter = static_cast<char>(data[0]);
  if (letter == 'E') {
    apvt::gnss_sdr::GalileoEphemeris g;
    if (!g.ParseFromArray(data + 1, static_cast<int>(size - 1)) || g.prn() < 1 || g.prn() > 36 ||
        g.toe_s() < 0 || g.toe_s() >= kWeek_s ||
        !finite_all({g.sqrt_a_sqrt_m(), g.e(), g.m0_rad(), g.af0_s()}) ||
        !(g.sqrt_a_sqrt_m() > 0)) {
      reject(Stream::Ephemeris, kNoDecode, "Galileo record, " + std::to_string(size) + " bytes");
      return;
    }
    if (!gal_seen_.insert({g.prn(), g.toe_s(), g.iod_nav()}).second) {
      drop(kRepeatedEph, "E" + std::to_string(g.prn()));
      return;
    }
    ++galileo_ephemerides_;
    return;
  }
  if (letter != 'G') {
    reject(Stream::Ephemeris, kOtherSystemEph,
           "system letter '" + printable(std::string(1, letter)) + "'");
    return;
  }
  apvt::gnss_sdr::GpsEphemeris g;
  if (!g.ParseFromArray(data + 1, static_cast<int>(size - 1))) {
    reject(Stream::Ephemeris, kNoDecode, "GPS record, " + std::to_string(size) + " bytes");
    return;
  }
  const std::string name = "G" + std::to_string(g.prn());
  if (g.prn() < 1 || g.prn() > 32 || g.week() < 0 || g.tow_s() < 0 || g.tow_s() >= kWeek_s ||
      g.toe_s() < 0 || g.toe_s() >= kWeek_s || g.toc_s() < 0 || g.toc_s() >= kWeek_s) {
    reject(Stream::Ephemeris, kBadEph, name + ": PRN, week or times out of range");
    return;
  }
  // A record cut short at a field boundary still parses (the message is not length-prefixed):
  // the fields go from the last number down, and a real record always has its week and HOW
  // time (fields 24, 25), so their absence says the datagram was truncated.
  if (g.week() == 0 || g.tow_s() == 0) {
    reject(Stream::Ephemeris, kNoDecode, name + ": no week or HOW time (truncated?)");
    return;
  }
  if (g.iode_sf2() != g.iode_sf3() || (g.iodc() & 0xFF) != g.iode_sf2()) {
    drop(kBadEph, name + ": IODE " + std::to_string(g.iode_sf2()) + "/" +
                      std::to_string(g.iode_sf3()) + " and IODC " + std::to_string(g.iodc()) +
                      " are of different uploads");
    return;
  }
  if (!gps_seen_.insert({g.prn(), g.toe_s(), g.iode_sf2()}).second) {
    drop(kRepeatedEph, name);
    return;
  }
  const int week = resolve_week10(g.week());
  const GpsTime sent{week, static_cast<double>(g.tow_s())};
  apvt::Ephemeris e;
  e.sat = SatId{Sys::GPS, g.prn()};
  e.toe = apvt::nearest_week(g.toe_s(), sent);
  e.toc = apvt::nearest_week(g.toc_s(), sent);
  e.ttr = sent;
  e.toe_sow_s = g.toe_s();
  e.week = e.toe.week;
  e.af0_s = g.af0_s();
  e.af1_sps = g.af1_s_per_s();
  e.af2_sps2 = g.af2_s_per_s2();
  e.crs_m = g.crs_m();
  e.crc_m = g.crc_m();
  e.cus_rad = g.cus_rad();
  e.cuc_rad = g.cuc_rad();
  e.cis_rad = g.cis_rad();
  e.cic_rad = g.cic_rad();
  e.delta_n_radps = g.delta_n_rad_per_s();
  e.m0_rad = g.m0_rad();
  e.e = g.e();
  e.sqrt_a_sqrtm = g.sqrt_a_sqrt_m();
  e.omega0_rad = g.omega0_rad();
  e.i0_rad = g.i0_rad();
  e.omega_rad = g.omega_rad();
  e.omega_dot_radps = g.omega_dot_rad_per_s();
  e.idot_radps = g.idot_rad_per_s();
  e.tgd_s = {g.tgd_s(), 0.0};
  e.iode = g.iode_sf2();
  e.iodc = g.iodc();
  e.health = g.health();
  e.ura_m = apvt::ura_m_from_index(g.ura_index());
  // IS-GPS-200 20.3.4.4: flag 0 is 4 h; 1 is longer, 6 h for the IODCs of normal operations.
  e.fit_interval_h = g.fit_interval_extended() ? 6 : 4;
  if (const char *problem = apvt::ephemeris_problem(e)) {
    gps_seen_.erase({g.prn(), g.toe_s(), g.iode_sf2()});
    drop(kBadEph, name + ": " + problem);
    return;
  }
  set_week_reference(week, g.tow_s());
  health_[g.prn()] = g.health();
  nav_.ephemerides.add(e);
  apvt::ephemeris_t m = apvt_sensors::ephemeris_message(e);
  send(o_.channels.ephemeris, m, now_us);
  ++ephemerides_;
  ++streams_[static_cast<int>(Stream::Ephemeris)].published;
}

// ---- the receiver's PVT --------------------------------------------------------------------

void Bridge::on_pvt(const uint8_t *data, size_t size, int64_t now_us) {
  apvt::gnss_sdr::MonitorPvt p;
  if (!p.ParseFromArray(data, static_cast<int>(size))) {
    reject(Stream::Pvt, kNoDecode, std::to_string(size) + " bytes");
    return;
  }
  const Eigen::Vector3d r(p.x_m(), p.y_m(), p.z_m());
  const std::string at = "rx_time " + tow_text(p.rx_time_s());
  if (!finite_all({p.rx_time_s(), p.x_m(), p.y_m(), p.z_m(), p.clock_offset_s()}) ||
      p.rx_time_s() < 0 || p.rx_time_s() >= kWeek_s || r.norm() < 6.0e6 || r.norm() > 1.0e8) {
    drop(kPvtBad, at);
    return;
  }
  // Cut short at a field boundary the message still parses; what it lost (geodetic position,
  // DOPs) then disagrees with its ECEF position.
  const apvt::Geodetic geo = apvt::geodetic_from_ecef(r);
  if (std::fabs(geo.lat_rad * 180 / M_PI - p.lat_deg()) > 1e-5 ||
      std::fabs(std::remainder(geo.lon_rad * 180 / M_PI - p.lon_deg(), 360.0)) > 1e-5 ||
      !(p.pdop() > 0)) {
    reject(Stream::Pvt, kNoDecode, at + ": geodetic position or DOPs missing (truncated?)");
    return;
  }
  if (!(std::fabs(p.clock_offset_s()) < kSteeredClock_s)) {
    drop(kPvtNotSteered, at + " clock offset " + std::to_string(p.clock_offset_s()) + " s");
    return;
  }
  // A bridge started after the receiver's fix sees no step of rx_time: a steered fix says the
  // pseudoranges from its time on are absolute.
  if (!fixed_) {
    fixed_ = true;
    first_fix_tow_s_ = p.rx_time_s();
  }
  if (p.week() > 0)
    set_week_reference(resolve_week10(static_cast<int>(p.week() % 1024)), p.rx_time_s());
  receiver_position_m_ = r;
  if (!o_.relay_receiver_pvt) return;
  if (!on_grid(p.rx_time_s())) {
    drop(kPvtBetween, "");
    return;
  }
  int week;
  if (!week_at(p.rx_time_s(), week)) {
    drop(kNoWeek, at);
    return;
  }
  apvt::receiver_pvt_t m;
  m.source = o_.receiver;
  m.gps_week = week;
  m.gps_tow_s = p.rx_time_s();
  m.ecef_m[0] = p.x_m();
  m.ecef_m[1] = p.y_m();
  m.ecef_m[2] = p.z_m();
  m.lat_deg = p.lat_deg();
  m.lon_deg = p.lon_deg();
  m.height_m = p.height_m();
  m.velocity_ecef_mps[0] = p.vx_mps();
  m.velocity_ecef_mps[1] = p.vy_mps();
  m.velocity_ecef_mps[2] = p.vz_mps();
  m.clock_bias_m = p.clock_offset_s() * apvt::kSpeedOfLight_mps;
  m.clock_drift_mps = p.clock_drift_ppm() * 1e-6 * apvt::kSpeedOfLight_mps;
  const double c[9] = {p.cov_xx_m2(), p.cov_xy_m2(), p.cov_zx_m2(), p.cov_xy_m2(), p.cov_yy_m2(),
                       p.cov_yz_m2(), p.cov_zx_m2(), p.cov_yz_m2(), p.cov_zz_m2()};
  std::memcpy(m.covariance_ecef_m2, c, sizeof c);
  m.gdop = p.gdop();
  m.pdop = p.pdop();
  m.hdop = p.hdop();
  m.vdop = p.vdop();
  m.n_sats = static_cast<int16_t>(std::min<uint32_t>(p.valid_sats(), 999));
  m.solution_status = static_cast<int16_t>(std::min<uint32_t>(p.solution_status(), 999));
  send(o_.channels.receiver_pvt, m, now_us);
  ++receiver_fixes_;
  ++streams_[static_cast<int>(Stream::Pvt)].published;
}

// ---- navigation data -----------------------------------------------------------------------

void Bridge::on_navdata(const uint8_t *data, size_t size, int64_t now_us) {
  apvt::gnss_sdr::NavMessage n;
  if (!n.ParseFromArray(data, static_cast<int>(size))) {
    reject(Stream::NavData, kNoDecode, std::to_string(size) + " bytes");
    return;
  }
  if (n.system() != "G" || n.signal() != "1C") {
    drop(kNavOtherSystem, printable(n.system()) + " " + printable(n.signal()));
    return;
  }
  LnavSubframe sf;
  std::string why;
  if (!decode_lnav(n.bits(), sf, why)) {
    reject(Stream::NavData, kNavBad, "G" + std::to_string(n.prn()) + ": " + why);
    return;
  }
  if (sf.week10 >= 0) {
    // The HOW is the start of the next subframe: the week holds at the end of this one.
    const double tow = std::fmod(sf.how_tow_s - 6.0 + kWeek_s, kWeek_s);
    set_week_reference(resolve_week10(sf.week10), tow);
  }
  if (sf.klobuchar.valid) offer_klobuchar(sf.klobuchar, "G" + std::to_string(n.prn()), now_us);
}

void Bridge::offer_klobuchar(const apvt::KlobucharParams &k, const std::string &source,
                             int64_t now_us) {
  if (iono_sent_.valid && iono_sent_.alpha == k.alpha && iono_sent_.beta == k.beta) {
    drop(kRepeatedIono, source);
    return;
  }
  iono_sent_ = k;
  nav_.gps_iono = k;
  apvt::iono_t m = apvt_sensors::iono_message(Sys::GPS, k);
  send(o_.channels.iono, m, now_us);
  ++ionos_;
  ++streams_[static_cast<int>(Stream::NavData)].published;
}

// ---- time passing, status ------------------------------------------------------------------

int64_t Bridge::tick(int64_t now_us) {
  const int64_t wait_us = static_cast<int64_t>(kEpochWait_s * 1e6);
  while (!pending_.empty() && now_us - pending_.begin()->second->last_us >= wait_us)
    close_epoch(now_us);
  if (now_us >= next_status_us_) {
    publish_status(false, now_us);
    const int64_t period = static_cast<int64_t>(o_.status_period_s * 1e6);
    while (next_status_us_ <= now_us) next_status_us_ += period;
  }
  int64_t next = next_status_us_ - now_us;
  if (!pending_.empty())
    next = std::min(next, pending_.begin()->second->last_us + wait_us - now_us);
  return std::max<int64_t>(0, next);
}

void Bridge::finish(int64_t now_us) {
  while (!pending_.empty()) close_epoch(now_us);
  publish_status(true, now_us);
}

void Bridge::publish_status(bool stopping, int64_t now_us) {
  apvt::bridge_status_t m;
  m.bridge = "apvt-gnss-sdr-bridge";
  m.uptime_s = (now_us - start_us_) * 1e-6;
  m.stopping = stopping;
  for (int i = 0; i < kStreams; ++i) {
    apvt::channel_stats_t c;
    c.channel = stream_name(static_cast<Stream>(i));
    c.received = streams_[i].received;
    c.rejected = streams_[i].rejected;
    c.lost = 0;
    c.published = streams_[i].published;
    m.streams.push_back(c);
  }
  m.n_streams = kStreams;
  for (const auto &d : drops_) {
    m.drop_reason.push_back(d.first);
    m.drop_count.push_back(d.second);
  }
  m.n_drops = static_cast<int16_t>(drops_.size());
  m.epochs = epochs_;
  m.ephemerides = ephemerides_;
  m.ionos = ionos_;
  m.receiver_fixes = receiver_fixes_;
  m.galileo_ephemerides = galileo_ephemerides_;
  int week = -1;
  m.first_fix_week = fixed_ && week_at(first_fix_tow_s_, week) ? week : -1;
  m.first_fix_tow_s = fixed_ ? first_fix_tow_s_ : apvt::kNaN;
  m.max_publish_delay_s = max_publish_delay_s_;
  m.last_error = last_error_;
  send(o_.channels.bridge_status, m, now_us);
}

std::vector<std::string> Bridge::scenario_lines() const {
  std::vector<std::string> out;
  if (!scenario_) return out;
  for (const apvt::ScenarioWindow &w : scenario_->windows()) {
    if (!w.chosen) continue;
    std::string kept;
    for (const SatId &s : w.kept) kept += (kept.empty() ? "" : ",") + apvt::sat_name(s);
    char b[200];
    std::snprintf(b, sizeof b,
                  "window %d: blocked from %s, kept %s from %s (min elevation %.1f deg)", w.index,
                  apvt::format_civil(w.block_start, 1).c_str(), kept.c_str(),
                  apvt::format_civil(w.chosen_at, 1).c_str(), w.min_elevation_deg);
    out.push_back(b);
  }
  return out;
}

}  // namespace apvt_gnss_sdr
