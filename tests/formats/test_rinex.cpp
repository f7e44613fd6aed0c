// RINEX readers against hand-made fixtures in tests/data/rinex (invented values, exact
// columns). Values written in the fixtures are compared exactly: the readers parse decimal
// text with correct rounding, so the same literal here gives the same double.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "cmocka_wrap.hpp"
#include "formats/rinex_met.hpp"
#include "formats/rinex_nav.hpp"
#include "formats/rinex_fields.hpp"
#include "formats/rinex_obs.hpp"

using namespace apvt;

#define assert_time(t, w, sow)           \
  do {                                   \
    assert_int_equal((t).week, (w));     \
    assert_near((t).tow_s, (sow), 1e-9); \
  } while (0)

namespace {

std::string fixture(const char *name) {
  return apvt_test_path("APVT_FIXTURES", name);
}

void print_diags(const Diagnostics &d) {
  for (const Diagnostic &e : d.entries)
    std::printf("  diag %s:%ld %s\n", e.file.c_str(), e.line, e.message.c_str());
}

const SatObs *find_sat(const ObsEpoch &ep, Sys sys, int prn) {
  for (const SatObs &s : ep.sats)
    if (s.sat.sys == sys && s.sat.prn == prn) return &s;
  return nullptr;
}

const ObsValue *find_value(const SatObs &s, const char *code) {
  for (const ObsValue &v : s.values)
    if (std::string(v.code.data()) == code) return &v;
  return nullptr;
}

// ----- LineReader -----------------------------------------------------------------------------

void test_line_reader_long_lines_and_crlf(void **) {
  char path[] = "/tmp/apvt_rinex_lines_XXXXXX";
  const int fd = mkstemp(path);
  assert_true(fd >= 0);
  close(fd);
  {
    std::ofstream f(path, std::ios::binary);
    f << "abc\r\n" << std::string(10000, 'x') << "\r\n\nlast";
  }
  LineReader r;
  assert_true(r.open(path));
  std::string l;
  assert_true(r.next(l));
  assert_string_equal(l.c_str(), "abc");
  assert_true(r.next(l));
  assert_int_equal(l.size(), 10000);
  assert_true(r.next(l));
  assert_true(l.empty());
  assert_true(r.next(l));
  assert_string_equal(l.c_str(), "last");
  assert_int_equal(r.line_number(), 4);
  assert_false(r.next(l));
  assert_false(r.failed());
  std::remove(path);
}

void test_open_failures(void **) {
  Diagnostics d;
  RinexObsReader r;
  assert_false(r.open(fixture("rinex/does_not_exist.rnx"), d));
  assert_int_equal(d.entries.size(), 1);
  // A navigation file is not an observation file.
  Diagnostics d2;
  RinexObsReader r2;
  assert_false(r2.open(fixture("rinex/nav2.rnx"), d2));
  assert_int_equal(d2.entries.size(), 1);
  assert_int_equal(d2.entries[0].line, 1);
}

// ----- RINEX 2 observations -------------------------------------------------------------------

void check_obs211(const std::string &path) {
  Diagnostics d;
  RinexObsReader r;
  assert_true(r.open(path, d));
  const ObsHeader &h = r.header();
  assert_near(h.version, 2.11, 1e-12);
  assert_int_equal(h.file_system, 'M');
  assert_string_equal(h.marker_name.c_str(), "TEST");
  assert_near(h.approx_position_m.x(), 4027893.7451, 0);
  assert_near(h.approx_position_m.y(), 307045.6112, 0);
  assert_near(h.approx_position_m.z(), 4919474.9105, 0);
  assert_near(h.antenna_delta_hen_m[0], 0.1234, 0);
  assert_near(h.interval_s, 30.0, 0);
  assert_string_equal(h.time_system.c_str(), "GPS");
  // 10 types: the "# / TYPES OF OBSERV" continuation line was read, and the one RINEX 2 list
  // serves every system.
  for (Sys s : {Sys::GPS, Sys::GLO, Sys::GAL, Sys::SBS, Sys::BDS, Sys::QZS}) {
    const auto it = h.obs_types.find(s);
    assert_true(it != h.obs_types.end());
    assert_int_equal(it->second.size(), 10);
    assert_string_equal(it->second[3].c_str(), "L1");
    assert_string_equal(it->second[9].c_str(), "C5");
  }

  ObsEpoch ep;
  // Epoch 1: 14 satellites, the last two on a continuation line; a blank system is GPS.
  assert_true(r.next(ep, d));
  assert_time(ep.time, 1835, 518400.0);
  assert_int_equal(ep.flag, 0);
  assert_near(ep.rcv_clock_offset_s, 0.000123456, 0);
  assert_int_equal(ep.sats.size(), 14);
  assert_true(ep.sats[2].sat.sys == Sys::GPS);
  assert_int_equal(ep.sats[2].sat.prn, 5);
  assert_true(ep.sats[10].sat.sys == Sys::GLO);
  assert_true(ep.sats[12].sat.sys == Sys::GAL);
  assert_int_equal(ep.sats[12].sat.prn, 11);
  assert_true(ep.sats[13].sat.sys == Sys::SBS);
  assert_int_equal(ep.sats[13].sat.prn, 20);
  for (const SatObs &s : ep.sats) assert_int_equal(s.values.size(), 10);
  const SatObs *g01 = find_sat(ep, Sys::GPS, 1);
  assert_non_null(g01);
  assert_near(g01->get("C1C"), 20100000.123, 0);
  assert_near(g01->get("C5X"), 20100007.0, 0);
  assert_near(g01->get("D2W"), -1228.567, 0);
  const SatObs *g07 = find_sat(ep, Sys::GPS, 7);
  const ObsValue *l1 = find_value(*g07, "L1C");
  assert_non_null(l1);
  assert_near(l1->value, 108675003.0, 0);
  assert_int_equal(l1->lli, 1);
  assert_int_equal(l1->ssi, 7);
  const SatObs *r02 = find_sat(ep, Sys::GLO, 2);
  assert_non_null(r02);
  assert_true(std::isnan(r02->get("C1W")));  // blank field
  assert_true(std::isnan(r02->get("C5C")));  // past the end of a short line
  assert_near(r02->get("C2P"), 20200003.123, 0);
  const SatObs *s20 = find_sat(ep, Sys::SBS, 20);
  assert_near(s20->get("S2I"), 50.0, 0);
  assert_near(find_sat(ep, Sys::GAL, 11)->get("C1X"), 21100000.123, 0);

  // The flag-4 event with two COMMENT records in between is not delivered.
  assert_true(r.next(ep, d));
  assert_time(ep.time, 1835, 518430.0);
  assert_int_equal(ep.flag, 0);
  assert_true(std::isnan(ep.rcv_clock_offset_s));
  assert_int_equal(ep.sats.size(), 3);
  const SatObs *g05 = find_sat(ep, Sys::GPS, 5);
  assert_near(g05->get("L2W"), 107625161.5, 0);
  assert_true(std::isnan(g05->get("D1C")));  // second line written as an empty line
  assert_true(std::isnan(g05->get("C5X")));

  // Flag 6 (cycle slips) skipped; then a power-failure epoch (flag 1) is delivered.
  assert_true(r.next(ep, d));
  assert_time(ep.time, 1835, 518460.0);
  assert_int_equal(ep.flag, 1);
  assert_int_equal(ep.sats.size(), 2);
  assert_near(find_sat(ep, Sys::GPS, 7)->get("C1C"), 20700060.123, 0);
  assert_false(r.next(ep, d));
  print_diags(d);
  assert_int_equal(d.entries.size(), 0);
  assert_int_equal(d.skipped_records, 0);
}

void test_obs211(void **) {
  check_obs211(fixture("rinex/obs211.rnx"));
}

void test_obs211_gzip(void **) {
  check_obs211(fixture("rinex/obs211.rnx.gz"));
}

void test_obs211_damaged(void **) {
  const std::string path = fixture("rinex/obs211_bad.rnx");
  Diagnostics d;
  RinexObsReader r;
  assert_true(r.open(path, d));
  ObsEpoch ep;
  std::vector<ObsEpoch> all;
  while (r.next(ep, d)) all.push_back(ep);
  print_diags(d);
  // Epoch 2 (month 13) is dropped with its data lines; in epoch 3 only G02 is dropped.
  assert_int_equal(all.size(), 3);
  assert_time(all[0].time, 1835, 518400.0);
  assert_time(all[1].time, 1835, 518460.0);
  assert_time(all[2].time, 1835, 518490.0);
  assert_int_equal(all[0].sats.size(), 2);
  assert_int_equal(all[1].sats.size(), 1);
  assert_int_equal(all[1].sats[0].sat.prn, 1);
  assert_near(all[1].sats[0].get("L1C"), 110250315.0, 0);
  assert_int_equal(all[2].sats.size(), 2);
  assert_near(all[2].sats[1].get("C2W"), 22000092.5, 0);
  assert_int_equal(d.entries.size(), 2);
  assert_int_equal(d.skipped_records, 2);
  assert_int_equal(d.entries[0].line, 9);
  assert_int_equal(d.entries[1].line, 14);
  assert_string_equal(d.entries[1].file.c_str(), path.c_str());
}

// ----- RINEX 3 observations -------------------------------------------------------------------

void test_obs302_bds_rename_and_bdt(void **) {
  Diagnostics d;
  RinexObsReader r;
  assert_true(r.open(fixture("rinex/obs302_bds.rnx"), d));
  const ObsHeader &h = r.header();
  assert_near(h.version, 3.02, 1e-12);
  assert_string_equal(h.time_system.c_str(), "BDT");
  const std::vector<std::string> &c = h.obs_types.at(Sys::BDS);
  assert_int_equal(c.size(), 6);
  assert_string_equal(c[0].c_str(), "C2I");
  assert_string_equal(c[1].c_str(), "L2I");
  assert_string_equal(c[2].c_str(), "D2I");
  assert_string_equal(c[3].c_str(), "S2I");
  assert_string_equal(c[4].c_str(), "C7I");                         // other bands untouched
  assert_string_equal(h.obs_types.at(Sys::GPS)[0].c_str(), "C1C");  // GPS band 1 untouched

  ObsEpoch ep;
  assert_true(r.next(ep, d));
  // 2019-04-02 00:00:00 BDT = GPS week 2047, 172800 s + 14 s.
  assert_time(ep.time, 2047, 172814.0);
  assert_int_equal(ep.sats.size(), 3);
  const SatObs *c05 = find_sat(ep, Sys::BDS, 5);
  assert_near(c05->get("C2I"), 38000123.456, 0);
  assert_true(std::isnan(c05->get("C1I")));
  assert_near(c05->get("L7I"), 153012345.678, 0);
  const SatObs *c11 = find_sat(ep, Sys::BDS, 11);
  assert_true(std::isnan(c11->get("C7I")));  // short line
  const ObsValue *l2 = find_value(*c11, "L2I");
  assert_int_equal(l2->lli, 1);
  assert_int_equal(l2->ssi, 8);
  assert_near(find_sat(ep, Sys::GPS, 10)->get("S1C"), 45.0, 0);
  assert_int_equal(find_sat(ep, Sys::GPS, 10)->values.size(), 3);

  assert_true(r.next(ep, d));
  assert_time(ep.time, 2047, 172844.0);
  assert_true(std::isnan(find_sat(ep, Sys::BDS, 5)->get("L2I")));
  assert_near(find_sat(ep, Sys::BDS, 11)->get("L7I"), 90234567.891, 0);
  assert_false(r.next(ep, d));
  print_diags(d);
  assert_int_equal(d.entries.size(), 0);
}

void test_obs304_damaged(void **) {
  const std::string path = fixture("rinex/obs304_bad.rnx");
  Diagnostics d;
  RinexObsReader r;
  assert_true(r.open(path, d));
  std::vector<ObsEpoch> all;
  ObsEpoch ep;
  while (r.next(ep, d)) all.push_back(ep);
  print_diags(d);
  // 5 epochs in the file: the one with a bad epoch line is dropped with its satellites;
  // the bad G12 line costs only G12; the flag-4 event in between is not an epoch.
  assert_int_equal(all.size(), 4);
  assert_time(all[0].time, 2169, 172800.0);
  assert_time(all[1].time, 2169, 172830.0);
  assert_time(all[2].time, 2169, 172860.0);
  assert_time(all[3].time, 2169, 172920.0);
  assert_int_equal(all[1].sats.size(), 2);
  assert_int_equal(all[1].sats[0].sat.prn, 2);
  assert_int_equal(all[1].sats[1].sat.prn, 25);
  assert_near(all[1].sats[1].get("L2W"), 98160122.7, 0);
  assert_near(all[2].rcv_clock_offset_s, -0.000012345678, 0);
  assert_int_equal(all[3].sats.size(), 3);
  assert_near(all[3].sats[2].get("C2W"), 24000123.25, 0);
  assert_int_equal(d.entries.size(), 2);
  assert_int_equal(d.skipped_records, 2);
  assert_int_equal(d.entries[0].line, 12);
  assert_int_equal(d.entries[1].line, 20);
  assert_string_equal(d.entries[0].file.c_str(), path.c_str());
}

void test_obs304_scale_factor(void **) {
  Diagnostics d;
  RinexObsReader r;
  assert_true(r.open(fixture("rinex/obs304_scale.rnx"), d));
  ObsEpoch ep;
  assert_true(r.next(ep, d));
  // "SYS / SCALE FACTOR" 10 for L1C only: the file holds 10x the phase.
  assert_near(ep.sats[0].get("L1C"), 110250000.1234, 1e-6);
  assert_near(ep.sats[0].get("C1C"), 21000000.125, 0);
  assert_near(ep.sats[0].get("S1C"), 44.5, 0);
  assert_false(r.next(ep, d));
  assert_int_equal(d.entries.size(), 0);
}

// ----- Navigation -----------------------------------------------------------------------------

void test_nav2(void **) {
  const std::string path = fixture("rinex/nav2.rnx");
  NavData nav;
  Diagnostics d;
  assert_true(read_rinex_nav(path, nav, d));
  print_diags(d);
  assert_true(nav.gps_iono.valid);
  assert_near(nav.gps_iono.alpha[0], 0.1118e-07, 0);
  assert_near(nav.gps_iono.alpha[3], -0.5960e-07, 0);
  assert_near(nav.gps_iono.beta[2], -0.1966e+06, 0);
  assert_near(nav.gps_iono.beta[3], 0.1311e+06, 0);
  assert_false(nav.bds_iono.valid);
  assert_int_equal(nav.leap_seconds, 17);
  // G12 has a garbled Cic: reported at its line and skipped; the records after it survive.
  assert_int_equal(nav.ephemerides.size(), 3);
  assert_int_equal(d.entries.size(), 1);
  assert_int_equal(d.entries[0].line, 27);
  assert_int_equal(d.skipped_records, 1);

  const Ephemeris &e = nav.ephemerides[0];
  assert_true(e.sat.sys == Sys::GPS);
  assert_int_equal(e.sat.prn, 7);
  assert_time(e.toc, 1835, 525600.0);
  assert_time(e.toe, 1835, 525600.0);
  assert_near(e.toe_sow_s, 525600.0, 0);
  assert_int_equal(e.week, 1835);
  assert_near(e.af0_s, 0.123456789012e-03, 0);
  assert_near(e.af1_sps, -0.227373675e-11, 0);
  assert_near(e.af2_sps2, 0.0, 0);
  assert_int_equal(e.iode, 45);
  assert_near(e.crs_m, -83.53125, 0);
  assert_near(e.delta_n_radps, 0.460233742e-08, 0);
  assert_near(e.m0_rad, 1.23456789012, 0);
  assert_near(e.cuc_rad, -0.435230136e-05, 0);
  assert_near(e.e, 0.912345678e-02, 0);
  assert_near(e.cus_rad, 0.763498246e-05, 0);
  assert_near(e.sqrt_a_sqrtm, 5153.62345678, 0);
  assert_near(e.cic_rad, 0.149011612e-07, 0);
  assert_near(e.omega0_rad, -2.81234567891, 0);
  assert_near(e.cis_rad, -0.74505806e-07, 0);
  assert_near(e.i0_rad, 0.96123456789, 0);
  assert_near(e.crc_m, 245.90625, 0);
  assert_near(e.omega_rad, 0.567890123456, 0);
  assert_near(e.omega_dot_radps, -0.812345678901e-08, 0);
  assert_near(e.idot_radps, 0.32144196e-09, 0);
  assert_near(e.ura_m, 2.0, 0);
  assert_int_equal(e.health, 0);
  assert_near(e.tgd_s[0], -0.111758709e-07, 0);
  assert_int_equal(e.iodc, 45);
  assert_time(e.ttr, 1835, 518418.0);
  assert_near(e.fit_interval_h, 4.0, 0);

  // Lower-case 'd' exponents, and a 10-bit week (811) resolved against toc.
  const Ephemeris &e2 = nav.ephemerides[1];
  assert_int_equal(e2.iode, 46);
  assert_near(e2.af0_s, 0.124e-03, 0);
  assert_int_equal(e2.week, 1835);
  assert_time(e2.toe, 1835, 532800.0);
  assert_time(e2.ttr, 1835, 525618.0);

  // 'E' exponents; toe at the start of week 1836 and a negative transmission time, which
  // RINEX defines as relative to the record's week: 18 s before the week started.
  const Ephemeris &e3 = nav.ephemerides[2];
  assert_int_equal(e3.sat.prn, 15);
  assert_time(e3.toc, 1836, 0.0);
  assert_time(e3.toe, 1836, 0.0);
  assert_time(e3.ttr, 1835, 604782.0);
  assert_near(e3.fit_interval_h, 4.0, 0);  // 0 in the file: unknown, the 4 h default
}

void test_nav3_mixed(void **) {
  NavData nav;
  Diagnostics d;
  assert_true(read_rinex_nav(fixture("rinex/nav3_mixed.rnx"), nav, d));
  print_diags(d);
  assert_int_equal(d.entries.size(), 0);
  assert_true(nav.gps_iono.valid);
  assert_near(nav.gps_iono.alpha[0], 1.0245e-08, 0);
  assert_near(nav.gps_iono.alpha[3], -1.1921e-07, 0);
  assert_near(nav.gps_iono.beta[0], 8.8064e+04, 0);
  assert_near(nav.gps_iono.beta[3], -3.2768e+05, 0);
  assert_true(nav.bds_iono.valid);
  assert_near(nav.bds_iono.alpha[1], 1.7881e-07, 0);
  assert_near(nav.bds_iono.beta[0], 1.1878e+05, 0);
  assert_int_equal(nav.leap_seconds, 18);
  // GLONASS, Galileo and SBAS records are counted and skipped.
  assert_int_equal(nav.skipped_other_systems, 3);
  assert_int_equal(nav.ephemerides.size(), 3);

  const Ephemeris &g = nav.ephemerides[0];
  assert_true(g.sat.sys == Sys::GPS);
  assert_int_equal(g.sat.prn, 5);
  assert_time(g.toc, 2169, 180000.0);
  assert_time(g.toe, 2169, 180000.0);
  assert_time(g.ttr, 2169, 172818.0);
  assert_near(g.af0_s, -3.83459963e-04, 0);
  assert_near(g.e, 1.02345678901e-02, 0);
  assert_near(g.ura_m, 2.8, 0);
  assert_int_equal(g.iode, 61);
  assert_int_equal(g.iodc, 61);
  assert_near(g.tgd_s[0], 5.12227416e-09, 0);

  // BDS: toc 2021-08-03 02:00:00 BDT, toe 180000 s of BDT week 813 -> both +14 s in GPST.
  const Ephemeris &c = nav.ephemerides[1];
  assert_true(c.sat.sys == Sys::BDS);
  assert_int_equal(c.sat.prn, 11);
  assert_time(c.toc, 2169, 180014.0);
  assert_time(c.toe, 2169, 180014.0);
  assert_near(c.toe_sow_s, 180000.0, 0);
  assert_int_equal(c.week, 813);
  assert_time(c.ttr, 2169, 179414.0);
  assert_int_equal(c.iode, 7);  // AODE
  assert_int_equal(c.iodc, 8);  // AODC
  assert_near(c.tgd_s[0], 2.1e-09, 0);
  assert_near(c.tgd_s[1], -1.21e-09, 0);
  assert_near(c.ura_m, 2.0, 0);
  assert_near(c.sqrt_a_sqrtm, 5282.62876129, 0);
  assert_near(c.omega_dot_radps, -6.8456789e-09, 0);
  assert_near(c.fit_interval_h, 1.0, 0);

  const Ephemeris &g2 = nav.ephemerides[2];
  assert_time(g2.toe, 2169, 0.0);
  assert_time(g2.ttr, 2168, 604782.0);

  // Appending a second file merges records; iono stays valid.
  assert_true(read_rinex_nav(fixture("rinex/nav2.rnx"), nav, d));
  assert_int_equal(nav.ephemerides.size(), 6);
  assert_near(nav.gps_iono.alpha[0], 0.1118e-07, 0);
  assert_true(nav.bds_iono.valid);
}

// ----- Meteorological -------------------------------------------------------------------------

void test_met2(void **) {
  MetData met;
  Diagnostics d;
  assert_true(read_rinex_met(fixture("rinex/met2.rnx"), met, d));
  print_diags(d);
  assert_int_equal(d.entries.size(), 0);
  assert_near(met.version, 2.11, 1e-12);
  assert_int_equal(met.obs_types.size(), 10);
  assert_string_equal(met.obs_types[9].c_str(), "HI");
  // The PR sensor's position, not the TD one listed after it.
  assert_near(met.sensor_position_m.x(), 4027893.1, 0);
  assert_near(met.sensor_position_m.z(), 4919475.3, 0);
  assert_near(met.sensor_height_m, 123.456, 0);
  assert_int_equal(met.samples.size(), 3);
  assert_time(met.samples[0].time, 1835, 518400.0);
  assert_near(met.samples[0].pressure_pa, 101320.0, 1e-6);
  assert_near(met.samples[0].temperature_k, 285.65, 1e-9);
  assert_near(met.samples[0].humidity_pct, 65.0, 0);
  assert_true(std::isnan(met.samples[1].humidity_pct));  // -999.9
  assert_near(met.samples[1].pressure_pa, 101310.0, 1e-6);
  assert_time(met.samples[2].time, 1835, 519000.0);
  assert_near(met.samples[2].pressure_pa, 101290.0, 1e-6);
}

void test_met3(void **) {
  const std::string path = fixture("rinex/met3.rnx");
  MetData met;
  Diagnostics d;
  assert_true(read_rinex_met(path, met, d));
  print_diags(d);
  assert_near(met.version, 3.04, 1e-12);
  assert_int_equal(met.obs_types.size(), 3);
  assert_string_equal(met.obs_types[0].c_str(), "HR");
  assert_near(met.sensor_height_m, 98.765, 0);
  // The record with a garbled pressure is reported and skipped.
  assert_int_equal(met.samples.size(), 3);
  assert_int_equal(d.entries.size(), 1);
  assert_int_equal(d.entries[0].line, 8);
  assert_int_equal(d.skipped_records, 1);
  assert_time(met.samples[0].time, 2169, 172800.0);
  assert_near(met.samples[0].humidity_pct, 55.5, 0);
  assert_near(met.samples[0].pressure_pa, 98760.0, 1e-6);
  assert_near(met.samples[0].temperature_k, 294.55, 1e-9);
  assert_time(met.samples[2].time, 2169, 173700.0);
  assert_near(met.samples[2].pressure_pa, 98740.0, 1e-6);
}

}  // namespace

