// apvt-bench-epoch: time per epoch of the engine alone, through the C API a receiver (and
// apvt-node) calls. The files become the bus stream apvt-log-make writes (ephemerides when
// broadcast, the met sensor as barometer, the scenario's blocked phases leaving two
// satellites), converted to the C API's structs beforehand by the node's own converters; only
// apvt_solve is inside the timed interval. Several passes over the day, each on a fresh engine;
// the first one only warms caches and the allocator and is not counted.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "apvt/apvt.h"
#include "convert.hpp"
#include "file_stream.hpp"

#ifndef APVT_SOURCE_DIR
#define APVT_SOURCE_DIR "."
#endif

namespace {

using Clock = std::chrono::steady_clock;

void usage(FILE *f) {
  std::fprintf(
      f,
      "usage: apvt-bench-epoch [--obs FILE --nav FILE --met FILE] [--systems G|C|G,C]\n"
      "                        [--signal SYS:CODE] [--passes N] [--estimator snapshot|filter|both]\n"
      "                        [--scenario SPEC] [--scenario-every 2h] [--set KEY=VALUE]...\n"
      "  Defaults: the USNO day of tests/data/usno-2005-020 (GPS C1C, met sensor as barometer),\n"
      "  scenario open=30m,blocked=60m,start=00:00:00,keep=highest2 every 2h, 6 passes (the\n"
      "  first not counted), both estimators. Prints, per estimator and solution mode, the\n"
      "  epochs timed, their satellites, and the median, p99 and max of apvt_solve [us].\n");
}

struct Step {
  enum Kind { Eph, Iono, Baro, Obs } kind;
  size_t index;  // into the vector of its kind
};

struct Prepared {
  std::vector<Step> steps;
  std::vector<apvt_ephemeris> ephs;
  std::vector<std::pair<apvt_system, std::array<double, 8>>> ionos;
  std::vector<apvt::baro_t> baros;
  std::vector<apvt_obs_epoch> epochs;
};

bool prepare(const std::vector<apvt_sensors::StreamEvent> &events, Prepared &p, std::string &err) {
  for (const apvt_sensors::StreamEvent &e : events) {
    std::string why;
    if (const auto *m = std::get_if<apvt::ephemeris_t>(&e.message)) {
      apvt_ephemeris x;
      if (!apvt_bus::to_api(*m, x, why)) return err = "ephemeris: " + why, false;
      p.steps.push_back({Step::Eph, p.ephs.size()});
      p.ephs.push_back(x);
    } else if (const auto *m = std::get_if<apvt::iono_t>(&e.message)) {
      apvt_system sys;
      std::array<double, 8> ab;
      if (!apvt_bus::to_api(*m, sys, ab.data(), ab.data() + 4, why))
        return err = "iono: " + why, false;
      p.steps.push_back({Step::Iono, p.ionos.size()});
      p.ionos.push_back({sys, ab});
    } else if (const auto *m = std::get_if<apvt::baro_t>(&e.message)) {
      if (!apvt_bus::check_baro(*m, why)) return err = "barometer: " + why, false;
      p.steps.push_back({Step::Baro, p.baros.size()});
      p.baros.push_back(*m);
    } else if (const auto *m = std::get_if<apvt::obs_epoch_t>(&e.message)) {
      apvt_obs_epoch x;
      if (!apvt_bus::to_api(*m, x, why)) return err = "epoch: " + why, false;
      p.steps.push_back({Step::Obs, p.epochs.size()});
      p.epochs.push_back(x);
    }
  }
  return true;
}

struct Sample {
  double us;
  uint8_t mode;
  uint16_t n_sats;
};

// One pass over the stream on a fresh engine; the solve times and modes go to out.
bool run_pass(const Prepared &p, const apvt_config &cfg, std::vector<Sample> &out,
              std::string &err) {
  apvt_engine *eng = nullptr;
  if (apvt_create(&cfg, &eng) != APVT_OK) return err = "apvt_create failed", false;
  apvt_solution sol;
  for (const Step &s : p.steps) {
    switch (s.kind) {
      case Step::Eph:
        apvt_add_ephemeris(eng, &p.ephs[s.index]);
        break;
      case Step::Iono:
        apvt_set_klobuchar(eng, p.ionos[s.index].first, p.ionos[s.index].second.data(),
                           p.ionos[s.index].second.data() + 4);
        break;
      case Step::Baro: {
        // As apvt-node does: every sample to the altimeter, an accepted sample of a sensor at
        // the antenna to the troposphere too.
        const apvt::baro_t &m = p.baros[s.index];
        if (apvt_add_baro_sample(eng, m.gps_week, m.gps_tow_s, m.pressure_pa, m.temperature_k) ==
                APVT_OK &&
            m.at_antenna)
          apvt_set_surface_met(eng, m.pressure_pa, m.temperature_k, m.humidity_pct);
        break;
      }
      case Step::Obs: {
        const Clock::time_point t0 = Clock::now();
        const apvt_status st = apvt_solve(eng, &p.epochs[s.index], &sol);
        const Clock::time_point t1 = Clock::now();
        if (st == APVT_ERR_OUT_OF_ORDER || st == APVT_ERR_ARGUMENT || st == APVT_ERR_INTERNAL ||
            st == APVT_ERR_NO_MEMORY) {
          apvt_destroy(eng);
          return err = std::string("apvt_solve: ") + apvt_status_str(st), false;
        }
        out.push_back({std::chrono::duration<double, std::micro>(t1 - t0).count(), sol.mode,
                       sol.n_sats});
        break;
      }
    }
  }
  apvt_destroy(eng);
  return true;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::ceil(q / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k ? k - 1 : 0)];
}

}  // namespace

