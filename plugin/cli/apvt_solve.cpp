// apvt-solve: offline positioning from RINEX files, one CSV (or RTKLIB .pos) row per epoch.
// A thin driver: RINEX readers -> apvt::Engine -> writer. All modelling lives in the library.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "api/config.hpp"
#include "apvt/apvt.h"
#include "cli.hpp"
#include "experiment/fault.hpp"
#include "experiment/scenario.hpp"
#include "experiment/solution_csv.hpp"
#include "formats/rinex_met.hpp"
#include "formats/rinex_nav.hpp"
#include "formats/rinex_obs.hpp"
#include "gnss/geodesy.hpp"
#include "solver/engine.hpp"

namespace {

using namespace apvt;

void usage(FILE *f) {
  std::fprintf(
      f,
      "usage: apvt-solve --obs FILE --nav FILE [--nav FILE]... [--met FILE]\n"
      "                  [--config FILE.ini] [--systems G|C|G,C] [--signal SYS:CODE[,CODE]]...\n"
      "                  [--elevation-mask DEG] --out FILE [--format csv|pos] [--quiet]\n"
      "                  [--sat-report FILE]   per-satellite residuals, elevation, rejects\n"
      "                  [--baro FILE [--baro-time-of-day]] barometer samples (RINEX met)\n"
      "                  [--scenario "
      "open=30m,blocked=60m,start=HH:MM:SS,keep=highest2|best2|C06,C09]\n"
      "                  [--scenario-every 2h] [--ephemeris transmitted|all]\n"
      "                  [--fault SAT,HH:MM:SS,BIAS_M]...  a code step for integrity tests\n"
      "  --met feeds the troposphere model and, unless --baro is given, the barometer.\n"
      "  --baro-time-of-day maps the barometer file's samples onto the observation day by\n"
      "  time of day: a transplanted pressure series, for data sets without a barometer.\n"
      "  RINEX obs 2.10/2.11/3.0x, nav 2/3 (GPS, BDS, mixed), met 2/3; plain or .gz.\n"
      "  --signal C:C2I selects the BDS code (priority list allowed: C:C2I,C2X);\n"
      "  G:C1C likewise for GPS. Command-line options override the --config file.\n"
      "  --ephemeris transmitted (default): each record is used from its transmission time on,\n"
      "  as a live receiver (and apvt-replay) has it; all: every record from the start, as a\n"
      "  post-processor such as rnx2rtkp uses them (for BeiDou, whose records are broadcast at\n"
      "  their toe, the closer record then comes up to 30 min early).\n");
}

struct Args {
  std::string obs, met, baro, config, out, format = "csv", sat_report, scenario, scenario_every;
  bool baro_time_of_day = false;
  bool all_ephemerides = false;
  std::vector<std::string> navs;
  std::vector<std::pair<std::string, std::string>> overrides;  // INI key, value
  std::vector<CodeFault> faults;
  bool quiet = false;
};

bool parse_args(int argc, char **argv, Args &a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&](std::string &dst) {
      return apvt::cli::take_value(argc, argv, i, "apvt-solve", dst);
    };
    std::string v;
    if (k == "--obs") {
      if (!val(a.obs)) return false;
    } else if (k == "--nav") {
      if (!val(v)) return false;
      a.navs.push_back(v);
    } else if (k == "--met") {
      if (!val(a.met)) return false;
    } else if (k == "--config") {
      if (!val(a.config)) return false;
    } else if (k == "--out") {
      if (!val(a.out)) return false;
    } else if (k == "--format") {
      if (!val(a.format)) return false;
    } else if (k == "--systems") {
      if (!val(v)) return false;
      a.overrides.push_back({"PVT.systems", v});
    } else if (k == "--elevation-mask") {
      if (!val(v)) return false;
      a.overrides.push_back({"PVT.elevation_mask", v});
    } else if (k == "--signal") {
      if (!val(v)) return false;
      if (v.size() < 3 || v[1] != ':' || (v[0] != 'G' && v[0] != 'C')) {
        std::fprintf(stderr, "apvt-solve: --signal wants SYS:CODE (G:C1C, C:C2I), got '%s'\n",
                     v.c_str());
        return false;
      }
      a.overrides.push_back({std::string("PVT.signal_") + v[0], v.substr(2)});
    } else if (k == "--baro") {
      if (!val(a.baro)) return false;
    } else if (k == "--baro-time-of-day") {
      a.baro_time_of_day = true;
    } else if (k == "--scenario") {
      if (!val(a.scenario)) return false;
    } else if (k == "--scenario-every") {
      if (!val(a.scenario_every)) return false;
    } else if (k == "--sat-report") {
      if (!val(a.sat_report)) return false;
    } else if (k == "--ephemeris") {
      if (!val(v)) return false;
      if (v != "transmitted" && v != "all") {
        std::fprintf(stderr, "apvt-solve: --ephemeris is transmitted or all, got '%s'\n",
                     v.c_str());
        return false;
      }
      a.all_ephemerides = v == "all";
    } else if (k == "--fault") {
      if (!val(v)) return false;
      CodeFault f;
      std::string why;
      if (!parse_code_fault(v, f, why)) {
        std::fprintf(stderr, "apvt-solve: --fault: %s\n", why.c_str());
        return false;
      }
      a.faults.push_back(f);
    } else if (k == "--quiet") {
      a.quiet = true;
    } else if (k == "--help" || k == "-h") {
      usage(stdout);
      std::exit(0);
    } else {
      std::fprintf(stderr, "apvt-solve: unknown option '%s'\n", k.c_str());
      return false;
    }
  }
  if (a.obs.empty() || a.navs.empty() || a.out.empty()) {
    std::fprintf(stderr, "apvt-solve: --obs, --nav and --out are required\n");
    return false;
  }
  if (a.format != "csv" && a.format != "pos") {
    std::fprintf(stderr, "apvt-solve: --format is csv or pos, got '%s'\n", a.format.c_str());
    return false;
  }
  return true;
}

