#include "simulator.hpp"

#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include "constellation.hpp"
#include "formats/rinex_nav.hpp"
#include "gnss/corrections.hpp"
#include "random.hpp"

#ifndef APVT_SIM_DATA_DIR
#define APVT_SIM_DATA_DIR "sensors/sim/data"
#endif

namespace apvt_sim {

using apvt::GpsTime;
using apvt::SatId;
using apvt::Sys;

namespace {

constexpr double kC = apvt::kSpeedOfLight_mps;
constexpr uint64_t kConstellationSeed = 2020;

// The error processes of one satellite's signal, each its own random stream.
struct SatProcess {
  Random rng;
  GaussMarkov sis, iono, mp_code, mp_phase;
  bool tracking = false, seen = false;
  double ambiguity_cycles = 0;
  bool lli = false;
  SatProcess(uint64_t seed, const SatId &s)
      : rng(seed, 0x5A7 + 1000 * static_cast<uint64_t>(s.sys) + static_cast<uint64_t>(s.prn)),
        // Broadcast orbit and clock: 0.5 m (GPS) / 0.8 m (BeiDou) signal-in-space range error
        // (IGS comparisons of the broadcast products), changing over hours.
        sis(s.sys == Sys::BDS ? 0.8 : 0.5, 7200, rng),
        // Per-satellite part of the Klobuchar model's error, relative.
        iono(0.1, 3600, rng),
        // Unit processes, scaled by the surroundings when used.
        mp_code(1.0, 5.0, rng),
        mp_phase(1.0, 5.0, rng) {}
};

struct Signal {
  const char *code, *carrier, *doppler, *cn0;
  double freq_hz;
};

Signal signal_of(Sys s) {
  if (s == Sys::BDS) return {"C2I", "L2I", "D2I", "S2I", apvt::kFreqBdsB1I_hz};
  return {"C1C", "L1C", "D1C", "S1C", apvt::kFreqGpsL1_hz};
}

apvt::ObsValue value(const char *code, double v, uint8_t lli = 0) {
  apvt::ObsValue o;
  std::memcpy(o.code.data(), code, std::min<size_t>(3, std::strlen(code)));
  o.value = v;
  o.lli = lli;
  return o;
}

}  // namespace

std::string default_nav_path() {
  return std::string(APVT_SIM_DATA_DIR) + "/nominal_2020-06-25.nav.gz";
}

bool simulate(const SimOptions &o, SimOutput &out, std::string &err,
              const std::function<void(double)> &progress) {
  out = SimOutput();
  const OscillatorClass *oc = find_oscillator(o.clock);
  if (!oc) {
    err = "--clock is tcxo, ocxo, csac, rb, cs or hmaser, got '" + o.clock + "'";
    return false;
  }
  Route route;
  if (!make_route(o.route, o.canyon, route, err)) return false;
  if (!(o.duration_s > 0) || !(o.interval_s > 0)) {
    err = "duration and interval must be positive";
    return false;
  }

  // Navigation data: the receiver decodes these very records.
  apvt::NavContext nav;
  if (o.nav == "generate") {
    const GpsTime t_ref{o.start.week, 0.0};
    // The same sky for every seed: runs differ in their noise, not in their constellation.
    out.ephemerides = generate_ephemerides(nominal_constellation(kConstellationSeed), t_ref,
                                           o.start - 7200.0, o.duration_s + 4 * 3600.0,
                                           kConstellationSeed);
    out.gps_iono = out.bds_iono = default_klobuchar_gps();
  } else {
    const std::string path = o.nav.empty() ? default_nav_path() : o.nav;
    apvt::NavData nd;
    apvt::Diagnostics diag;
    if (!apvt::read_rinex_nav(path, nd, diag)) {
      err = "cannot read navigation file " + path +
            (diag.entries.empty() ? "" : ": " + diag.entries.front().message);
      return false;
    }
    out.ephemerides = nd.ephemerides;
    out.gps_iono = nd.gps_iono.valid ? nd.gps_iono : apvt::default_klobuchar();
    out.bds_iono = nd.bds_iono;
  }
  std::vector<SatId> sats;
  for (const apvt::Ephemeris &e : out.ephemerides) {
    if ((e.sat.sys == Sys::GPS && !o.use_gps) || (e.sat.sys == Sys::BDS && !o.use_bds)) continue;
    nav.ephemerides.add(e);
    if (std::find(sats.begin(), sats.end(), e.sat) == sats.end()) sats.push_back(e.sat);
  }
  std::sort(sats.begin(), sats.end());
  nav.gps_iono = out.gps_iono;
  nav.bds_iono = out.bds_iono;
  bool any = false;
  for (const SatId &s : sats) any = any || nav.ephemerides.select(s, o.start) != nullptr;
  if (!any) {
    err = "the navigation data do not cover " + apvt::format_civil(o.start, 0) +
          " (the default file covers 2020-06-25; use --nav FILE or --nav generate)";
    return false;
  }

  const Trajectory traj(route, o.origin, o.duration_s + 60);
  Oscillator osc(*oc, o.seed, o.steering);
  const Weather weather(o.weather, o.seed, o.start - 60, o.duration_s + 180);
  Barometer baro(o.barometer, o.seed);
  Random rng(o.seed, 0xA1);
  GaussMarkov iono_common(0.3, 3 * 3600.0, rng);  // the Klobuchar model's day-scale error
  GaussMarkov zwd_m(0.03, 7200.0, rng);           // zenith wet delay the model misses
  std::map<SatId, std::unique_ptr<SatProcess>> procs;
  std::unique_ptr<apvt::Scenario> scenario;
  apvt::SppConfig signals;  // the scenario's code choice: the default priority lists
  if (!o.keep.empty()) {
    apvt::ScenarioSpec spec;
    if (!apvt::parse_scenario_options(o.keep, o.keep_every, spec, err)) return false;
    scenario = std::make_unique<apvt::Scenario>(spec, o.start, o.start + o.duration_s);
  }

  const size_t n = static_cast<size_t>(std::floor(o.duration_s / o.interval_s + 1e-9)) + 1;
  out.epochs.reserve(n);
  out.epochs_by_count.assign(13, 0);
  const double mask = o.tracking_mask_deg * apvt::kDegToRad;
  for (size_t k = 0; k < n; ++k) {
    const double dt = o.interval_s;
    if (k > 0) {
      osc.advance(dt);
      out.clock_steps += osc.stepped();
      iono_common.step(dt, rng);
      zwd_m.step(dt, rng);
    }
    const GpsTime t_r = o.start + static_cast<double>(k) * dt;
    const double dtr = osc.bias_s(), ydr = osc.drift();
    const GpsTime t = t_r - dtr;
    const TrajectoryState st = traj.at(t - o.start);
    const apvt::Geodetic g = apvt::geodetic_from_ecef(st.position_m);
    const apvt::MetSample air = weather.air(t, st.height_m);
    apvt::ObsEpoch ep;
    ep.time = t_r;
    std::vector<RangeError> errors;
    for (const SatId &sat : sats) {
      auto &slot = procs[sat];
      if (!slot) slot = std::make_unique<SatProcess>(o.seed, sat);
      SatProcess &p = *slot;
      if (k > 0) {
        p.sis.step(dt, p.rng);
        p.iono.step(dt, p.rng);
        p.mp_code.step(dt, p.rng);
        p.mp_phase.step(dt, p.rng);
      }
      const apvt::StoredEphemeris *rec = nav.ephemerides.select(sat, t);
      if (!rec) {
        p.tracking = false;
        continue;
      }
      // Light time, the satellite at transmission seen in the frame of reception.
      double tau = 0.075;
      apvt::SatState ss;
      Eigen::Vector3d rs = Eigen::Vector3d::Zero();
      for (int it = 0; it < 6; ++it) {
        apvt::sat_state(*rec, t - tau, ss);
        rs = apvt::rotate_earth(ss.position_m, tau);
        tau = (rs - st.position_m).norm() / kC;
      }
      const Eigen::Vector3d los = rs - st.position_m;
      const double rho = los.norm();
      double az, el;
      apvt::azimuth_elevation(g, los, az, el);
      if (el < mask || el < traj.mask_rad(st, az)) {
        p.tracking = false;
        continue;
      }
      if (!p.tracking) {
        // A new arc: a new ambiguity, and after an outage the receiver flags the slip.
        p.ambiguity_cycles = std::round((p.rng.uniform() - 0.5) * 2e6);
        p.lli = p.seen;
        out.slips += p.seen;
        p.tracking = p.seen = true;
      } else {
        p.lli = false;
      }
      const Signal sig = signal_of(sat.sys);
      const double lambda = kC / sig.freq_hz;
      const double sin_el = std::sin(el);
      const double cn0 = 34.0 + 14.0 * std::sqrt(sin_el) - (st.in_canyon ? 3.0 : 0.0) +
                         0.5 * p.rng.normal();
      // Code tracking noise from C/N0: 0.25 m at 45 dB-Hz, as 1 / sqrt(C/N0).
      const double sigma_code = 0.25 * std::pow(10.0, (45.0 - cn0) / 20.0);
      // Multipath: reflections off the facades are what a canyon adds.
      const double mp_scale = (st.in_canyon ? 1.0 : 0.2) / std::sqrt(sin_el);
      const double M = mp_scale * p.mp_code.value();
      const double m = 0.005 * mp_scale * p.mp_phase.value();
      double iono = 0;
      if (sat.sys == Sys::BDS) {
        iono = nav.bds_iono.valid
                   ? apvt::klobuchar_bds_m(nav.bds_iono, g, az, el,
                                           (t + apvt::kBdtMinusGpst_s).tow_s)
                   : apvt::klobuchar_gps_m(nav.gps_iono, g, az, el, t.tow_s) *
                         std::pow(apvt::kFreqGpsL1_hz / sig.freq_hz, 2);
      } else {
        iono = apvt::klobuchar_gps_m(nav.gps_iono, g, az, el, t.tow_s);
      }
      const double iono_model = iono;
      const double iono_gps_model = apvt::klobuchar_gps_m(nav.gps_iono, g, az, el, t.tow_s) *
                                    std::pow(apvt::kFreqGpsL1_hz / sig.freq_hz, 2);
      iono *= std::max(0.0, 1.0 + iono_common.value() + p.iono.value());
      const double tropo_model = apvt::saastamoinen_m(g, el, air.pressure_pa, air.temperature_k,
                                                      air.humidity_pct / 100.0);
      const double tropo = tropo_model + zwd_m.value() / sin_el;
      const double tgd = apvt::group_delay_s(*rec, sig.code);
      const double sis = p.sis.value();
      const double P = rho + kC * dtr - kC * (ss.clock_s - tgd) + iono + tropo + sis + M +
                       sigma_code * p.rng.normal();
      errors.push_back({sat, az, el,
                        P - (rho + kC * dtr - kC * (ss.clock_s - tgd) + iono_model + tropo_model),
                        iono_model, iono_gps_model, apvt::saastamoinen_m(g, el) - tropo_model});
      const double phase_m = rho + kC * dtr - kC * ss.clock_s - iono + tropo + sis + m +
                             p.ambiguity_cycles * lambda + 0.002 * p.rng.normal();
      const double range_rate = (ss.velocity_mps - st.velocity_mps).dot(los / rho);
      const double doppler =
          -(range_rate + kC * ydr - kC * ss.clock_drift_sps) / lambda + 0.05 * p.rng.normal();
      apvt::SatObs so;
      so.sat = sat;
      so.values.push_back(value(sig.code, P));
      so.values.push_back(value(sig.carrier, phase_m / lambda, p.lli ? 1 : 0));
      so.values.push_back(value(sig.doppler, doppler));
      so.values.push_back(value(sig.cn0, std::round(cn0 * 4) / 4));
      ep.sats.push_back(so);
    }
    TruthEpoch tr;
    tr.time = t_r;
    tr.position_m = st.position_m;
    tr.velocity_mps = st.velocity_mps;
    tr.clock_bias_m = kC * dtr;
    tr.clock_drift_mps = kC * ydr;
    tr.in_canyon = st.in_canyon;
    apvt::Phase phase = st.open_sky_phase ? apvt::Phase::Open : apvt::Phase::Blocked;
    int window = 0;
    std::vector<SatId> kept;
    if (scenario) {
      phase = scenario->apply(ep, window, nav, signals, st.position_m);
      if (window >= 0 && phase == apvt::Phase::Blocked)
        kept = scenario->windows()[static_cast<size_t>(window)].kept;
    }
    ++out.epochs_by_count[std::min<size_t>(ep.sats.size(), out.epochs_by_count.size() - 1)];
    out.epochs.push_back(std::move(ep));
    out.truth.push_back(tr);
    out.phase.push_back(phase);
    out.window.push_back(window);
    out.kept.push_back(kept);
    out.range_errors.push_back(std::move(errors));
    if (progress && k % 600 == 0) progress(static_cast<double>(k) / static_cast<double>(n));
  }
  // The barometer: its own sampling on the GPS time line, at the antenna's true height.
  const double period = 1.0 / o.barometer.rate_hz;
  for (double s = 0; s <= o.duration_s + 1e-9; s += period) {
    const GpsTime ts = o.start + s;
    const TrajectoryState st = traj.at(s);
    out.baro.push_back(baro.read(weather.air(ts, st.height_m)));
  }
  if (progress) progress(1.0);
  return true;
}

}  // namespace apvt_sim