// Iono coefficients across nav files: a file without them takes them from another file of
// the same day, never from another day; none at all gives the documented default.
static void test_choose_klobuchar(void **) {
  const GpsTime day{2111, 345600.0};
  Ephemeris e;
  e.toe = day + 7200.0;
  NavData no_iono, same_day, other_day;
  no_iono.ephemerides = {e};
  same_day.ephemerides = {e};
  same_day.gps_iono.valid = true;
  same_day.gps_iono.alpha = {1e-8, 0, 0, 0};
  same_day.bds_iono.valid = true;
  same_day.bds_iono.beta = {9e4, 0, 0, 0};
  Ephemeris old = e;
  old.toe = day - 5 * 86400.0;
  other_day.ephemerides = {old};
  other_day.gps_iono.valid = true;
  other_day.gps_iono.alpha = {7e-9, 0, 0, 0};
  IonoChoice c = choose_klobuchar({no_iono, other_day, same_day}, day);
  assert_false(c.gps_defaulted);
  assert_near(c.gps.alpha[0], 1e-8, 0);
  assert_true(c.bds.valid);
  assert_near(c.bds.beta[0], 9e4, 0);
  c = choose_klobuchar({no_iono, other_day}, day);
  assert_true(c.gps_defaulted);
  assert_near(c.gps.alpha[0], default_klobuchar().alpha[0], 0);
  assert_false(c.bds.valid);
}