void print_diagnostics(const Diagnostics &d, bool quiet) {
  const size_t show = quiet ? 0 : 20;
  for (size_t i = 0; i < d.entries.size() && i < show; ++i)
    std::fprintf(stderr, "%s:%ld: %s\n", d.entries[i].file.c_str(), d.entries[i].line,
                 d.entries[i].message.c_str());
  if (d.entries.size() > show && !quiet)
    std::fprintf(stderr, "... %zu more problems\n", d.entries.size() - show);
  if (d.skipped_records)
    std::fprintf(stderr, "apvt-solve: %ld bad records skipped\n", d.skipped_records);
}

std::string num(double v, int prec) {
  if (!std::isfinite(v)) return "";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

double sqvar(double c) {
  return c < 0 ? -std::sqrt(-c) : std::sqrt(c);
}

}  // namespace

int main(int argc, char **argv) {
  Args args;
  if (!parse_args(argc, argv, args)) {
    usage(stderr);
    return 2;
  }
  apvt_config cfg;
  apvt_config_default(&cfg);
  char err[512];
  if (!args.config.empty() &&
      apvt_config_load(&cfg, args.config.c_str(), err, sizeof err) != APVT_OK) {
    std::fprintf(stderr, "apvt-solve: %s\n", err);
    return 2;
  }
  for (const auto &kv : args.overrides) {
    if (apvt_config_set(&cfg, kv.first.c_str(), kv.second.c_str()) != APVT_OK) {
      std::fprintf(stderr, "apvt-solve: bad value '%s' for %s\n", kv.second.c_str(),
                   kv.first.c_str());
      return 2;
    }
  }

  EngineConfig engine_cfg;
  std::string why;
  if (!engine_config_from(cfg, engine_cfg, why)) {
    std::fprintf(stderr, "apvt-solve: %s\n", why.c_str());
    return 2;
  }

  Diagnostics diag;
  RinexObsReader obs;
  if (!obs.open(args.obs, diag)) {
    print_diagnostics(diag, false);
    std::fprintf(stderr, "apvt-solve: cannot read observation file %s\n", args.obs.c_str());
    return 1;
  }

  // The engine looks at the selected systems only: the reader need not parse the others.
  std::vector<Sys> systems;
  if (cfg.use_gps) systems.push_back(Sys::GPS);
  if (cfg.use_bds) systems.push_back(Sys::BDS);
  obs.keep_systems(systems);

  Engine engine(engine_cfg);
  std::vector<NavData> navs(args.navs.size());
  for (size_t i = 0; i < args.navs.size(); ++i) {
    if (!read_rinex_nav(args.navs[i], navs[i], diag)) {
      print_diagnostics(diag, false);
      std::fprintf(stderr, "apvt-solve: cannot read navigation file %s\n", args.navs[i].c_str());
      return 1;
    }
  }

  ObsEpoch epoch;
  const bool have_first = obs.next(epoch, diag);
  // Each record reaches the engine when it was broadcast; the scenario, the experimenter's
  // plan, looks ahead with all of them.
  NavContext all_nav;
  std::vector<std::pair<GpsTime, const Ephemeris *>> pending_eph;
  for (const NavData &n : navs)
    for (const Ephemeris &e : n.ephemerides) {
      all_nav.ephemerides.add(e);
      pending_eph.push_back({args.all_ephemerides ? epoch.time : known_from(e, epoch.time), &e});
    }
  std::stable_sort(pending_eph.begin(), pending_eph.end(),
                   [](const auto &a, const auto &b) { return a.first < b.first; });
  size_t eph_cursor = 0;
  if (have_first) {
    const IonoChoice iono = choose_klobuchar(navs, epoch.time);
    engine.nav().gps_iono = all_nav.gps_iono = iono.gps;
    engine.nav().bds_iono = all_nav.bds_iono = iono.bds;
    if (cfg.iono_klobuchar && iono.gps_defaulted)
      std::fprintf(stderr,
                   "apvt-solve: warning: no nav file of this day has GPS Klobuchar coefficients; "
                   "using the default set\n");
  }

  MetData met, baro;
  if (!args.met.empty() && !read_rinex_met(args.met, met, diag)) {
    print_diagnostics(diag, false);
    std::fprintf(stderr, "apvt-solve: cannot read met file %s\n", args.met.c_str());
    return 1;
  }
  if (!args.baro.empty()) {
    if (!read_rinex_met(args.baro, baro, diag)) {
      print_diagnostics(diag, false);
      std::fprintf(stderr, "apvt-solve: cannot read barometer file %s\n", args.baro.c_str());
      return 1;
    }
  } else {
    baro = met;
  }
  if (args.baro_time_of_day && have_first) {
    // Same time of day, observation date: days are shifted whole, so the diurnal pressure
    // tide stays in phase with the local day of the data.
    transplant_to_day(baro.samples, epoch.time);
    std::fprintf(stderr,
                 "apvt-solve: barometer: %s transplanted onto the observation day by time of day "
                 "(not this station's own pressure)\n",
                 args.baro.c_str());
  }

  // The scenario needs the span of the data to plan its windows: a quick first pass.
  std::unique_ptr<Scenario> scenario;
  if (!args.scenario.empty() && have_first) {
    ScenarioSpec spec;
    std::string serr;
    if (!parse_scenario_options(args.scenario, args.scenario_every, spec, serr)) {
      std::fprintf(stderr, "apvt-solve: %s\n", serr.c_str());
      return 2;
    }
    const GpsTime last = last_epoch_time(args.obs, epoch.time);
    scenario = std::make_unique<Scenario>(spec, epoch.time, last);
    if (scenario->windows().empty()) {
      std::fprintf(stderr, "apvt-solve: --scenario: no window fits in the data\n");
      return 2;
    }
  }

  FILE *out = std::fopen(args.out.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "apvt-solve: cannot write %s\n", args.out.c_str());
    return 1;
  }
  FILE *sat_report = nullptr;
  if (!args.sat_report.empty()) {
    sat_report = std::fopen(args.sat_report.c_str(), "w");
    if (!sat_report) {
      std::fprintf(stderr, "apvt-solve: cannot write %s\n", args.sat_report.c_str());
      return 1;
    }
    std::fprintf(sat_report,
                 "week,tow_s,sat,pseudorange_m,az_deg,el_deg,iono_m,tropo_m,residual_m,sigma_m,"
                 "used,reject\n");
  }
  const bool as_csv = args.format == "csv";
  if (as_csv) {
    std::fprintf(out, "%s\n", csv::header().c_str());
  } else {
    std::fprintf(out, "%% program   : apvt-solve %s\n%% inp file  : %s\n", "0.1.0",
                 args.obs.c_str());
    for (const std::string &n : args.navs) std::fprintf(out, "%% inp file  : %s\n", n.c_str());
    std::fprintf(out,
                 "%% pos mode  : single\n%% elev mask : %.1f deg\n%% ionos opt : %s\n"
                 "%% tropo opt : %s\n%% ephemeris : broadcast\n%% navi sys  : %s%s\n%%\n"
                 "%% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,"
                 "6:ppp,ns=# of satellites)\n"
                 "%%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   "
                 "sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio    "
                 "vn(m/s)    ve(m/s)    vu(m/s)      sdvn     sdve     sdvu    sdvne    sdveu    "
                 "sdvun\n",
                 cfg.elevation_mask_deg, cfg.iono_klobuchar ? "broadcast" : "off",
                 cfg.tropo_saastamoinen ? "saastamoinen" : "off", cfg.use_gps ? "gps " : "",
                 cfg.use_bds ? "compass" : "");
  }

  long n_epochs = 0, n_solved = 0, n_out_of_order = 0;
  size_t met_cursor = 0, baro_cursor = 0;
  for (bool ok = have_first; ok; ok = obs.next(epoch, diag)) {
    ++n_epochs;
    for (; eph_cursor < pending_eph.size() && !(epoch.time < pending_eph[eph_cursor].first);
         ++eph_cursor)
      engine.nav().ephemerides.add(*pending_eph[eph_cursor].second);
    // Sensor samples reach the engine as a live sensor's would: only those already taken.
    // The station's met sensor (--met) also drives the troposphere with its latest sample;
    // when it is the barometer too, only the samples the barometer accepted, as the node
    // does with a sensor at the antenna.
    const bool met_is_baro = args.baro.empty();
    for (; baro_cursor < baro.samples.size() && !(epoch.time < baro.samples[baro_cursor].time);
         ++baro_cursor) {
      const BaroReject r = engine.add_baro_sample(baro.samples[baro_cursor]);
      if (r != BaroReject::None)
        diag.add(args.baro.empty() ? args.met : args.baro, 0,
                 "barometer sample at " + format_civil(baro.samples[baro_cursor].time) +
                     " rejected: " + baro_reject_name(r));
      else if (met_is_baro)
        engine.set_surface_met(baro.samples[baro_cursor]);
    }
    for (; !met_is_baro && met_cursor < met.samples.size() &&
           !(epoch.time < met.samples[met_cursor].time);
         ++met_cursor)
      engine.set_surface_met(met.samples[met_cursor]);
    apply_code_faults(epoch, args.faults);
    Phase phase = Phase::Outside;
    int window = -1;
    if (scenario)
      phase =
          scenario->apply(epoch, window, all_nav, engine.spp_config(), engine.last_position());
    Solution sol;
    if (engine.solve(epoch, sol) == SolveStatus::OutOfOrder) {
      ++n_out_of_order;
      diag.add(args.obs, 0,
               "epoch " + format_civil(epoch.time) + " not after the previous one: skipped");
      continue;
    }
    const bool solved = sol.mode != SolutionMode::None;
    n_solved += solved;
    if (sat_report)
      for (const SatUse &u : sol.sats)
        std::fprintf(sat_report, "%d,%.3f,%s,%s,%s,%s,%s,%s,%s,%s,%d,%s\n", sol.time.week,
                     sol.time.tow_s, sat_name(u.sat).c_str(), num(u.pseudorange_m, 3).c_str(),
                     num(u.azimuth_rad * 180 / M_PI, 2).c_str(),
                     num(u.elevation_rad * 180 / M_PI, 2).c_str(), num(u.iono_m, 3).c_str(),
                     num(u.tropo_m, 3).c_str(), num(u.residual_m, 3).c_str(),
                     num(u.sigma_m, 3).c_str(), u.used ? 1 : 0, u.reject);
    if (as_csv) {
      std::fprintf(out, "%s\n", csv::format_row(csv::record_of(sol, phase, window)).c_str());
    } else if (solved) {
      const Geodetic g = geodetic_from_ecef(sol.position_m);
      const Eigen::Matrix3d R = enu_rotation(g);
      const Eigen::Matrix3d Q = R * sol.covariance_m2 * R.transpose();
      // Velocity as RTKLIB writes it with out-outvel (N, E, U and their sigmas; RTKLIB's
      // signed square roots of the covariances); 0 where no velocity was solved.
      const bool have_v = sol.velocity_mps.allFinite();
      const Eigen::Vector3d v = have_v ? Eigen::Vector3d(R * sol.velocity_mps) : Eigen::Vector3d::Zero();
      const Eigen::Matrix3d Qv = have_v ? Eigen::Matrix3d(R * sol.velocity_covariance_m2ps2 * R.transpose())
                                        : Eigen::Matrix3d::Zero();
      std::fprintf(out,
                   "%s %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f "
                   "%6.1f %10.5f %10.5f %10.5f %8.5f %8.5f %8.5f %8.5f %8.5f %8.5f\n",
                   format_civil(sol.time, 3).c_str(), g.lat_rad * 180 / M_PI,
                   g.lon_rad * 180 / M_PI, g.height_m, 5, sol.n_sats, sqvar(Q(1, 1)),
                   sqvar(Q(0, 0)), sqvar(Q(2, 2)), sqvar(Q(1, 0)), sqvar(Q(0, 2)), sqvar(Q(2, 1)),
                   0.0, 0.0, v.y(), v.x(), v.z(), sqvar(Qv(1, 1)), sqvar(Qv(0, 0)), sqvar(Qv(2, 2)),
                   sqvar(Qv(1, 0)), sqvar(Qv(0, 2)), sqvar(Qv(2, 1)));
    }
  }
  std::fclose(out);
  if (sat_report) std::fclose(sat_report);
  if (!args.quiet && engine.aiding_status().calibrations > 0) {
    const AidingStatus &a = engine.aiding_status();
    std::fprintf(stderr,
                 "apvt-solve: aiding: %ld calibration epochs, clock predictor %s (noise %s, B1 "
                 "%.2f at tau %.0f s; frequency offset %.4f +- %.4f m/s), %ld clock jumps, barometer "
                 "samples %ld accepted / %ld "
                 "rejected, last barometer drift %.2f m/h, %ld carrier-smoothing restarts\n",
                 a.calibrations, a.clock_predictor.c_str(), noise_name(a.noise.type),
                 a.noise.b1_measured, a.noise.tau_s, a.clock_rate_mps, a.clock_rate_sigma_mps,
                 a.clock_jumps, a.baro_counters.accepted,
                 a.baro_counters.rejected(), a.baro_drift_mps * 3600.0, a.smoothing_restarts);
  }
  if (scenario && !args.quiet)
    for (const ScenarioWindow &w : scenario->windows()) {
      std::string kept;
      for (const SatId &s : w.kept) kept += (kept.empty() ? "" : ",") + sat_name(s);
      std::fprintf(stderr,
                   "apvt-solve: window %d: open %s, blocked %s - %s, kept %s (min elevation "
                   "%.1f deg, mean aided PDOP %.1f)\n",
                   w.index, format_civil(w.open_start, 0).c_str(),
                   format_civil(w.block_start, 0).c_str(), format_civil(w.block_end, 0).c_str(),
                   kept.empty() ? "none" : kept.c_str(), w.min_elevation_deg, w.mean_aided_pdop);
    }
  print_diagnostics(diag, args.quiet);
  if (!args.quiet)
    std::fprintf(stderr, "apvt-solve: %ld epochs, %ld solved (%.2f%%), %ld out of order -> %s\n",
                 n_epochs, n_solved, n_epochs ? 100.0 * n_solved / n_epochs : 0.0, n_out_of_order,
                 args.out.c_str());
  return 0;
}
