#include "experiment/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gnss/geodesy.hpp"

namespace apvt {

const char *phase_name(Phase p) {
  switch (p) {
    case Phase::Open:
      return "open";
    case Phase::Blocked:
      return "blocked";
    default:
      return "-";
  }
}

bool parse_duration_s(const std::string &t, double &s) {
  if (t.empty()) return false;
  char *end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(v) || v < 0) return false;
  const std::string unit(end);
  if (unit.empty() || unit == "s")
    s = v;
  else if (unit == "m" || unit == "min")
    s = 60 * v;
  else if (unit == "h")
    s = 3600 * v;
  else
    return false;
  return true;
}

bool parse_scenario_options(const std::string &scenario, const std::string &every,
                            ScenarioSpec &spec, std::string &err) {
  std::string why;
  if (!parse_scenario(scenario, spec, why)) {
    err = "--scenario: " + why;
    return false;
  }
  if (!every.empty() && !parse_duration_s(every, spec.every_s)) {
    err = "--scenario-every: '" + every + "' is not a duration (2h, 90m, 3600)";
    return false;
  }
  return true;
}

namespace {

bool parse_hms(const std::string &t, double &sod) {
  int h = 0, m = 0;
  double sec = 0;
  char tail = 0;
  const int n = std::sscanf(t.c_str(), "%d:%d:%lf%c", &h, &m, &sec, &tail);
  if (n < 2 || n > 3 || h < 0 || h > 23 || m < 0 || m > 59 || sec < 0 || sec >= 60) return false;
  sod = h * 3600.0 + m * 60.0 + sec;
  return true;
}

bool parse_sat(const std::string &t, SatId &s) {
  if (t.size() < 2) return false;
  s.sys = sys_from_letter(t[0]);
  char *end = nullptr;
  const long prn = std::strtol(t.c_str() + 1, &end, 10);
  if (s.sys == Sys::Unknown || *end || prn <= 0 || prn > 99) return false;
  s.prn = static_cast<int>(prn);
  return true;
}

}  // namespace