// Found by fuzz_rinex_obs: a RINEX 3 "SYS / # / OBS TYPES" record in a version 2 file gave
// GPS three codes and every other system none, and the epoch's GLONASS satellite was read
// with GPS's count of values from an empty code table. The record is refused; the
// version 2 types apply to every system.
static void test_obs2_with_rinex3_types_record(void **) {
  const std::string text =
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "G    3 C1C L1C S1C                                          SYS / # / OBS TYPES\n"
      "     2    C1    L1                                          # / TYPES OF OBSERV\n"
      "  2015     3    14     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n"
      " 15  3 14  0  0  0.0000000  0  2G01R02\n"
      "  20100000.123   105525003.000 7\n"
      "  20700001.623   108675003.000 7\n";
  Diagnostics diag;
  RinexObsReader r;
  assert_true(r.open_text("mixed.obs", text, diag));
  assert_int_equal(diag.entries.size(), 1);
  assert_true(diag.entries[0].message.find("SYS / # / OBS TYPES in a RINEX 2 file") !=
              std::string::npos);
  ObsEpoch e;
  assert_true(r.next(e, diag));
  assert_int_equal(e.sats.size(), 2);
  for (const SatObs &so : e.sats) assert_int_equal(so.values.size(), 2);
  assert_near(e.sats[1].get("C1C"), 20700001.623, 1e-6);
}

