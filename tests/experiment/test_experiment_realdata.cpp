// The paper's experiment on the real days, with the default configuration, held to the aiding
// issue's acceptance figures (decided before these runs, from the paper's Table 4):
//  - USNO 2005-020 (GPS C1, real clock and barometer), windows every 2 h, keep=highest2:
//    median over windows of the blocked-phase RMSE E <= 4.5 m, N <= 4.5 m, U <= 3.0 m, std U
//    <= 0.8 m, and every blocked epoch fixed from 2 satellites.
//  - Both days (USNO; ESBC 2020-177 BDS C2I and C6I with the transplanted POTS pressure):
//    misleading information (valid and error above a protection level) <= 0.1 % of the
//    valid blocked epochs, and every epoch with aided PDOP > 6 flagged PDOP_HIGH.
//  - USNO with its met file cut to one record per 30 min: every blocked epoch still fixed.
//  - The filter estimator (the filter issue's goals, decided before the runs): with `vehicle`
//    dynamics, USNO median E, N, U <= 2.5 m and ESBC C2I N <= 10 m; with `static`, USNO E,
//    N <= 1.5 m; valid >= 50 % of the blocked epochs; misleading information as above.
// apvt-solve runs from APVT_BIN on ../shared/data; the tables are printed for the record.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "experiment/report.hpp"
#include "cmocka_wrap.hpp"

using namespace apvt;
using namespace apvt::report;

