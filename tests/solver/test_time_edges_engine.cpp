// The engine through a GPS week boundary at 10 Hz (issue 13): the synthetic constellation with
// its ephemerides' toe 10 min before the end of week 2047 (the last week before the 2019
// rollover), epochs every 0.1 s from 2 min before to 1 min after the boundary, snapshot and
// filter estimators, then a 2-satellite blockage bridged with the clock predicted from the 10 Hz
// history and the barometer. Exact ranges: every fix is the truth, no epoch is refused as out of
// order, and the clock's age counts tenths of a second.
#include "aiding/baro.hpp"
#include "synthetic.hpp"

using namespace apvt;
using namespace synthetic;

namespace {

const GpsTime kToe{2047, 604200.0};
const GpsTime kBoundary{2048, 0.0};

// synthetic::circular with its reference times moved to kToe.
Ephemeris orbit(Sys sys, int prn, double plane_deg, double phase_deg) {
  Ephemeris e = circular(sys, prn, plane_deg, phase_deg);
  e.toe = e.toc = kToe;
  e.toe_sow_s = kToe.tow_s;
  e.week = kToe.week;
  return e;
}

// The GPS constellation of synthetic::make, satellites above 15 degrees at t.
ObsEpoch epoch_at(const GpsTime &t, EphemerisStore &store) {
  ObsEpoch ep;
  ep.time = t;
  const Geodetic g = geodetic_from_ecef(kTruth);
  for (int i = 0; i < 24; ++i) {
    const Ephemeris e = orbit(Sys::GPS, i + 1, 60.0 * (i % 6), 45.0 * (i / 6) + 15.0 * (i % 6));
    SatState st;
    sat_state(e, t, st);
    double az, el;
    azimuth_elevation(g, st.position_m - kTruth, az, el);
    if (el < 15.0 * M_PI / 180) continue;
    store.add(e);
    SatObs so;
    so.sat = e.sat;
    ObsValue v;
    std::strcpy(v.code.data(), "C1C");
    v.value = pseudorange(e, t);
    so.values.push_back(v);
    ep.sats.push_back(so);
  }
  return ep;
}

struct Run {
  int epochs = 0, full = 0, aided = 0, refused = 0;
  double max_err_m = 0, max_aided_err_m = 0;
  double last_clock_age_s = kNaN;
  bool ages_step_by_tenths = true;
};

Run run(Estimator est, double blocked_from_s) {
  EngineConfig c;
  c.spp.iono = IonoModel::None;
  c.spp.tropo = TropoModel::None;
  c.estimator = est;
  c.filter.dynamics = Dynamics::Static;
  Engine eng(c);
  Run r;
  // Integer tenths: 0.1 s steps without accumulating the rounding of repeated additions.
  for (int k = -1200; k <= 600; ++k) {
    const GpsTime t = kBoundary + 0.1 * k;
    if (k % 10 == 0) {
      MetSample m;
      m.time = t;
      m.pressure_pa = 101000.0;
      m.temperature_k = 285.0;
      assert_int_equal(static_cast<int>(eng.add_baro_sample(m)),
                       static_cast<int>(BaroReject::None));
    }
    ObsEpoch ep = epoch_at(t, eng.nav().ephemerides);
    const bool blocked = 0.1 * k >= blocked_from_s;
    if (blocked) keep_two_highest(ep, eng.nav());
    Solution s;
    const SolveStatus st = eng.solve(ep, s);
    ++r.epochs;
    if (st == SolveStatus::OutOfOrder) ++r.refused;
    assert_true(s.time == t);
    const double err = (s.position_m - kTruth).norm();
    if (s.mode == SolutionMode::Full) {
      ++r.full;
      r.max_err_m = std::max(r.max_err_m, err);
    } else if (blocked && s.mode == SolutionMode::ClockBaro) {
      if (r.aided > 0 && std::isfinite(r.last_clock_age_s) &&
          std::fabs(s.clock_age_s - r.last_clock_age_s - 0.1) > 1e-6)
        r.ages_step_by_tenths = false;
      r.last_clock_age_s = s.clock_age_s;
      ++r.aided;
      r.max_aided_err_m = std::max(r.max_aided_err_m, err);
    }
  }
  return r;
}

Run check(Estimator est) {
  const Run r = run(est, 30.0);  // blocked for the last 30 s of week 2048's first minute
  assert_int_equal(r.epochs, 1801);
  assert_int_equal(r.refused, 0);
  assert_int_equal(r.full, 1500);  // every open-sky epoch, both sides of the boundary
  assert_near(r.max_err_m, 0.0, 0.01);
  assert_int_equal(r.aided, 301);
  assert_near(r.max_aided_err_m, 0.0, 0.05);
  return r;
}

void snapshot_at_10hz_across_the_week(void **) {
  const Run r = check(Estimator::Snapshot);
  // The prediction's age counts from the last open-sky fix (30.0 s) in 0.1 s steps.
  assert_true(r.ages_step_by_tenths);
  assert_near(r.last_clock_age_s, 30.1, 1e-6);
}

// The filter reports as clock age the time since its last measurement update (which the two
// remaining ranges refresh), so only its range is checked here.
void filter_at_10hz_across_the_week(void **) {
  const Run r = check(Estimator::Filter);
  assert_true(r.last_clock_age_s >= 0.0 && r.last_clock_age_s <= 30.1 + 1e-6);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(snapshot_at_10hz_across_the_week),
      cmocka_unit_test(filter_at_10hz_across_the_week),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
