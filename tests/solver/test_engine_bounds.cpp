// A node runs for months: its state must not grow with time. Weeks of synthetic traffic with
// the satellite numbers rotating through the PRN space (so that a map keyed by satellite
// keeps every one ever seen unless it forgets), and ever new ephemerides: the ephemeris store
// and the per-satellite state stay at what the current sky needs.
#include "synthetic.hpp"

using namespace apvt;
using namespace synthetic;

static void test_state_bounded_over_weeks(void **) {
  EngineConfig c;
  c.spp.iono = IonoModel::None;
  c.spp.tropo = TropoModel::None;
  Engine eng(c);
  const Scenario base = make(false);
  const int n = static_cast<int>(base.epoch.sats.size());
  constexpr int kWeeks = 30;
  constexpr int kPrns = 200;  // the rotation covers 200 numbers
  size_t max_store = 0, max_sats = 0;
  for (int w = 0; w < kWeeks; ++w) {
    // The same geometry one week later (toe seconds of week unchanged), under new numbers.
    ObsEpoch ep = base.epoch;
    for (int i = 0; i < n; ++i) {
      SatObs &so = ep.sats[i];
      Ephemeris e = *base.nav.ephemerides.select(so.sat, base.epoch.time);
      const int prn = 1 + (w * n + i) % kPrns;
      e.sat.prn = so.sat.prn = prn;
      e.week += w;
      e.toe.week += w;
      e.toc.week += w;
      assert_null(eng.nav().ephemerides.add(e));
      // Two more uploads of that week: later reference times, as a day of traffic brings.
      for (int k = 1; k <= 2; ++k) {
        Ephemeris later = e;
        later.iode = k;
        later.toe = later.toc = e.toe + 7200.0 * k;
        later.toe_sow_s += 7200.0 * k;
        assert_null(eng.nav().ephemerides.add(later));
      }
      // A carrier, so the smoothing keeps a filter per satellite.
      ObsValue l = so.values[0];
      l.code[0] = 'L';
      l.value = so.values[0].value / (kC / 1575.42e6);
      so.values.push_back(l);
    }
    for (int k = 0; k < 3; ++k) {
      ObsEpoch e = ep;
      e.time = GpsTime{kT.week + w, kT.tow_s + 1e-6 * k};  // the ranges are kT's
      Solution s;
      const SolveStatus st = eng.solve(e, s);
      if (st != SolveStatus::Ok || !s.valid) {
        print_error("week %d epoch %d: status %d, mode %s, flags %x\n", w, k,
                    static_cast<int>(st), mode_name(s.mode), s.flags);
        fail();
      }
    }
    max_store = std::max(max_store, eng.nav().ephemerides.size());
    max_sats = std::max(max_sats, eng.per_satellite_entries());
  }
  // Now: this week's records of this week's satellites; per satellite a residual history, a
  // smoothing filter and an ionosphere rate for the sky in view.
  print_message("ephemerides held: at most %zu (of %d added); per-satellite entries: %zu\n",
                max_store, kWeeks * n * 3, max_sats);
  assert_true(max_store <= static_cast<size_t>(3 * n));
  assert_true(max_sats <= static_cast<size_t>(3 * n));
}

static void test_store_cap_per_satellite(void **) {
  // A decoder sending ever new records for one satellite, with reference times running ahead:
  // at most kMaxPerSatellite kept, and the one now valid among them.
  EphemerisStore store;
  const Scenario base = make(false);
  const Ephemeris e0 = *base.nav.ephemerides.select(base.epoch.sats[0].sat, kT);
  store.forget_before(kT);
  assert_null(store.add(e0));
  for (int k = 1; k <= 1000; ++k) {
    Ephemeris e = e0;
    e.iode = k;
    e.toe = e.toc = e0.toe + 16.0 * k;
    assert_null(store.add(e));
  }
  assert_int_equal(store.size(), EphemerisStore::kMaxPerSatellite);
  const Ephemeris *sel = store.select(e0.sat, kT);
  assert_non_null(sel);
  assert_int_equal(sel->iode, 0);
}

static void test_offline_store_keeps_everything(void **) {
  // A store loaded from a multi-day file before any epoch is solved (apvt-solve, the
  // simulator's generated nav): every record stays, the first day's included (the cap once
  // dropped the oldest here, and a 72-h simulation had no ephemeris for its start).
  EphemerisStore store;
  const Scenario base = make(false);
  const Ephemeris e0 = *base.nav.ephemerides.select(base.epoch.sats[0].sat, kT);
  for (int k = 0; k < 96; ++k) {  // hourly records over four days (BDS broadcasts hourly)
    Ephemeris e = e0;
    e.iode = k;
    e.toe = e.toc = e0.toe + 3600.0 * k;
    assert_null(store.add(e));
  }
  assert_int_equal(store.size(), 96);
  const Ephemeris *sel = store.select(e0.sat, kT);
  assert_non_null(sel);
  assert_int_equal(sel->iode, 0);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_offline_store_keeps_everything),
      cmocka_unit_test(test_state_bounded_over_weeks),
      cmocka_unit_test(test_store_cap_per_satellite),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
