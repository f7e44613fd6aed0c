// NMEA out (sensors/nmea): the sentences of hand-made solutions, field by field: checksums,
// UTC from GPS time, the coordinates, the fix quality / fix type / mode indicator of every
// mode and integrity state, the DOPs, the error ellipse from the covariance, GSA and GSV
// paging. No bus.
#include "nmea.hpp"
// Last: cmocka's macros must not reach the headers above.
#include "cmocka_wrap.hpp"

namespace {

// The USNO antenna, 2005-01-20 12:00:43 GPST (week 1306): UTC is 13 s behind.
apvt::pvt_t usno_fix() {
  apvt::pvt_t p;
  p.version = apvt::pvt_t::VERSION;
  p.gps_week = 1306;
  p.gps_tow_s = 388843.0;
  p.mode = 1;
  p.valid = true;
  p.flags = 0;
  p.lat_deg = 38.918962389;
  p.lon_deg = -77.066223595;
  p.height_m = 48.8784;
  p.gdop = 2.3;
  p.pdop = 2.05;
  p.hdop = 1.23;
  p.vdop = 1.64;
  // 4 m^2 east, 1 m^2 north, 9 m^2 up, in ENU; rotated to ECEF below.
  const double la = p.lat_deg * M_PI / 180, lo = p.lon_deg * M_PI / 180;
  const double R[3][3] = {
      {-std::sin(lo), std::cos(lo), 0},
      {-std::sin(la) * std::cos(lo), -std::sin(la) * std::sin(lo), std::cos(la)},
      {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)}};
  const double d[3] = {4, 1, 9};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += R[k][i] * d[k] * R[k][j];
      p.covariance_ecef_m2[3 * i + j] = s;
    }
  for (double &v : p.velocity_ecef_mps) v = 0;
  p.clock_drift_mps = 0;
  const int prns[] = {3, 16, 19, 23, 25, 27};
  for (int prn : prns) {
    apvt::sat_id_t s;
    s.system = 0;
    s.prn = static_cast<int16_t>(prn);
    p.sats.push_back(s);
    apvt::sat_view_t v;
    v.system = 0;
    v.prn = static_cast<int16_t>(prn);
    v.used = true;
    v.azimuth_deg = 10.0 * prn;
    v.elevation_deg = 20 + prn;
    v.cn0_dbhz = 45.4;
    v.residual_m = prn == 3 ? 1.0 : -1.0;
    p.view.push_back(v);
  }
  apvt::sat_view_t low;
  low.system = 0;
  low.prn = 15;
  low.used = false;
  low.azimuth_deg = 359.7;
  low.elevation_deg = 5.2;
  low.cn0_dbhz = std::nan("");
  low.residual_m = std::nan("");
  p.view.push_back(low);
  p.n_sats = static_cast<int16_t>(p.sats.size());
  p.n_view = static_cast<int16_t>(p.view.size());
  return p;
}

std::vector<std::string> fields(const std::string &s) {
  // "$BODY*hh\r\n" -> the comma-separated fields of BODY.
  const std::string body = s.substr(1, s.find('*') - 1);
  std::vector<std::string> f;
  size_t a = 0;
  for (;;) {
    const size_t c = body.find(',', a);
    f.push_back(body.substr(a, c == std::string::npos ? std::string::npos : c - a));
    if (c == std::string::npos) return f;
    a = c + 1;
  }
}