// A RINEX 2 file listing an IRNSS satellite (which version 2 does not define, so its types
// record gives it no codes): found by fuzz_rinex_obs reading past an empty code table. The
// satellite is reported and its line consumed; the others are read.
static void test_obs2_system_without_types(void **) {
  const std::string text =
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "     2    C1    L1                                          # / TYPES OF OBSERV\n"
      "  2015     3    14     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n"
      " 15  3 14  0  0  0.0000000  0  3G01I07G03\n"
      "  20100000.123   105525003.000 7\n"
      "  20400000.123   107000003.000 7\n"
      "  20700001.623   108675003.000 7\n";
  Diagnostics diag;
  RinexObsReader r;
  assert_true(r.open_text("irnss.obs", text, diag));
  ObsEpoch e;
  assert_true(r.next(e, diag));
  assert_int_equal(e.sats.size(), 2);
  assert_near(e.sats[1].get("C1C"), 20700001.623, 1e-6);
  assert_int_equal(diag.entries.size(), 1);
  assert_true(diag.entries[0].message.find("I07 of a system without observation types") !=
              std::string::npos);
  assert_int_equal(diag.entries[0].line, 7);
}

// Observation values are read by hand when laid out as F14.3: every value must still be the
// double that correct decimal rounding gives (strtod here), whatever its sign and size.
// The F14.3 reader's fast paths (the eight-character word, the digit loop) must read every
// field as the general reader does, or leave it to it: the same verdict and the same double,
// bit for bit, for right-aligned numbers of every length and sign and for fields garbled by
// blanks, signs, points and letters anywhere in the integer part.
static void test_f14_3_matches_general_reader(void **) {
  const char alphabet[] = "  -0123456789.+x";
  unsigned seed = 11;
  const auto next = [&] { return seed = seed * 1103515245u + 12345u, seed >> 8; };
  int fast = 0;
  for (int i = 0; i < 200000; ++i) {
    std::string f;
    if (i % 2) {  // a number as writers lay it out
      const int digits = 1 + static_cast<int>(next() % 10);
      std::string num = (next() % 3 == 0 && digits < 10) ? "-" : "";
      for (int k = 0; k < digits; ++k) num += static_cast<char>('0' + next() % 10);
      f = std::string(10 - std::min<size_t>(10, num.size()), ' ') + num.substr(0, 10);
    } else {  // anything in the integer part
      for (int k = 0; k < 10; ++k) f += alphabet[next() % (sizeof alphabet - 1)];
    }
    f += '.';
    for (int k = 0; k < 3; ++k) f += static_cast<char>('0' + next() % 10);
    const std::string line = "xx" + f + "  ";
    double a = 0, b = 0;
    const rinex::Num na = rinex::parse_f14_3(line, 2, a);
    const rinex::Num nb = rinex::parse_double(line, 2, 14, b);
    if (na != nb) fail_msg("'%s': verdict %d, general reader %d", f.c_str(), int(na), int(nb));
    if (na == rinex::Num::Ok && std::memcmp(&a, &b, sizeof a) != 0)
      fail_msg("'%s': %.17g, general reader %.17g", f.c_str(), a, b);
    if (na == rinex::Num::Ok) ++fast;
  }
  assert_true(fast > 100000);  // most fields were numbers: the fast paths were exercised
}

