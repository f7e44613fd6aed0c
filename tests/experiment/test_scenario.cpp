// The blockage model of the paper's experiment: option parsing, window planning, and the
// satellite choice (highest2 by minimum elevation over the blockage, best2 by aided PDOP).
#include "experiment/scenario.hpp"
#include "synthetic.hpp"

using namespace apvt;
using namespace synthetic;

static void test_parse(void **) {
  ScenarioSpec s;
  std::string err;
  assert_true(parse_scenario("open=30m,blocked=1h,start=06:15:30,keep=best2", s, err));
  assert_near(s.open_s, 1800, 0);
  assert_near(s.blocked_s, 3600, 0);
  assert_near(s.start_sod_s, 6 * 3600 + 15 * 60 + 30, 0);
  assert_int_equal(static_cast<int>(s.keep), static_cast<int>(KeepPolicy::Best2));
  ScenarioSpec l;
  assert_true(parse_scenario("keep=C06,C09,open=10m", l, err));
  assert_int_equal(static_cast<int>(l.keep), static_cast<int>(KeepPolicy::List));
  assert_int_equal(static_cast<int>(l.keep_list.size()), 2);
  assert_int_equal(l.keep_list[1].prn, 9);
  assert_near(l.open_s, 600, 0);
  assert_false(parse_scenario("open=30x", s, err));
  assert_non_null(std::strstr(err.c_str(), "open"));
  assert_false(parse_scenario("start=25:00", s, err));
  assert_false(parse_scenario("keep=lowest2", s, err));
  assert_false(parse_scenario("bogus=1", s, err));
  assert_false(parse_scenario("open=30m,blocked=60m,every=1h", s, err));  // windows overlap
  double d;
  assert_true(parse_duration_s("2h", d));
  assert_near(d, 7200, 0);
  assert_false(parse_duration_s("-5m", d));
}

static void test_windows(void **) {
  ScenarioSpec s;
  s.open_s = 1800;
  s.blocked_s = 3600;
  s.start_sod_s = 0;
  s.every_s = 7200;
  // A day of data from 00:00 to 23:59:30: windows at 0, 2, ..., 22 h (the last ends 23:30).
  const GpsTime day{1306, 345600.0};
  apvt::Scenario sc(s, day, day + 86370.0);
  assert_int_equal(static_cast<int>(sc.windows().size()), 12);
  int w;
  assert_int_equal(static_cast<int>(sc.phase_at(day + 100.0, w)), static_cast<int>(Phase::Open));
  assert_int_equal(w, 0);
  assert_int_equal(static_cast<int>(sc.phase_at(day + 1800.0, w)),
                   static_cast<int>(Phase::Blocked));
  assert_int_equal(static_cast<int>(sc.phase_at(day + 5400.0, w)),
                   static_cast<int>(Phase::Outside));
  assert_int_equal(w, -1);
  assert_int_equal(static_cast<int>(sc.phase_at(day + 7200.0 * 11 + 1900.0, w)),
                   static_cast<int>(Phase::Blocked));
  assert_int_equal(w, 11);
  // Data ending at 23:00: the last window does not fit and is not planned.
  apvt::Scenario short_day(s, day, day + 82800.0);
  assert_int_equal(static_cast<int>(short_day.windows().size()), 11);
}

// One window on the synthetic day: 1 min open from its first epoch, then 10 min blocked.
static ScenarioSpec one_minute_open_ten_blocked() {
  ScenarioSpec s;
  s.open_s = 60;
  s.blocked_s = 600;
  s.start_sod_s = std::fmod(kT.tow_s, 86400.0);
  return s;
}