int main(int argc, char **argv) {
  const std::string data = std::string(APVT_SOURCE_DIR) + "/tests/data/usno-2005-020/";
  std::string obs = data + "usno0200.05o.gz", nav = data + "brdc0200.05n.gz",
              met = data + "usno0200.05m.gz", systems = "G", estimators = "both";
  std::string scenario = "open=30m,blocked=60m,start=00:00:00,keep=highest2", every = "2h";
  std::vector<std::string> signals, sets;
  int passes = 6;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has = i + 1 < argc;
    if (k == "--help" || k == "-h") {
      usage(stdout);
      return 0;
    } else if (has && k == "--obs") {
      obs = argv[++i];
    } else if (has && k == "--nav") {
      nav = argv[++i];
    } else if (has && k == "--met") {
      met = argv[++i];
    } else if (has && k == "--systems") {
      systems = argv[++i];
    } else if (has && k == "--signal") {
      signals.push_back(argv[++i]);
    } else if (has && k == "--passes") {
      passes = std::atoi(argv[++i]);
    } else if (has && k == "--estimator") {
      estimators = argv[++i];
    } else if (has && k == "--scenario") {
      scenario = argv[++i];
    } else if (has && k == "--scenario-every") {
      every = argv[++i];
    } else if (has && k == "--set") {
      sets.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "apvt-bench-epoch: unknown option or missing value: '%s'\n",
                   k.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (passes < 2) {
    std::fprintf(stderr, "apvt-bench-epoch: --passes must be at least 2 (the first warms up)\n");
    return 2;
  }
  std::vector<std::string> which;
  if (estimators == "both")
    which = {"snapshot", "filter"};
  else
    which = {estimators};

  apvt_config cfg;
  apvt_config_default(&cfg);
  std::vector<std::pair<std::string, std::string>> kv = {{"PVT.systems", systems}};
  for (const std::string &s : signals) {
    const size_t c = s.find(':');
    if (c == std::string::npos) {
      std::fprintf(stderr, "apvt-bench-epoch: --signal wants SYS:CODE, not '%s'\n", s.c_str());
      return 2;
    }
    kv.push_back({"PVT.signal_" + s.substr(0, c), s.substr(c + 1)});
  }
  for (const std::string &s : sets) {
    const size_t c = s.find('=');
    if (c == std::string::npos) {
      std::fprintf(stderr, "apvt-bench-epoch: --set wants KEY=VALUE, not '%s'\n", s.c_str());
      return 2;
    }
    kv.push_back({s.substr(0, c), s.substr(c + 1)});
  }
  for (const auto &p : kv)
    if (apvt_config_set(&cfg, p.first.c_str(), p.second.c_str()) != APVT_OK) {
      std::fprintf(stderr, "apvt-bench-epoch: bad value '%s' for %s\n", p.second.c_str(),
                   p.first.c_str());
      return 2;
    }

  apvt_sensors::FileStreamOptions fo;
  fo.source.obs = obs;
  fo.source.navs = {nav};
  fo.source.cfg = cfg;
  fo.source.scenario = scenario;
  fo.source.scenario_every = every;
  fo.baro_path = met;
  fo.baro_at_antenna = true;
  apvt_bus::BusConfig bus;
  std::vector<apvt_sensors::StreamEvent> events;
  apvt_sensors::StreamSummary sum;
  apvt::Diagnostics diag;
  std::string err;
  if (!apvt_sensors::build_file_stream(fo, bus.channels, events, sum, err, diag)) {
    std::fprintf(stderr, "apvt-bench-epoch: %s\n", err.c_str());
    return 1;
  }
  Prepared prep;
  if (!prepare(events, prep, err)) {
    std::fprintf(stderr, "apvt-bench-epoch: %s\n", err.c_str());
    return 1;
  }
  std::printf("apvt-bench-epoch: %s: %zu epochs (%ld in blocked phases), %zu ephemerides; %d "
              "passes, the first not counted\n",
              obs.c_str(), prep.epochs.size(), sum.blocked_epochs, prep.ephs.size(), passes);
  std::printf("%-9s %-10s %7s %7s %9s %9s %9s %9s\n", "estimator", "mode", "epochs", "sats",
              "mean_us", "p50_us", "p99_us", "max_us");
  for (const std::string &est : which) {
    apvt_config c = cfg;
    if (apvt_config_set(&c, "PVT.estimator", est.c_str()) != APVT_OK) {
      std::fprintf(stderr, "apvt-bench-epoch: unknown estimator '%s'\n", est.c_str());
      return 2;
    }
    std::vector<Sample> all;
    for (int pass = 0; pass < passes; ++pass) {
      std::vector<Sample> one;
      one.reserve(prep.epochs.size());
      if (!run_pass(prep, c, one, err)) {
        std::fprintf(stderr, "apvt-bench-epoch: %s\n", err.c_str());
        return 1;
      }
      if (pass > 0) all.insert(all.end(), one.begin(), one.end());
    }
    std::map<int, std::vector<const Sample *>> by_mode;
    for (const Sample &s : all) by_mode[s.mode].push_back(&s);
    for (const auto &m : by_mode) {
      std::vector<double> us;
      int lo = 1 << 30, hi = 0;
      double total = 0;
      for (const Sample *s : m.second) {
        us.push_back(s->us);
        total += s->us;
        lo = std::min(lo, static_cast<int>(s->n_sats));
        hi = std::max(hi, static_cast<int>(s->n_sats));
      }
      const std::string sats = std::to_string(lo) + "-" + std::to_string(hi);
      std::printf("%-9s %-10s %7zu %7s %9.2f %9.2f %9.2f %9.2f\n", est.c_str(),
                  apvt_mode_str(static_cast<apvt_mode>(m.first)), us.size(), sats.c_str(),
                  total / static_cast<double>(us.size()), percentile(us, 50), percentile(us, 99),
                  percentile(us, 100));
    }
  }
  return 0;
}
