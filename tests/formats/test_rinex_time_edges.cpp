// Time edges in the RINEX readers (issue 13), from text written here: 10-bit and full GPS weeks
// in RINEX 2 navigation records around the 1999 and 2019 rollovers, a toe in the next week, the
// transmission time relative to the week; a BDS record across the BDT week boundary; observation
// files across midnight and a year boundary at 1 Hz and 10 Hz; UTC-based ("GLO") epochs across
// the 2016-12-31 leap second; meteorological samples across midnight and their time-of-day
// transplant.
#include <cmath>
#include <cstdio>

#include "formats/rinex_met.hpp"
#include "formats/rinex_nav.hpp"
#include "formats/rinex_obs.hpp"
#include "formats/rinex_write.hpp"
// Last: cmocka's macros must not reach the headers above.
#include "cmocka_wrap.hpp"

using namespace apvt;

namespace {

std::string d19(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%19.12E", v);
  return b;
}

void print_diags(const Diagnostics &d) {
  for (const Diagnostic &e : d.entries)
    std::fprintf(stderr, "  %s:%ld: %s\n", e.file.c_str(), e.line, e.message.c_str());
}

// One GPS record in RINEX 2 columns: toc as a calendar date, the week and the transmission
// time as given (a 10-bit week, a full one).
std::string nav2_record(int prn, const CivilTime &toc, double toe_sow, int week, double ttr) {
  char first[128];
  std::snprintf(first, sizeof first, "%2d %02d %2d %2d %2d %2d%5.1f", prn, toc.year % 100,
                toc.month, toc.day, toc.hour, toc.minute, toc.second);
  auto line = [](double a, double b, double c, double d) {
    return "   " + d19(a) + d19(b) + d19(c) + d19(d) + "\n";
  };
  return std::string(first) + d19(1e-4) + d19(1e-11) + d19(0) + "\n" +
         line(45, -83.5, 4.6e-9, 1.2) + line(-4.3e-6, 9e-3, 7.6e-6, 5153.6) +
         line(toe_sow, 1.5e-8, -2.8, -7.4e-8) + line(0.96, 245.9, 0.57, -8.1e-9) +
         line(3.2e-10, 1, week, 0) + line(2, 0, -1.1e-8, 45) + "   " + d19(ttr) + d19(4) + "\n";
}

const char *kNav2Header =
    "     2.11           N: GPS NAV DATA                         RINEX VERSION / TYPE\n"
    "    18                                                      LEAP SECONDS\n"
    "                                                            END OF HEADER\n";

NavData read_nav(const std::string &text) {
  LineReader in;
  in.open_text("edge.nav", text);
  NavData nav;
  Diagnostics diag;
  assert_true(read_rinex_nav_lines(in, nav, diag));
  print_diags(diag);
  assert_int_equal(diag.entries.size(), 0);
  return nav;
}

// Records of the last Saturday before each rollover and of the Sunday after, each written
// once with the 10-bit broadcast week and once with the full week: all resolve to the full
// week, toe included.
void nav2_week_rollovers(void **) {
  struct {
    CivilTime toc;
    double toe_sow;
    int week10, full;
  } cases[] = {
      {{1999, 8, 21, 22, 0, 0.0}, 597600.0, 1023, 1023},
      {{1999, 8, 22, 2, 0, 0.0}, 7200.0, 0, 1024},
      {{2019, 4, 6, 22, 0, 0.0}, 597600.0, 1023, 2047},
      {{2019, 4, 7, 2, 0, 0.0}, 7200.0, 0, 2048},
  };
  for (const auto &k : cases) {
    for (int week : {k.week10, k.full}) {
      const NavData nav =
          read_nav(kNav2Header + nav2_record(5, k.toc, k.toe_sow, week, k.toe_sow - 30.0));
      assert_int_equal(nav.ephemerides.size(), 1);
      const Ephemeris &e = nav.ephemerides[0];
      assert_int_equal(e.week, k.full);
      assert_int_equal(e.toe.week, k.full);
      assert_near(e.toe.tow_s, k.toe_sow, 1e-9);
      assert_int_equal(e.toc.week, k.full);
      assert_near(e.toc - e.toe, 0.0, 1e-9);
      // The transmission time is seconds of the record's week, whichever numbering it came in.
      assert_int_equal(e.ttr.week, k.full);
      assert_near(e.ttr - e.toe, -30.0, 1e-9);
    }
  }
}

// A record of the next week's first toe, broadcast before the week boundary: toc/toe at
// Sunday 00:00 of week 2048 (written in week 2048, or in the transmission week 2047 as some
// receivers do), transmitted at 23:59:30 on Saturday: the transmission time is negative
// relative to the toe's week, or close to 604800 relative to the week before.
void nav2_toe_in_the_next_week(void **) {
  const CivilTime toc{2019, 4, 7, 0, 0, 0.0};
  for (int week : {2048, 2047, 0}) {
    const double ttr = week == 2048 || week == 0 ? -30.0 : 604770.0;
    const NavData nav = read_nav(kNav2Header + nav2_record(9, toc, 0.0, week, ttr));
    assert_int_equal(nav.ephemerides.size(), 1);
    const Ephemeris &e = nav.ephemerides[0];
    assert_int_equal(e.toe.week, 2048);
    assert_near(e.toe.tow_s, 0.0, 1e-9);
    assert_int_equal(e.ttr.week, 2047);
    assert_near(e.ttr.tow_s, 604770.0, 1e-9);
  }
}

// RINEX 3 BDS record with toc/toe at BDT Sunday 00:00 of BDT week 744 (GPST week 2100, 14 s):
// the calendar date is BDT, the week BDT, the transmission time 20 s before the BDT week.
void nav3_bds_week_boundary(void **) {
  auto line = [](double a, double b, double c, double d) {
    return "    " + d19(a) + d19(b) + d19(c) + d19(d) + "\n";
  };
  const std::string text =
      "     3.04           N: GNSS NAV DATA    C: BDS              RINEX VERSION / TYPE\n"
      "    18    18  2100     0BDS                                 LEAP SECONDS\n"
      "                                                            END OF HEADER\n"
      "C30 2020 04 05 00 00 00" + d19(1e-4) + d19(1e-11) + d19(0) + "\n" +
      line(1, -83.5, 4.6e-9, 1.2) + line(-4.3e-6, 9e-3, 7.6e-6, 5282.6) +
      line(0.0, 1.5e-8, -2.8, -7.4e-8) + line(0.96, 245.9, 0.57, -8.1e-9) +
      line(3.2e-10, 0, 744, 0) + line(2, 0, 1e-9, 2e-9) + line(-20.0, 1, 0, 0);
  const NavData nav = read_nav(text);
  assert_int_equal(nav.ephemerides.size(), 1);
  const Ephemeris &e = nav.ephemerides[0];
  assert_int_equal(e.week, 744);
  assert_near(e.toe_sow_s, 0.0, 0);
  assert_int_equal(e.toe.week, 2100);
  assert_near(e.toe.tow_s, 14.0, 1e-9);
  assert_near(e.toc - e.toe, 0.0, 1e-9);
  assert_near(e.ttr - e.toe, -20.0, 1e-9);
  assert_int_equal(e.ttr.week, 2099);
  assert_near(e.ttr.tow_s, 604794.0, 1e-9);
}

const char *kObs3Header =
    "     3.04           OBSERVATION DATA    G: GPS              RINEX VERSION / TYPE\n"
    "G    1 C1C                                                  SYS / # / OBS TYPES\n"
    "     0.100                                                  INTERVAL\n"
    "  2016    12    31    23    59   59.7000000     GPS         TIME OF FIRST OBS\n"
    "                                                            END OF HEADER\n";

std::vector<ObsEpoch> read_obs(const std::string &text) {
  RinexObsReader r;
  Diagnostics diag;
  assert_true(r.open_text("edge.obs", text, diag));
  std::vector<ObsEpoch> out;
  ObsEpoch e;
  while (r.next(e, diag)) out.push_back(e);
  print_diags(diag);
  assert_int_equal(diag.entries.size(), 0);
  return out;
}

// 10 Hz epochs from 2016-12-31 23:59:59.7 to 2017-01-01 00:00:00.3 (year, day and GPS-week
// day rolling over; 2017-01-01 is a Sunday: a GPS week boundary too), in RINEX 3 and 2: every
// epoch kept, 0.1 s apart to the microsecond, the year/day as written.
void obs_10hz_across_a_year_boundary(void **) {
  const double secs[] = {59.7, 59.8, 59.9, 0.0, 0.1, 0.2, 0.3};
  std::string v3 = kObs3Header, v2 =
      "     2.11           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
      "     1    C1                                                # / TYPES OF OBSERV\n"
      "     0.100                                                  INTERVAL\n"
      "  2016    12    31    23    59   59.7000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n";
  for (size_t i = 0; i < 7; ++i) {
    const bool next = i >= 3;
    char b[128];
    std::snprintf(b, sizeof b, "> %04d %02d %02d %02d %02d%11.7f  0  1\n", next ? 2017 : 2016,
                  next ? 1 : 12, next ? 1 : 31, next ? 0 : 23, next ? 0 : 59, secs[i]);
    v3 += b;
    std::snprintf(b, sizeof b, "G01  %12.3f  \n", 20000000.0 + 100.0 * i);
    v3 += b;
    std::snprintf(b, sizeof b, " %02d %2d %2d %2d %2d%11.7f  0  1G01\n", next ? 17 : 16,
                  next ? 1 : 12, next ? 1 : 31, next ? 0 : 23, next ? 0 : 59, secs[i]);
    v2 += b;
    std::snprintf(b, sizeof b, "%14.3f  \n", 20000000.0 + 100.0 * i);
    v2 += b;
  }
  const GpsTime midnight = gps_from_civil({2017, 1, 1, 0, 0, 0.0});
  assert_int_equal(midnight.week, 1930);
  assert_near(midnight.tow_s, 0.0, 0);
  for (const std::string &text : {v3, v2}) {
    const std::vector<ObsEpoch> ep = read_obs(text);
    assert_int_equal(ep.size(), 7);
    for (size_t i = 0; i < ep.size(); ++i) {
      assert_near(ep[i].time - midnight, -0.3 + 0.1 * static_cast<double>(i), 1e-6);
      assert_near(ep[i].sats.at(0).get("C1C"), 20000000.0 + 100.0 * static_cast<double>(i), 1e-6);
    }
    assert_int_equal(ep[2].time.week, 1929);
    assert_int_equal(ep[3].time.week, 1930);
    const CivilTime c = civil_from_gps(ep[4].time);
    assert_int_equal(c.year, 2017);
    assert_int_equal(c.month, 1);
    assert_int_equal(c.day, 1);
  }
}

// 1 Hz from 23:59:00 to 00:01:00 across a plain midnight (2020-06-25/26, mid-week): 121
// epochs, none merged or lost, one second apart.
void obs_1hz_across_midnight(void **) {
  std::string text =
      "     3.04           OBSERVATION DATA    G: GPS              RINEX VERSION / TYPE\n"
      "G    1 C1C                                                  SYS / # / OBS TYPES\n"
      "  2020     6    25    23    59    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n";
  const GpsTime t0 = gps_from_civil({2020, 6, 25, 23, 59, 0.0});
  for (int i = 0; i <= 120; ++i) {
    const CivilTime c = civil_from_gps(t0 + static_cast<double>(i));
    char b[128];
    std::snprintf(b, sizeof b, "> %04d %02d %02d %02d %02d%11.7f  0  1\nG01  %12.3f  \n", c.year,
                  c.month, c.day, c.hour, c.minute, c.second, 21000000.0 + i);
    text += b;
  }
  const std::vector<ObsEpoch> ep = read_obs(text);
  assert_int_equal(ep.size(), 121);
  for (size_t i = 0; i < ep.size(); ++i)
    assert_near(ep[i].time - t0, static_cast<double>(i), 1e-9);
  assert_near(ep[60].time.tow_s, 5 * 86400.0, 1e-9);  // Friday 00:00 of GPS week 2111
}

// RINEX "GLO" epochs are UTC: 23:59:59, the inserted 23:59:60 and 00:00:00 of 2017-01-01 are
// three consecutive GPS seconds (GPST 00:00:16, :17, :18), whatever LEAP SECONDS said at the
// start of the file (the count before the leap second) or without it (the built-in table).
void obs_utc_epochs_across_a_leap_second(void **) {
  const GpsTime mid = gps_from_civil({2017, 1, 1, 0, 0, 0.0});
  for (bool header_leap : {true, false}) {
    std::string text =
        "     3.04           OBSERVATION DATA    R: GLONASS          RINEX VERSION / TYPE\n"
        "R    1 C1C                                                  SYS / # / OBS TYPES\n"
        "  2016    12    31    23    59   58.0000000     GLO         TIME OF FIRST OBS\n";
    if (header_leap)
      text += "    17                                                      LEAP SECONDS\n";
    text += "                                                            END OF HEADER\n";
    const char *epochs[] = {"2016 12 31 23 59 58", "2016 12 31 23 59 59", "2016 12 31 23 59 60",
                            "2017 01 01 00 00 00", "2017 01 01 00 00 01"};
    for (const char *e : epochs)
      text += std::string("> ") + e + ".0000000  0  1\nR01  21000000.000  \n";
    const std::vector<ObsEpoch> ep = read_obs(text);
    assert_int_equal(ep.size(), 5);
    for (size_t i = 0; i < ep.size(); ++i) assert_near(ep[i].time - mid, 15.0 + i, 1e-9);
  }
}

const char *kMet2Header =
    "     2.11           METEOROLOGICAL DATA                     RINEX VERSION / TYPE\n"
    "     2    PR    TD                                          # / TYPES OF OBSERV\n"
    "                                                            END OF HEADER\n";

// Met samples every 30 s across the 2016/2017 year boundary: RINEX met epochs are GPS time
// (RINEX 2.11 and 3.04 met data record: "epoch in GPS time"), read without leap seconds.
void met_across_midnight(void **) {
  const std::string text = std::string(kMet2Header) +
                           " 16 12 31 23 59 30 1013.2   12.5\n"
                           " 17  1  1  0  0  0 1013.1   12.4\n"
                           " 17  1  1  0  0 30 1013.0   12.3\n";
  LineReader in;
  in.open_text("edge.met", text);
  MetData met;
  Diagnostics diag;
  assert_true(read_rinex_met_lines(in, met, diag));
  print_diags(diag);
  assert_int_equal(met.samples.size(), 3);
  const GpsTime mid = gps_from_civil({2017, 1, 1, 0, 0, 0.0});
  for (size_t i = 0; i < 3; ++i) assert_near(met.samples[i].time - mid, -30.0 + 30.0 * i, 1e-9);
  assert_near(met.samples[1].pressure_pa, 101310.0, 1e-6);
}

// --baro-time-of-day (transplant_to_day): a series from another night, 23:50 to 00:10, moved
// onto an observation run that starts at 23:55 on 2020-06-25 keeps its times of day and its
// order: 23:50 lands on the 25th, 00:10 on the 26th.
void met_transplant_across_midnight(void **) {
  const GpsTime src = gps_from_civil({2005, 1, 19, 23, 50, 0.0});
  std::vector<MetSample> s;
  for (int i = 0; i <= 4; ++i) {
    MetSample m;
    m.time = src + 300.0 * i;
    m.pressure_pa = 101000.0 + i;
    s.push_back(m);
  }
  const GpsTime first_obs = gps_from_civil({2020, 6, 25, 23, 55, 0.0});
  transplant_to_day(s, first_obs);
  const GpsTime want0 = gps_from_civil({2020, 6, 25, 23, 50, 0.0});
  for (int i = 0; i <= 4; ++i) {
    assert_near(s[static_cast<size_t>(i)].time - want0, 300.0 * i, 1e-9);
    assert_near(s[static_cast<size_t>(i)].pressure_pa, 101000.0 + i, 0);
  }
  // A run that starts just after midnight takes the samples of that night onto its own
  // night: the series starts on the evening before the run's day, so the run's 00:00-00:10
  // has the series' 00:00-00:10.
  std::vector<MetSample> s2;
  for (int i = 0; i <= 4; ++i) {
    MetSample m;
    m.time = src + 300.0 * i;
    s2.push_back(m);
  }
  transplant_to_day(s2, gps_from_civil({2020, 6, 26, 0, 2, 0.0}));
  assert_near(s2[2].time - gps_from_civil({2020, 6, 26, 0, 0, 0.0}), 0.0, 1e-9);
  // A day's series that starts at 00:05 does not cover a run from 00:02 from the day before
  // (it ends at 23:55 then): it stays on the run's date.
  std::vector<MetSample> s3;
  for (int i = 0; i < 288; ++i) {
    MetSample m;
    m.time = gps_from_civil({2005, 1, 20, 0, 5, 0.0}) + 300.0 * i;
    s3.push_back(m);
  }
  transplant_to_day(s3, gps_from_civil({2020, 6, 26, 0, 2, 0.0}));
  assert_near(s3[0].time - gps_from_civil({2020, 6, 26, 0, 5, 0.0}), 0.0, 1e-9);
}

// The navigation writer's LEAP SECONDS is the count at its records' date (apvt-sim writes
// scenarios of any date), not today's.
void nav_writer_leap_seconds_of_the_date(void **) {
  Ephemeris e;
  e.sat = {Sys::GPS, 3};
  e.week = 1306;
  e.toe = e.toc = GpsTime{1306, 345600.0};
  e.toe_sow_s = 345600.0;
  e.sqrt_a_sqrtm = 5153.6;
  e.e = 0.01;
  char path[] = "/tmp/apvt_time_edge_navXXXXXX";
  const int fd = mkstemp(path);
  assert_true(fd >= 0);
  close(fd);
  std::string err;
  assert_true(write_rinex_nav(path, {e}, KlobucharParams{}, KlobucharParams{}, err));
  NavData nav;
  Diagnostics diag;
  assert_true(read_rinex_nav(path, nav, diag));
  std::remove(path);
  assert_int_equal(nav.ephemerides.size(), 1);
  assert_int_equal(nav.leap_seconds, 13);  // 2005
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(nav2_week_rollovers),
      cmocka_unit_test(nav2_toe_in_the_next_week),
      cmocka_unit_test(nav3_bds_week_boundary),
      cmocka_unit_test(obs_10hz_across_a_year_boundary),
      cmocka_unit_test(obs_1hz_across_midnight),
      cmocka_unit_test(obs_utc_epochs_across_a_leap_second),
      cmocka_unit_test(met_across_midnight),
      cmocka_unit_test(met_transplant_across_midnight),
      cmocka_unit_test(nav_writer_leap_seconds_of_the_date),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