bool parse_scenario(const std::string &text, ScenarioSpec &spec, std::string &err) {
  // Items are comma separated; a bare satellite name continues a keep= list.
  size_t pos = 0;
  bool in_keep_list = false;
  while (pos <= text.size()) {
    size_t end = text.find(',', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    SatId sat;
    if (eq == std::string::npos) {
      if (in_keep_list && parse_sat(item, sat)) {
        spec.keep_list.push_back(sat);
        continue;
      }
      err = "scenario item '" + item + "' is not key=value";
      return false;
    }
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    in_keep_list = false;
    if (k == "open" || k == "blocked") {
      double d;
      if (!parse_duration_s(v, d) || d <= 0) {
        err = "scenario " + k + "='" + v + "' is not a duration (30m, 1h, 90s)";
        return false;
      }
      (k == "open" ? spec.open_s : spec.blocked_s) = d;
    } else if (k == "start") {
      if (!parse_hms(v, spec.start_sod_s)) {
        err = "scenario start='" + v + "' is not HH:MM[:SS]";
        return false;
      }
    } else if (k == "keep") {
      if (v == "highest2") {
        spec.keep = KeepPolicy::Highest2;
      } else if (v == "best2") {
        spec.keep = KeepPolicy::Best2;
      } else if (parse_sat(v, sat)) {
        spec.keep = KeepPolicy::List;
        spec.keep_list = {sat};
        in_keep_list = true;
      } else {
        err = "scenario keep='" + v + "' is not highest2, best2 or a satellite list (C06,C09)";
        return false;
      }
    } else if (k == "every") {
      if (!parse_duration_s(v, spec.every_s)) {
        err = "scenario every='" + v + "' is not a duration";
        return false;
      }
    } else {
      err = "unknown scenario item '" + k + "'";
      return false;
    }
  }
  if (spec.every_s > 0 && spec.every_s < spec.open_s + spec.blocked_s) {
    err = "scenario windows overlap: every is shorter than open + blocked";
    return false;
  }
  return true;
}

Scenario::Scenario(const ScenarioSpec &spec, const GpsTime &first, const GpsTime &last)
    : spec_(spec) {
  // Windows start at the given time of day on the day of the first epoch, then every
  // every_s; only windows that fit inside the data are kept.
  const double sod_first = std::fmod(first.tow_s, 86400.0);
  GpsTime start = first + (spec.start_sod_s - sod_first);
  if (start < first && spec.every_s <= 0) start = start + 86400.0;
  for (int i = 0;; ++i) {
    ScenarioWindow w;
    w.index = static_cast<int>(windows_.size());
    w.open_start = start;
    w.block_start = start + spec.open_s;
    w.block_end = w.block_start + spec.blocked_s;
    if (last < w.block_end - 1e-6) break;
    if (!(w.open_start < first)) windows_.push_back(w);
    if (spec.every_s <= 0) break;
    start = start + spec.every_s;
    if (i > 100000) break;
  }
}

Phase Scenario::phase_at(const GpsTime &t, int &window) const {
  for (const ScenarioWindow &w : windows_) {
    if (t < w.open_start || !(t < w.block_end)) continue;
    window = w.index;
    return t < w.block_start ? Phase::Open : Phase::Blocked;
  }
  window = -1;
  return Phase::Outside;
}

void Scenario::choose(ScenarioWindow &w, const ObsEpoch &epoch, const NavContext &nav,
                      const SppConfig &cfg, const Eigen::Vector3d &pos) {
  const Geodetic g = geodetic_from_ecef(pos);
  const Eigen::Matrix3d R = enu_rotation(g);
  const int n_samples = std::max(2, static_cast<int>(spec_.blocked_s / 60.0) + 1);
  struct Track {
    SatId sat;
    int slot;
    double min_el = 1e9;
    std::vector<Eigen::Vector3d> los;  // ENU per sample
  };
  std::vector<Track> tracks;
  for (const SatObs &so : epoch.sats) {
    double pr;
    if (!select_code(so, cfg, pr)) continue;
    const bool listed =
        std::find(spec_.keep_list.begin(), spec_.keep_list.end(), so.sat) != spec_.keep_list.end();
    if (spec_.keep == KeepPolicy::List && !listed) continue;
    Track tr;
    tr.sat = so.sat;
    tr.slot = system_slot(so.sat.sys, cfg);
    bool ok = true;
    for (int k = 0; k < n_samples && ok; ++k) {
      const GpsTime t = w.block_start + spec_.blocked_s * k / (n_samples - 1);
      const StoredEphemeris *eph = nav.ephemerides.select(so.sat, t);
      SatState st;
      if (!eph || !sat_state(*eph, t, st)) {
        ok = false;
        break;
      }
      double az, el;
      azimuth_elevation(g, st.position_m - pos, az, el);
      tr.min_el = std::min(tr.min_el, el);
      tr.los.push_back(R * (st.position_m - pos).normalized());
    }
    // A satellite that sets during the blockage is no street-canyon survivor.
    if (!ok || (spec_.keep != KeepPolicy::List && tr.min_el < cfg.elevation_mask_rad)) continue;
    tracks.push_back(tr);
  }
  // Mean CLOCK_BARO PDOP of a set of survivors over the blocked phase.
  auto mean_pdop_of = [&](const std::vector<const Track *> &set) {
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < set.front()->los.size(); ++k) {
      std::vector<Eigen::Vector3d> los;
      std::vector<int> slot;
      for (const Track *t : set) {
        los.push_back(t->los[k]);
        slot.push_back(t->slot);
      }
      const Dops d = geometry_dops(los, slot, true, true);
      if (std::isfinite(d.pdop)) {
        sum += d.pdop;
        ++n;
      }
    }
    return n ? sum / n : kNaN;
  };
  auto mean_pdop = [&](const Track &a, const Track &b) { return mean_pdop_of({&a, &b}); };
  if (spec_.keep == KeepPolicy::List) {
    // Every listed satellite tracked at block start stays, however many were listed.
    if (tracks.empty()) return;
    std::vector<const Track *> set;
    double min_el = 1e9;
    for (const Track &t : tracks) {
      set.push_back(&t);
      w.kept.push_back(t.sat);
      min_el = std::min(min_el, t.min_el);
    }
    w.min_elevation_deg = min_el * 180.0 / M_PI;
    w.mean_aided_pdop = mean_pdop_of(set);
    return;
  }
  int ia = -1, ib = -1;
  if (spec_.keep == KeepPolicy::Best2) {
    double best = 1e300;
    for (size_t i = 0; i < tracks.size(); ++i)
      for (size_t j = i + 1; j < tracks.size(); ++j) {
        const double p = mean_pdop(tracks[i], tracks[j]);
        if (std::isfinite(p) && p < best) {
          best = p;
          ia = static_cast<int>(i);
          ib = static_cast<int>(j);
        }
      }
  } else {
    // Highest minimum elevation of the pair = the two individually highest minima.
    std::vector<int> order(tracks.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return tracks[a].min_el > tracks[b].min_el; });
    if (order.size() >= 2) {
      ia = order[0];
      ib = order[1];
    }
  }
  if (ia < 0) return;  // fewer than two survivors: this epoch keeps nothing, the next one chooses
  w.kept = {tracks[ia].sat, tracks[ib].sat};
  w.min_elevation_deg = std::min(tracks[ia].min_el, tracks[ib].min_el) * 180.0 / M_PI;
  w.mean_aided_pdop = mean_pdop(tracks[ia], tracks[ib]);
}

Phase Scenario::apply(ObsEpoch &epoch, int &window, const NavContext &nav, const SppConfig &cfg,
                      const Eigen::Vector3d &pos) {
  const Phase p = phase_at(epoch.time, window);
  if (p != Phase::Blocked) return p;
  ScenarioWindow &w = windows_[window];
  if (!w.chosen) {
    // choose() keeps nothing when this epoch has too few survivors: the next epoch tries.
    choose(w, epoch, nav, cfg, pos);
    w.chosen = !w.kept.empty();
    if (w.chosen) w.chosen_at = epoch.time;
  }
  std::vector<SatObs> kept;
  for (SatObs &so : epoch.sats)
    if (std::find(w.kept.begin(), w.kept.end(), so.sat) != w.kept.end())
      kept.push_back(std::move(so));
  epoch.sats = std::move(kept);
  return p;
}

}  // namespace apvt