static void test_obs_values_exact(void **) {
  std::string text =
      "     3.04           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE\n"
      "G    4 C1C L1C D1C S1C                                      SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n";
  std::vector<std::string> fields;
  const char *fixed[] = {"        -0.000", "          .125", "         -.500", "  -1234567.891",
                         "9999999999.999", "   +123456.789", "         0.001", " 123456789.0  "};
  for (const char *f : fixed) fields.push_back(f);
  unsigned seed = 7;
  for (int i = 0; i < 4000; ++i) {
    seed = seed * 1103515245u + 12345u;
    const double mag = std::pow(10.0, (seed >> 8) % 9) * ((seed >> 4) % 1000) / 997.0;  // < 1e9: F14.3
    char b[32];
    std::snprintf(b, sizeof b, "%14.3f", (seed & 1) ? -mag : mag);
    fields.push_back(b);
  }
  while (fields.size() % 4) fields.push_back("     12345.678");
  for (size_t e = 0; e < fields.size() / 4; ++e) {
    char head[64];
    std::snprintf(head, sizeof head, "> 2020 06 25 00 %02zu %10.7f  0  1\n", e / 60 % 60,
                  static_cast<double>(e % 60));
    text += head;
    text += "G01";
    for (int k = 0; k < 4; ++k) text += fields[4 * e + k] + "  ";
    text += "\n";
  }
  Diagnostics diag;
  RinexObsReader r;
  assert_true(r.open_text("values.rnx", text, diag));
  ObsEpoch ep;
  size_t at = 0;
  while (r.next(ep, diag)) {
    assert_int_equal(ep.sats.size(), 1);
    for (const ObsValue &v : ep.sats[0].values) {
      const double want = std::strtod(fields[at].c_str(), nullptr);
      if (std::memcmp(&want, &v.value, sizeof want) != 0)
        fail_msg("field '%s': read %.17g, want %.17g", fields[at].c_str(), v.value, want);
      ++at;
    }
  }
  print_diags(diag);
  assert_int_equal(diag.entries.size(), 0);
  assert_int_equal(at, fields.size());
}