void checksum_ok(const std::string &s) {
  assert_true(s.size() > 6 && s[0] == '$');
  assert_true(s.compare(s.size() - 2, 2, "\r\n") == 0);
  const size_t star = s.find('*');
  assert_true(star != std::string::npos && star + 5 == s.size());
  unsigned x = 0;
  for (size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(s[i]);
  char hex[4];
  std::snprintf(hex, sizeof hex, "%02X", x);
  assert_string_equal(s.substr(star + 1, 2).c_str(), hex);
  assert_true(s.size() <= 82);  // NMEA 0183's limit, CR LF included
}

void known_checksum(void **) {
  // A sentence gpsd accepted from GNSS-SDR, checksum as the receiver wrote it.
  assert_string_equal(
      apvt_nmea::sentence("GPGSA,A,3,03,15,16,19,21,23,25,27,,,,,1.8,1.1,1.4").c_str(),
      "$GPGSA,A,3,03,15,16,19,21,23,25,27,,,,,1.8,1.1,1.4*36\r\n");
}

void full_fix(void **) {
  const std::vector<std::string> s = apvt_nmea::sentences(usno_fix());
  for (const std::string &x : s) checksum_ok(x);
  // GGA RMC GSA GST ZDA GSV GSV (7 in view: two GSV)
  assert_int_equal(s.size(), 7);
  const std::vector<std::string> gga = fields(s[0]);
  assert_string_equal(gga[0].c_str(), "GPGGA");
  assert_string_equal(gga[1].c_str(), "120030.00");  // 12:00:43 GPST - 13 s
  assert_string_equal(gga[2].c_str(), "3855.1377433");
  assert_string_equal(gga[3].c_str(), "N");
  assert_string_equal(gga[4].c_str(), "07703.9734157");
  assert_string_equal(gga[5].c_str(), "W");
  assert_string_equal(gga[6].c_str(), "1");
  assert_string_equal(gga[7].c_str(), "06");
  assert_string_equal(gga[8].c_str(), "1.2");
  assert_string_equal(gga[9].c_str(), "48.878");
  assert_string_equal(gga[11].c_str(), "0.000");  // geoid separation: none applied
  const std::vector<std::string> rmc = fields(s[1]);
  assert_string_equal(rmc[0].c_str(), "GPRMC");
  assert_string_equal(rmc[2].c_str(), "A");
  assert_string_equal(rmc[7].c_str(), "0.000");
  assert_string_equal(rmc[9].c_str(), "200105");
  assert_string_equal(rmc[12].c_str(), "A");
  assert_string_equal(rmc[13].c_str(), "S");
  const std::vector<std::string> gsa = fields(s[2]);
  assert_string_equal(gsa[0].c_str(), "GPGSA");
  assert_string_equal(gsa[2].c_str(), "3");
  assert_string_equal(gsa[3].c_str(), "03");
  assert_string_equal(gsa[8].c_str(), "27");
  assert_string_equal(gsa[9].c_str(), "");
  assert_string_equal(gsa[15].c_str(), "2.0");  // PDOP 2.05 -> %.1f
  assert_string_equal(gsa[16].c_str(), "1.2");
  assert_string_equal(gsa[17].c_str(), "1.6");
  assert_string_equal(gsa[18].c_str(), "1");  // system id GPS
  const std::vector<std::string> gst = fields(s[3]);
  assert_string_equal(gst[0].c_str(), "GPGST");
  assert_string_equal(gst[2].c_str(), "1.000");  // residual RMS
  assert_string_equal(gst[3].c_str(), "2.000");  // semi-major: east, 2 m
  assert_string_equal(gst[4].c_str(), "1.000");
  assert_string_equal(gst[5].c_str(), "90.0");   // pointing east
  assert_string_equal(gst[6].c_str(), "1.000");  // latitude (north) error
  assert_string_equal(gst[7].c_str(), "2.000");
  assert_string_equal(gst[8].c_str(), "3.000");
  const std::vector<std::string> zda = fields(s[4]);
  assert_string_equal(zda[0].c_str(), "GPZDA");
  assert_string_equal(zda[1].c_str(), "120030.00");
  assert_string_equal(zda[2].c_str(), "20");
  assert_string_equal(zda[3].c_str(), "01");
  assert_string_equal(zda[4].c_str(), "2005");
  const std::vector<std::string> gsv1 = fields(s[5]), gsv2 = fields(s[6]);
  assert_string_equal(gsv1[0].c_str(), "GPGSV");
  assert_string_equal(gsv1[1].c_str(), "2");
  assert_string_equal(gsv1[2].c_str(), "1");
  assert_string_equal(gsv1[3].c_str(), "7");
  assert_string_equal(gsv1[4].c_str(), "03");
  assert_string_equal(gsv1[5].c_str(), "23");
  assert_string_equal(gsv1[6].c_str(), "030");
  assert_string_equal(gsv1[7].c_str(), "45");
  assert_int_equal(gsv2.size(), 4 + 3 * 4 + 1);
  assert_string_equal(gsv2[12].c_str(), "15");
  assert_string_equal(gsv2[13].c_str(), "05");
  assert_string_equal(gsv2[14].c_str(), "000");  // 359.7 rounds to north
  assert_string_equal(gsv2[15].c_str(), "");     // no C/N0
}

void modes_and_integrity(void **) {
  struct Case {
    int mode;
    bool valid;
    int quality, fix_type;
    char rmc_mode;
    const char *status, *nav;
  } const cases[] = {
      {1, true, 1, 3, 'A', "A", "S"},  {1, false, 0, 1, 'A', "V", "U"},
      {2, true, 6, 2, 'E', "A", "S"},  {3, true, 6, 3, 'E', "A", "S"},
      {4, true, 6, 2, 'E', "A", "S"},  {4, false, 0, 1, 'E', "V", "U"},
      {0, false, 0, 1, 'N', "V", "V"},
  };
  for (const Case &c : cases) {
    apvt::pvt_t p = usno_fix();
    p.mode = static_cast<int8_t>(c.mode);
    p.valid = c.valid;
    if (c.mode == 0) {
      p.lat_deg = p.lon_deg = p.height_m = std::nan("");
      p.sats.clear();
      p.n_sats = 0;
    }
    assert_int_equal(apvt_nmea::gga_quality(p), c.quality);
    assert_int_equal(apvt_nmea::gsa_fix_type(p), c.fix_type);
    assert_int_equal(apvt_nmea::rmc_mode(p), c.rmc_mode);
    const std::vector<std::string> s = apvt_nmea::sentences(p);
    for (const std::string &x : s) checksum_ok(x);
    const std::vector<std::string> gga = fields(s[0]), rmc = fields(s[1]);
    assert_int_equal(std::atoi(gga[6].c_str()), c.quality);
    assert_string_equal(rmc[2].c_str(), c.status);
    assert_string_equal(rmc[13].c_str(), c.nav);
    if (c.mode == 0) {
      assert_string_equal(gga[2].c_str(), "");
      assert_string_equal(gga[9].c_str(), "");
      assert_string_equal(fields(s[3])[3].c_str(), "");  // GST: no ellipse without a fix
    }
    // The time is there whatever the fix: ZDA is what a consumer takes it from when RMC is V.
    int zda = 0;
    for (const std::string &x : s) zda += x.rfind("$GPZDA,120030.00,20,01,2005,", 0) == 0;
    assert_int_equal(zda, 1);
  }
}

void systems_and_paging(void **) {
  apvt::pvt_t p = usno_fix();
  p.sats.clear();
  p.view.clear();
  for (int i = 1; i <= 14; ++i) {
    apvt::sat_id_t s;
    s.system = 1;  // BeiDou
    s.prn = static_cast<int16_t>(i);
    p.sats.push_back(s);
  }
  apvt::sat_id_t g;
  g.system = 0;
  g.prn = 5;
  p.sats.push_back(g);
  p.n_sats = static_cast<int16_t>(p.sats.size());
  p.n_view = 0;
  const std::vector<std::string> s = apvt_nmea::sentences(p);
  for (const std::string &x : s) checksum_ok(x);
  assert_true(s[0].rfind("$GNGGA,", 0) == 0);
  assert_string_equal(fields(s[0])[7].c_str(), "15");
  // GSA: GPS (1 sentence), BeiDou 14 satellites (2 sentences), talker GN, system ids.
  assert_true(s[2].rfind("$GNGSA,", 0) == 0);
  assert_string_equal(fields(s[2])[18].c_str(), "1");
  assert_string_equal(fields(s[3])[18].c_str(), "4");
  assert_string_equal(fields(s[4])[3].c_str(), "13");
  assert_string_equal(fields(s[4])[18].c_str(), "4");
  assert_true(s[5].rfind("$GNGST,", 0) == 0);
  assert_true(s[6].rfind("$GNZDA,", 0) == 0);
  assert_int_equal(s.size(), 7);  // no GSV without satellites in view
}

void utc_rounding(void **) {
  apvt::pvt_t p = usno_fix();
  p.gps_tow_s = 388812.9999;  // 11:59:59.9999 UTC rounds up to 12:00:00.00
  assert_string_equal(fields(apvt_nmea::sentences(p)[0])[1].c_str(), "120000.00");
  p.gps_week = 2330;  // 2024: 18 leap seconds
  p.gps_tow_s = 388843.0;
  assert_string_equal(fields(apvt_nmea::sentences(p)[0])[1].c_str(), "120025.00");
  assert_string_equal(fields(apvt_nmea::sentences(p)[1])[9].c_str(), "050924");
}

// A run through the leap second at the end of 2016, one solution a second and a last one at
// 10 Hz: UTC counts 23:59:59, 23:59:60, 00:00:00 on the right dates (GPS - UTC is 17 s up to
// and during the inserted second, 18 s after it), never a second twice or none.
void utc_across_the_2016_leap_second(void **) {
  apvt::pvt_t p = usno_fix();
  p.gps_week = 1929;                // 2016-12-31 is the Saturday of week 1929
  const double sat = 6 * 86400.0;  // Saturday 00:00 GPST
  struct {
    double tow_s;
    const char *time, *date, *zda_day, *zda_year;
  } cases[] = {
      {sat + 86400.0 - 1.0, "235942.00", "311216", "31", "2016"},   // GPST 23:59:59
      {sat + 86400.0 + 0.0, "235943.00", "311216", "31", "2016"},   // GPST 00:00:00 (week 1930)
      {sat + 86400.0 + 16.0, "235959.00", "311216", "31", "2016"},  // GPST 00:00:16
      {sat + 86400.0 + 17.0, "235960.00", "311216", "31", "2016"},  // the inserted second
      {sat + 86400.0 + 17.9, "235960.90", "311216", "31", "2016"},
      {sat + 86400.0 + 17.996, "000000.00", "010117", "01", "2017"},  // rounds to 00:00:00
      {sat + 86400.0 + 18.0, "000000.00", "010117", "01", "2017"},
      {sat + 86400.0 + 18.1, "000000.10", "010117", "01", "2017"},
  };
  for (const auto &k : cases) {
    apvt::pvt_t q = p;
    q.gps_week = k.tow_s >= 604800.0 ? 1930 : 1929;
    q.gps_tow_s = k.tow_s >= 604800.0 ? k.tow_s - 604800.0 : k.tow_s;
    const std::vector<std::string> s = apvt_nmea::sentences(q);
    const std::vector<std::string> rmc = fields(s[1]);
    const std::vector<std::string> zda = fields(s[4]);
    assert_string_equal(rmc[1].c_str(), k.time);
    assert_string_equal(rmc[9].c_str(), k.date);
    assert_string_equal(zda[1].c_str(), k.time);
    assert_string_equal(zda[2].c_str(), k.zda_day);
    assert_string_equal(zda[4].c_str(), k.zda_year);
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(known_checksum),      cmocka_unit_test(full_fix),
      cmocka_unit_test(modes_and_integrity), cmocka_unit_test(systems_and_paging),
      cmocka_unit_test(utc_rounding),        cmocka_unit_test(utc_across_the_2016_leap_second),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