static void test_keep_choice(void **) {
  synthetic::Scenario sc = make(false);
  SppConfig cfg;
  ScenarioSpec s = one_minute_open_ten_blocked();
  for (KeepPolicy keep : {KeepPolicy::Highest2, KeepPolicy::Best2}) {
    s.keep = keep;
    apvt::Scenario scen(s, kT, kT + 3600.0);
    ObsEpoch ep = sc.epoch;
    ep.time = kT + 60.0;
    int w;
    assert_int_equal(static_cast<int>(scen.apply(ep, w, sc.nav, cfg, kTruth)),
                     static_cast<int>(Phase::Blocked));
    assert_int_equal(static_cast<int>(ep.sats.size()), 2);
    const ScenarioWindow &win = scen.windows()[0];
    assert_int_equal(static_cast<int>(win.kept.size()), 2);
    // Independent check over every tracked pair, on the same 1-minute grid.
    const Geodetic g = geodetic_from_ecef(kTruth);
    const Eigen::Matrix3d R = enu_rotation(g);
    double best_min_el = -1, best_pdop = 1e300;
    for (size_t i = 0; i < sc.epoch.sats.size(); ++i)
      for (size_t j = i + 1; j < sc.epoch.sats.size(); ++j) {
        double min_el = 1e9, pdop_sum = 0;
        int n = 0;
        for (int k = 0; k <= 10; ++k) {
          const GpsTime t = kT + 60.0 + 60.0 * k;
          std::vector<Eigen::Vector3d> los;
          for (size_t q : {i, j}) {
            SatState st;
            sat_state(*sc.nav.ephemerides.select(sc.epoch.sats[q].sat, t), t, st);
            double az, el;
            azimuth_elevation(g, st.position_m - kTruth, az, el);
            min_el = std::min(min_el, el);
            los.push_back(R * (st.position_m - kTruth).normalized());
          }
          const Dops d = geometry_dops(los, {0, 0}, true, true);
          if (std::isfinite(d.pdop)) {
            pdop_sum += d.pdop;
            ++n;
          }
        }
        if (min_el < cfg.elevation_mask_rad) continue;
        best_min_el = std::max(best_min_el, min_el);
        if (n) best_pdop = std::min(best_pdop, pdop_sum / n);
      }
    if (keep == KeepPolicy::Highest2)
      assert_near(win.min_elevation_deg, best_min_el * 180 / M_PI, 1e-9);
    else
      assert_near(win.mean_aided_pdop, best_pdop, 1e-9);
  }
}

// A live stream's first blocked epoch can arrive short of channels: it keeps nothing and the
// choice waits for an epoch that tracks two survivors, instead of emptying the whole window.
static void test_choice_waits_for_two(void **) {
  synthetic::Scenario sc = make(false);
  SppConfig cfg;
  ScenarioSpec s = one_minute_open_ten_blocked();
  for (KeepPolicy keep : {KeepPolicy::Highest2, KeepPolicy::Best2, KeepPolicy::List}) {
    s.keep = keep;
    s.keep_list = {sc.epoch.sats[0].sat, sc.epoch.sats[1].sat};
    apvt::Scenario scen(s, kT, kT + 3600.0);
    int w;
    ObsEpoch first = sc.epoch;
    first.time = kT + 60.0;
    // Highest2/Best2: one satellite is not a pair. List: none of the listed ones is tracked.
    if (keep == KeepPolicy::List)
      first.sats.erase(first.sats.begin(), first.sats.begin() + 2);
    else
      first.sats.resize(1);
    assert_int_equal(static_cast<int>(scen.apply(first, w, sc.nav, cfg, kTruth)),
                     static_cast<int>(Phase::Blocked));
    assert_int_equal(static_cast<int>(first.sats.size()), 0);
    assert_false(scen.windows()[0].chosen);
    ObsEpoch next = sc.epoch;
    next.time = kT + 61.0;
    scen.apply(next, w, sc.nav, cfg, kTruth);
    const ScenarioWindow &win = scen.windows()[0];
    assert_true(win.chosen);
    assert_int_equal(static_cast<int>(win.kept.size()), 2);
    assert_int_equal(static_cast<int>(next.sats.size()), 2);
    assert_true(win.chosen_at == next.time);
  }
}

int main() {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_parse), cmocka_unit_test(test_windows),
                                     cmocka_unit_test(test_keep_choice),
                                     cmocka_unit_test(test_choice_waits_for_two)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