// keep_systems: the other systems' satellites are not delivered, nor their lines checked.
static void test_obs_keep_systems(void **) {
  const std::string v3 =
      "     3.04           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "G    1 C1C                                                  SYS / # / OBS TYPES\n"
      "C    1 C2I                                                  SYS / # / OBS TYPES\n"
      "E    1 C1C                                                  SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n"
      "> 2020 06 25 00 00  0.0000000  0  3\n"
      "G01  20100000.123\n"
      "E11  2010000x.123\n"
      "C05  38100000.456\n";
  Diagnostics diag;
  RinexObsReader r;
  assert_true(r.open_text("mixed3.rnx", v3, diag));
  r.keep_systems({Sys::BDS});
  ObsEpoch ep;
  assert_true(r.next(ep, diag));
  assert_int_equal(ep.sats.size(), 1);
  assert_true(ep.sats[0].sat.sys == Sys::BDS);
  assert_near(ep.sats[0].get("C2I"), 38100000.456, 1e-6);
  assert_int_equal(diag.entries.size(), 0);
  // Every system (the default): the damaged Galileo line is reported and skipped.
  RinexObsReader all;
  assert_true(all.open_text("mixed3.rnx", v3, diag));
  assert_true(all.next(ep, diag));
  assert_int_equal(ep.sats.size(), 2);
  assert_int_equal(diag.skipped_records, 1);

  const std::string v2 =
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
      "     2    C1    L1                                          # / TYPES OF OBSERV\n"
      "  2015     3    14     0     0    0.0000000     GPS         TIME OF FIRST OBS\n"
      "                                                            END OF HEADER\n"
      " 15  3 14  0  0  0.0000000  0  3G01R02G03\n"
      "  20100000.123   105525003.000 7\n"
      "  20700001.623   108675003.000 7\n"
      "  2080000x.623   108675003.000 7\n"
      " 15  3 14  0  0 30.0000000  0  1R02\n"
      "  20700002.623   108675004.000 7\n";
  Diagnostics d2;
  RinexObsReader r2;
  assert_true(r2.open_text("mixed2.obs", v2, d2));
  r2.keep_systems({Sys::GLO});
  assert_true(r2.next(ep, d2));
  assert_int_equal(ep.sats.size(), 1);
  assert_true(ep.sats[0].sat.sys == Sys::GLO);
  assert_near(ep.sats[0].get("C1C"), 20700001.623, 1e-6);
  assert_true(r2.next(ep, d2));
  assert_int_equal(ep.sats.size(), 1);
  assert_near(ep.sats[0].get("C1C"), 20700002.623, 1e-6);
  assert_false(r2.next(ep, d2));
  print_diags(d2);
  assert_int_equal(d2.entries.size(), 0);
}