namespace {

/// Runs the experiment with apvt-solve and loads its CSV.
bool run(const std::string &args, const char *tag, ScenarioCsv &sol) {
  const std::string bin = apvt_test_path("APVT_BIN", "apvt-solve");
  const std::string out =
      "/tmp/apvt_experiment_" + std::string(tag) + "_" + std::to_string(getpid()) + ".csv";
  const std::string cmd =
      bin + " " + args +
      " --scenario open=30m,blocked=60m,start=00:00:00,keep=highest2 --scenario-every 2h --out " +
      out + " --quiet";
  if (std::system(cmd.c_str()) != 0) {
    print_error("failed: %s\n", cmd.c_str());
    return false;
  }
  std::string err;
  const bool ok = load_solution(out, sol, err);
  if (!ok) print_error("%s\n", err.c_str());
  std::remove(out.c_str());
  return ok;
}

struct Result {
  Values median;
  Integrity blocked;
  size_t windows = 0;
  double min_two_sat_pct = 100.0;
};

Result analyse(ScenarioCsv &sol, const double truth[3], const char *name) {
  compute_errors(sol, truth);
  Result r;
  const std::vector<WindowStats> ws = window_stats(sol, truth);
  r.windows = ws.size();
  std::printf("%s: %zu windows\n  win kept        rmsE   rmsN   rmsU   stdU  PDOPmed  2sat%%\n",
              name, ws.size());
  for (const WindowStats &w : ws) {
    std::printf("  %3ld %-9s %6.2f %6.2f %6.2f %6.2f %8.2f %6.1f\n", w.window, w.kept.c_str(),
                w.blocked.rmse[0], w.blocked.rmse[1], w.blocked.rmse[2], w.blocked.std_dev[2],
                w.pdop_median, w.two_sat_pct);
    if (w.two_sat_pct < r.min_two_sat_pct) r.min_two_sat_pct = w.two_sat_pct;
  }
  r.median = median_values(ws);
  std::printf("  median        %6.2f %6.2f %6.2f %6.2f %8.2f\n", r.median[10], r.median[11],
              r.median[12], r.median[16], r.median[17]);
  r.blocked = integrity(sol, Phase::Blocked);
  std::printf(
      "  blocked: %zu epochs, %zu fixed, %zu valid, %zu misleading, PDOP>6 %zu (%zu flagged)\n",
      r.blocked.epochs, r.blocked.fixed, r.blocked.valid, r.blocked.mi, r.blocked.pdop_high,
      r.blocked.pdop_high_flagged);
  return r;
}

void assert_integrity(const Result &r) {
  assert_true(r.blocked.epochs > 1000);
  // <= 0.1 % of the valid epochs misleading; with fewer than 1000 valid that means none.
  assert_true(static_cast<double>(r.blocked.mi) <= 0.001 * static_cast<double>(r.blocked.valid));
  assert_int_equal(r.blocked.pdop_violations(), 0);
  assert_int_equal(r.blocked.valid_unscored, 0);
}

void test_usno_default(void **) {
  ScenarioCsv sol;
  assert_true(run("--obs " + usno_file("usno0200.05o") + " --nav " + usno_file("brdc0200.05n") +
                      " --met " + usno_file("usno0200.05m") + " --systems G",
                  "usno", sol));
  const double truth[3] = {1112189.9031, -4842955.0319, 3985352.2376};
  const Result r = analyse(sol, truth, "USNO GPS C1, default");
  assert_int_equal(r.windows, 12);
  assert_true(r.median[10] <= 4.5);  // blocked RMSE E
  assert_true(r.median[11] <= 4.5);  // N
  assert_true(r.median[12] <= 3.0);  // U
  assert_true(r.median[16] <= 0.8);  // std U
  assert_near(r.min_two_sat_pct, 100.0, 0.0);
  assert_int_equal(r.blocked.fixed, r.blocked.epochs);
  assert_integrity(r);
}

// The filter issue's sparse barometer: the met file cut to one record per 30 min (a common
// rate at permanent stations). The age limit follows the sensor's own interval, so every
// blocked epoch still has its aided fix, and the integrity figures hold.
void test_usno_sparse_barometer(void **) {
  const std::string met30 =
      "/tmp/apvt_experiment_met30_" + std::to_string(getpid()) + ".05m";
  const std::string cut = "zcat " + usno_file("usno0200.05m") +
                          " | awk '/END OF HEADER/{print;h=1;next} !h{print;next} ($5%30==0)' > " +
                          met30;
  assert_int_equal(std::system(cut.c_str()), 0);
  ScenarioCsv sol;
  const bool ok = run("--obs " + usno_file("usno0200.05o") + " --nav " + usno_file("brdc0200.05n") +
                          " --met " + met30 + " --systems G",
                      "usno_met30", sol);
  std::remove(met30.c_str());
  assert_true(ok);
  const double truth[3] = {1112189.9031, -4842955.0319, 3985352.2376};
  const Result r = analyse(sol, truth, "USNO GPS C1, default, met file at 30 min");
  assert_int_equal(r.windows, 12);
  assert_int_equal(r.blocked.fixed, r.blocked.epochs);
  assert_near(r.min_two_sat_pct, 100.0, 0.0);
  assert_integrity(r);
}

// The filter estimator with the given dynamics, through a configuration file as a user sets it.
std::string filter_config(const char *dynamics, const char *tag) {
  const std::string path =
      "/tmp/apvt_experiment_" + std::string(tag) + "_" + std::to_string(getpid()) + ".ini";
  FILE *f = std::fopen(path.c_str(), "w");
  assert_non_null(f);
  std::fprintf(f, "PVT.estimator=filter\nPVT.dynamics=%s\n", dynamics);
  std::fclose(f);
  return path;
}

// ESBC BDS on one signal with the transplanted POTS pressure: the default, or the filter with
// the given dynamics.
Result esbc_run(const char *signal, const char *filter_dynamics, const char *tag,
                const char *name) {
  APVT_SHARED_FILE(obs, "esbc-2020-177/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz");
  APVT_SHARED_FILE(nav, "esbc-2020-177/ESBC00DNK_R_20201770000_01D_MN.rnx.gz");
  APVT_SHARED_FILE(baro, "pots-2023-254/POTS00DEU_R_20232540000_01D_05M_MM.rnx.gz");
  const std::string ini = filter_dynamics ? filter_config(filter_dynamics, tag) : "";
  ScenarioCsv sol;
  const bool ok = run("--obs " + obs + " --nav " + nav + " --baro " + baro +
                          " --baro-time-of-day --systems C --signal C:" + signal +
                          (ini.empty() ? "" : " --config " + ini),
                      tag, sol);
  if (!ini.empty()) std::remove(ini.c_str());
  assert_true(ok);
  const double truth[3] = {3582105.2910, 532589.7313, 5232754.8054};
  const Result r = analyse(sol, truth, name);
  assert_int_equal(r.windows, 12);
  assert_integrity(r);
  return r;
}

void test_esbc_c2i_integrity(void **) {
  esbc_run("C2I", nullptr, "c2i", "ESBC BDS C2I, default");
}
void test_esbc_c6i_integrity(void **) {
  esbc_run("C6I", nullptr, "c6i", "ESBC BDS C6I, default");
}

void assert_mostly_valid(const Result &r) {
  assert_true(static_cast<double>(r.blocked.valid) >= 0.5 * static_cast<double>(r.blocked.epochs));
}

void test_usno_filter(void **) {
  const double truth[3] = {1112189.9031, -4842955.0319, 3985352.2376};
  for (const char *dyn : {"vehicle", "static"}) {
    const std::string ini = filter_config(dyn, dyn);
    ScenarioCsv sol;
    const bool ok = run("--obs " + usno_file("usno0200.05o") + " --nav " +
                            usno_file("brdc0200.05n") + " --met " + usno_file("usno0200.05m") +
                            " --systems G --config " + ini,
                        dyn, sol);
    std::remove(ini.c_str());
    assert_true(ok);
    const Result r = analyse(sol, truth, (std::string("USNO GPS C1, filter, ") + dyn).c_str());
    assert_int_equal(r.windows, 12);
    const double limit_en_m = std::string(dyn) == "static" ? 1.5 : 2.5;
    assert_true(r.median[10] <= limit_en_m);
    assert_true(r.median[11] <= limit_en_m);
    assert_true(r.median[12] <= 2.5);
    assert_int_equal(r.blocked.fixed, r.blocked.epochs);
    assert_mostly_valid(r);
    assert_integrity(r);
  }
}

void test_esbc_c2i_filter_vehicle(void **) {
  const Result r = esbc_run("C2I", "vehicle", "esbc_vehicle", "ESBC BDS C2I, filter, vehicle");
  assert_true(r.median[11] <= 10.0);  // N: the geometry-bound axis (snapshot 44 m)
  assert_mostly_valid(r);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_usno_default),
      cmocka_unit_test(test_usno_sparse_barometer),
      cmocka_unit_test(test_esbc_c2i_integrity),
      cmocka_unit_test(test_esbc_c6i_integrity),
      cmocka_unit_test(test_usno_filter),
      cmocka_unit_test(test_esbc_c2i_filter_vehicle),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
