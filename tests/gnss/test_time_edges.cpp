// Time edges of the GNSS layer (issue 13): the GPS week rollovers of 1999 and 2019 on the
// calendar, BDT weeks (14 s off the GPS week), GPS - UTC across a leap second (the inserted
// 23:59:60), and broadcast orbits evaluated across a GPS and a BDS week boundary.
#include "gnss/ephemeris.hpp"
#include "gnss/time.hpp"
// Last: cmocka's macros must not reach the headers above.
#include "cmocka_wrap.hpp"

using namespace apvt;

namespace {

void expect_civil(const CivilTime &c, int y, int mo, int d, int h, int mi, double s) {
  assert_int_equal(c.year, y);
  assert_int_equal(c.month, mo);
  assert_int_equal(c.day, d);
  assert_int_equal(c.hour, h);
  assert_int_equal(c.minute, mi);
  assert_near(c.second, s, 1e-9);
}

// The 10-bit week counter rolled over at GPS week 1024 (GPST 1999-08-22 00:00:00, i.e. UTC
// 1999-08-21 23:59:47) and at 2048 (GPST 2019-04-07 00:00:00, UTC 2019-04-06 23:59:42). The
// engine counts weeks without rollover: the calendar must give the full numbers.
void rollover_weeks_on_the_calendar(void **) {
  struct {
    CivilTime c;
    int week;
    double tow_s;
  } cases[] = {
      {{1999, 8, 21, 23, 59, 59.0}, 1023, 604799.0},
      {{1999, 8, 22, 0, 0, 0.0}, 1024, 0.0},
      {{2019, 4, 6, 23, 59, 59.9}, 2047, 604799.9},
      {{2019, 4, 7, 0, 0, 0.0}, 2048, 0.0},
  };
  for (const auto &k : cases) {
    const GpsTime t = gps_from_civil(k.c);
    assert_int_equal(t.week, k.week);
    assert_near(t.tow_s, k.tow_s, 1e-9);
    const CivilTime r = civil_from_gps(t);
    expect_civil(r, k.c.year, k.c.month, k.c.day, k.c.hour, k.c.minute, k.c.second);
  }
  // One second across each rollover is one second.
  const GpsTime before = gps_from_civil({1999, 8, 21, 23, 59, 59.5});
  assert_near(gps_from_civil({1999, 8, 22, 0, 0, 0.5}) - before, 1.0, 1e-9);
  assert_near((GpsTime{2048, 0.25} - GpsTime{2047, 604799.75}), 0.5, 1e-12);
  // A broadcast seconds-of-week value is resolved into the neighbouring week.
  const GpsTime n = nearest_week(604000.0, GpsTime{2048, 100.0});
  assert_int_equal(n.week, 2047);
}

// BDT = GPST - 14 s, BDT week 0 = GPS week 1356: the BDT week starts 14 s into the GPS week.
void bdt_week_boundary(void **) {
  // GPS week 2100 (BDT week 744) starts at BDT 743 / 604786.
  const GpsTime a = gps_from_bdt(743, 604786.0);
  assert_int_equal(a.week, 2100);
  assert_near(a.tow_s, 0.0, 1e-12);
  // BDT week 744 starts 14 s into GPS week 2100.
  const GpsTime b = gps_from_bdt(744, 0.0);
  assert_int_equal(b.week, 2100);
  assert_near(b.tow_s, 14.0, 1e-12);
  assert_near(gps_from_bdt(744, 0.5) - gps_from_bdt(743, 604799.5), 1.0, 1e-12);
  assert_near(b - a, 14.0, 1e-12);
}

// GPS - UTC steps when UTC passes the inserted second: UTC 2016-12-31 23:59:60 is GPST
// 2017-01-01 00:00:17 (17 s still), UTC 2017-01-01 00:00:00 is GPST 00:00:18 (18 s). The
// table is indexed by GPS time, so the step falls 18 s after the GPS calendar's midnight.
void gps_minus_utc_across_the_2016_leap_second(void **) {
  const GpsTime mid = gps_from_civil({2017, 1, 1, 0, 0, 0.0});
  assert_int_equal(gps_minus_utc_s(mid + (-1.0)), 17);  // UTC 23:59:42
  assert_int_equal(gps_minus_utc_s(mid + 16.5), 17);    // UTC 23:59:59.5
  assert_int_equal(gps_minus_utc_s(mid + 17.5), 17);    // UTC 23:59:60.5
  assert_int_equal(gps_minus_utc_s(mid + 18.0), 18);    // UTC 00:00:00
  // The same at the end of 2005 (13 -> 14 s) and far from any step.
  const GpsTime y2006 = gps_from_civil({2006, 1, 1, 0, 0, 0.0});
  assert_int_equal(gps_minus_utc_s(y2006 + 13.5), 13);
  assert_int_equal(gps_minus_utc_s(y2006 + 14.0), 14);
  assert_int_equal(gps_minus_utc_s(gps_from_civil({2005, 1, 20, 12, 0, 0.0})), 13);
  assert_int_equal(gps_minus_utc_s(gps_from_civil({2020, 6, 25, 0, 0, 0.0})), 18);
}

// UTC as a calendar date, the leap second written as second 60.
void utc_calendar_shows_the_inserted_second(void **) {
  const GpsTime mid = gps_from_civil({2017, 1, 1, 0, 0, 0.0});
  expect_civil(utc_from_gps(mid + 16.25), 2016, 12, 31, 23, 59, 59.25);
  expect_civil(utc_from_gps(mid + 17.0), 2016, 12, 31, 23, 59, 60.0);
  expect_civil(utc_from_gps(mid + 17.75), 2016, 12, 31, 23, 59, 60.75);
  expect_civil(utc_from_gps(mid + 18.0), 2017, 1, 1, 0, 0, 0.0);
  expect_civil(utc_from_gps(mid + 18.5), 2017, 1, 1, 0, 0, 0.5);
  expect_civil(utc_from_gps(gps_from_civil({2005, 1, 20, 12, 0, 43.0})), 2005, 1, 20, 12, 0, 30.0);
  // Both ways: UTC dates (23:59:60 included) to GPS time.
  assert_int_equal(gps_minus_utc_from_utc_s({2016, 12, 31, 23, 59, 59.0}), 17);
  assert_int_equal(gps_minus_utc_from_utc_s({2016, 12, 31, 23, 59, 60.5}), 17);
  assert_int_equal(gps_minus_utc_from_utc_s({2017, 1, 1, 0, 0, 0.0}), 18);
  assert_int_equal(gps_minus_utc_from_utc_s({1980, 1, 6, 0, 0, 0.0}), 0);
}

// A GPS-like orbit whose toe is 2 h before the end of a week.
Ephemeris orbit(Sys sys, int week, double toe_sow_s) {
  Ephemeris e;
  e.sat = {sys, sys == Sys::BDS ? 30 : 7};
  e.week = week;
  e.toe_sow_s = toe_sow_s;
  e.toe = e.toc = sys == Sys::BDS ? gps_from_bdt(week, toe_sow_s) : GpsTime{week, toe_sow_s};
  e.sqrt_a_sqrtm = std::sqrt(sys == Sys::BDS ? 27906.1e3 : 26559.7e3);
  e.e = 0.01;
  e.i0_rad = 0.96;
  e.omega0_rad = 1.0;
  e.omega_rad = 0.5;
  e.m0_rad = 2.0;
  e.omega_dot_radps = -8e-9;
  e.af0_s = 1e-4;
  e.af1_sps = 1e-11;
  e.ura_m = 2.0;
  return e;
}

// Position and clock continue smoothly through t_edge: the states 0.1 s either side differ by
// the mean velocity times 0.2 s (a wrong tk across the edge would jump by kilometres).
void expect_continuous(const Ephemeris &e, const GpsTime &t_edge) {
  SatState a, b;
  assert_true(sat_state(e, t_edge + (-0.1), a));
  assert_true(sat_state(e, t_edge + 0.1, b));
  const Eigen::Vector3d step = b.position_m - a.position_m;
  const Eigen::Vector3d mean_v = 0.5 * (a.velocity_mps + b.velocity_mps);
  assert_near((step - 0.2 * mean_v).norm(), 0.0, 1e-4);
  assert_near(b.clock_s - a.clock_s, 0.1 * (a.clock_drift_sps + b.clock_drift_sps), 1e-16);
}

// toe at 22:00 on Saturday of week N, an epoch in week N+1: t - toe is 2 h 1 min, not
// -1 week + 2 h; the store picks it over the next week's record only while it is closer.
void gps_orbit_across_the_week_boundary(void **) {
  const int n = 2047;  // the last week before the 2019 rollover
  const Ephemeris e = orbit(Sys::GPS, n, 597600.0);
  expect_continuous(e, GpsTime{n + 1, 0.0});
  SatState s_next, s_same;
  assert_true(sat_state(e, GpsTime{n + 1, 60.0}, s_next));
  assert_true(sat_state(e, GpsTime{n, 604860.0}, s_same));  // the same instant, unnormalised
  assert_near((s_next.position_m - s_same.position_m).norm(), 0.0, 1e-6);
  assert_true(std::fabs(GpsTime{n + 1, 60.0} - e.toe) <= 0.5 * kSecondsPerWeek);
  assert_near((GpsTime{n + 1, 60.0} - e.toe), 7260.0, 1e-9);

  EphemerisStore store;
  assert_null(store.add(e));
  Ephemeris next = orbit(Sys::GPS, n + 1, 7200.0);
  next.iode = 1;
  assert_null(store.add(next));
  const Ephemeris *before = store.select(e.sat, GpsTime{n, 604790.0});  // 7190 s vs 7210 s
  assert_non_null(before);
  assert_int_equal(before->toe.week, n);
  const Ephemeris *after = store.select(e.sat, GpsTime{n + 1, 60.0});  // 7260 s vs 7140 s
  assert_non_null(after);
  assert_int_equal(after->toe.week, n + 1);
  // With the newer record missing, the old one serves the first hour of week N+1.
  EphemerisStore only_old;
  assert_null(only_old.add(e));
  assert_non_null(only_old.select(e.sat, GpsTime{n + 1, 60.0}));
  // The transmission time of a signal received just after the boundary is in week N.
  const GpsTime tx = GpsTime{n + 1, 0.05} - 0.072;
  assert_int_equal(tx.week, n);
  assert_near(tx.tow_s, 604799.978, 1e-9);
}

// BDS: toe at BDT 23:00 on Saturday of BDT week W; the GPS week ends 14 s before the BDT week,
// and t - toe is continuous through both.
void bds_orbit_across_both_week_boundaries(void **) {
  const int w = 743;
  const Ephemeris e = orbit(Sys::BDS, w, 601200.0);
  assert_int_equal(e.toe.week, w + kBdtWeekOffset);
  assert_near(e.toe.tow_s, 601214.0, 1e-9);
  expect_continuous(e, GpsTime{w + kBdtWeekOffset + 1, 0.0});  // GPS week boundary
  expect_continuous(e, gps_from_bdt(w + 1, 0.0));               // BDT week boundary
  // 5 s after the GPS boundary (BDT 743 / 604791) and 6 s after the BDT one.
  assert_near((GpsTime{w + kBdtWeekOffset + 1, 5.0} - e.toe), 3591.0, 1e-9);
  assert_near(gps_from_bdt(w + 1, 6.0) - e.toe, 3606.0, 1e-9);
  EphemerisStore store;
  assert_null(store.add(e));
  assert_non_null(store.select(e.sat, gps_from_bdt(w + 1, 6.0)));
}

// Offsets of no time or of millennia: the week count is not converted (undefined behaviour
// for NaN and beyond INT_MAX), the seconds are NaN and the week is left as it was.
void offsets_without_a_week(void **) {
  const GpsTime t{2111, 345600.0};
  for (double dt : {std::nan(""), HUGE_VAL, -HUGE_VAL, 1e300, -1e300, 1e6 * 604800.0}) {
    const GpsTime r = t + dt;
    assert_int_equal(r.week, 2111);
    assert_true(std::isnan(r.tow_s));
  }
  const GpsTime r = t + 999999.0 * 604800.0;
  assert_int_equal(r.week, 2111 + 999999);
  assert_near(r.tow_s, 345600.0, 1e-3);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(offsets_without_a_week),
      cmocka_unit_test(rollover_weeks_on_the_calendar),
      cmocka_unit_test(bdt_week_boundary),
      cmocka_unit_test(gps_minus_utc_across_the_2016_leap_second),
      cmocka_unit_test(utc_calendar_shows_the_inserted_second),
      cmocka_unit_test(gps_orbit_across_the_week_boundary),
      cmocka_unit_test(bds_orbit_across_both_week_boundaries),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