// The epoch's satellites asked for in its order (a report that skips some), out of order, and
// one the epoch does not have: each finds its own entry, the same satellite twice in the
// epoch included (the first asked for gets the first).
static void test_sat_obs_cursor(void **) {
  ObsEpoch ep;
  for (int prn : {3, 7, 9, 7, 12}) {
    SatObs so;
    so.sat = {Sys::GPS, prn};
    ep.sats.push_back(so);
  }
  SatObsCursor in_order(ep);
  assert_ptr_equal(in_order.find({Sys::GPS, 3}), &ep.sats[0]);
  assert_ptr_equal(in_order.find({Sys::GPS, 7}), &ep.sats[1]);
  assert_ptr_equal(in_order.find({Sys::GPS, 7}), &ep.sats[3]);
  assert_ptr_equal(in_order.find({Sys::GPS, 12}), &ep.sats[4]);
  assert_ptr_equal(in_order.find({Sys::GPS, 9}), &ep.sats[2]);  // behind the last: from the start
  assert_null(in_order.find({Sys::BDS, 9}));
  assert_ptr_equal(in_order.find({Sys::GPS, 12}), &ep.sats[4]);  // a miss moves nothing
}

// Per-satellite state in a sorted vector: inserted in any order it stays sorted, a second
// insert of a key gives the stored value back, and a key never inserted is not found.
static void test_sorted_entries(void **) {
  std::vector<std::pair<SatId, int>> v;
  for (const SatId s : {SatId{Sys::BDS, 3}, SatId{Sys::GPS, 12}, SatId{Sys::GPS, 3}})
    insert_sorted(v, s) = s.prn * 10 + static_cast<int>(s.sys);
  assert_int_equal(v.size(), 3);
  assert_true(std::is_sorted(v.begin(), v.end(),
                             [](const auto &a, const auto &b) { return a.first < b.first; }));
  insert_sorted(v, SatId{Sys::GPS, 12}) += 1;
  assert_int_equal(v.size(), 3);
  assert_int_equal(find_sorted(v, SatId{Sys::GPS, 12})->second, 121);
  assert_int_equal(find_sorted(v, SatId{Sys::BDS, 3})->second, 31);
  assert_true(find_sorted(v, SatId{Sys::GPS, 7}) == v.end());
  assert_true(find_sorted(v, SatId{Sys::BDS, 12}) == v.end());
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_line_reader_long_lines_and_crlf),
      cmocka_unit_test(test_open_failures),
      cmocka_unit_test(test_obs211),
      cmocka_unit_test(test_obs211_gzip),
      cmocka_unit_test(test_obs211_damaged),
      cmocka_unit_test(test_obs302_bds_rename_and_bdt),
      cmocka_unit_test(test_obs304_damaged),
      cmocka_unit_test(test_obs304_scale_factor),
      cmocka_unit_test(test_nav2),
      cmocka_unit_test(test_nav3_mixed),
      cmocka_unit_test(test_met2),
      cmocka_unit_test(test_met3),
      cmocka_unit_test(test_choose_klobuchar),
      cmocka_unit_test(test_obs2_with_rinex3_types_record),
      cmocka_unit_test(test_obs2_system_without_types),
      cmocka_unit_test(test_obs_values_exact),
      cmocka_unit_test(test_f14_3_matches_general_reader),
      cmocka_unit_test(test_obs_keep_systems),
      cmocka_unit_test(test_sat_obs_cursor),
      cmocka_unit_test(test_sorted_entries),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
