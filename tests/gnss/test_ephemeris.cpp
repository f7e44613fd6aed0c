// Broadcast orbit/clock and ephemeris selection. Expected values are independent of the code
// under test:
//  - records typed from the real ESBC 2020-177 mixed nav file (RINEX 3.05) as literals;
//  - positions and clocks computed from those records by RTKLIB 2.4.3 b34 (Debian rtklib,
//    rnx2rtkp -x 4 trace, "satposs" lines: GPST time to 1 us, position to 1 mm, clock to
//    1 ps), an independent implementation of the same ICD formulas;
//  - the GRG0MGXFIN precise orbit (SP3, centre of mass) for the same day;
//  - physics: GEO radius and longitude, r.v relativity relation, Kepler's equation.
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "gnss/ephemeris.hpp"
// cmocka last: its macros clash with standard headers included after it.
#include "cmocka_wrap.hpp"

using namespace apvt;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Record from the numbers of a RINEX 3 navigation record in file order: af0 af1 af2, then
/// broadcast orbit lines 1-7 (4 values each, blanks as 0). toc is the record's epoch in the
/// system's own time scale; BDS times are converted to GPST as the reader does.
Ephemeris from_rinex(Sys sys, int prn, const CivilTime &toc, const std::vector<double> &v) {
  Ephemeris e;
  e.sat = SatId{sys, prn};
  e.af0_s = v[0], e.af1_sps = v[1], e.af2_sps2 = v[2];
  e.iode = static_cast<int>(v[3]), e.crs_m = v[4], e.delta_n_radps = v[5], e.m0_rad = v[6];
  e.cuc_rad = v[7], e.e = v[8], e.cus_rad = v[9], e.sqrt_a_sqrtm = v[10];
  e.toe_sow_s = v[11], e.cic_rad = v[12], e.omega0_rad = v[13], e.cis_rad = v[14];
  e.i0_rad = v[15], e.crc_m = v[16], e.omega_rad = v[17], e.omega_dot_radps = v[18];
  e.idot_radps = v[19], e.week = static_cast<int>(v[21]);
  e.ura_m = v[23], e.health = static_cast<int>(v[24]), e.tgd_s[0] = v[25];
  if (sys == Sys::GPS) {
    e.iodc = static_cast<int>(v[26]);
    e.toc = gps_from_civil(toc);
    e.toe = GpsTime{e.week, e.toe_sow_s};
    e.ttr = GpsTime{e.week, v[27]};
    e.fit_interval_h = v[28];
  } else {
    e.tgd_s[1] = v[26];
    e.iodc = static_cast<int>(v[28]);
    e.toc = gps_from_civil(toc) + (-kBdtMinusGpst_s);
    e.toe = gps_from_bdt(e.week, e.toe_sow_s);
    e.ttr = gps_from_bdt(e.week, v[27]);
    e.fit_interval_h = 1;
  }
  return e;
}

// G17 2020 06 25 04 00 00 (GPS IIR-M).
Ephemeris g17() {
  return from_rinex(Sys::GPS, 17, {2020, 6, 25, 4, 0, 0},
                    {2.860170789063e-04,
                     5.911715561524e-12,
                     0.000000000000e+00,
                     1.600000000000e+01,
                     1.102500000000e+02,
                     3.702297072677e-09,
                     2.689968501471e+00,
                     5.718320608139e-06,
                     1.323437143583e-02,
                     5.900859832764e-06,
                     5.153720220566e+03,
                     3.600000000000e+05,
                     1.173466444016e-07,
                     1.575332633876e+00,
                     -6.332993507385e-08,
                     9.836695046175e-01,
                     2.730937500000e+02,
                     -1.640898404405e+00,
                     -7.616745839466e-09,
                     2.367955777720e-10,
                     1.000000000000e+00,
                     2.111000000000e+03,
                     0.000000000000e+00,
                     2.000000000000e+00,
                     0.000000000000e+00,
                     -1.071020960808e-08,
                     1.600000000000e+01,
                     3.528180000000e+05,
                     4.000000000000e+00,
                     0,
                     0});
}

// C05 2020 06 25 04 00 00 BDT (BDS-2 GEO, 58.75 deg E).
Ephemeris c05() {
  return from_rinex(Sys::BDS, 5, {2020, 6, 25, 4, 0, 0},
                    {-5.169102223590e-04,
                     -6.711253774938e-11,
                     0.000000000000e+00,
                     1.000000000000e+00,
                     -4.440625000000e+01,
                     2.997624863108e-09,
                     4.686053643229e-01,
                     -1.421198248863e-06,
                     3.642421215773e-04,
                     1.791026443243e-05,
                     6.493332399368e+03,
                     3.600000000000e+05,
                     1.811422407627e-07,
                     -2.312528983669e+00,
                     7.264316082001e-08,
                     9.238020896651e-02,
                     -5.392343750000e+02,
                     -2.296624998507e+00,
                     -1.823647390805e-09,
                     6.021679398546e-10,
                     0.000000000000e+00,
                     7.550000000000e+02,
                     0,
                     2.000000000000e+00,
                     0.000000000000e+00,
                     1.000000000000e-10,
                     -9.300000000000e-09,
                     3.600276000000e+05,
                     0.000000000000e+00,
                     0,
                     0});
}

// C08 2020 06 25 04 00 00 BDT (BDS-2 IGSO).
Ephemeris c08() {
  return from_rinex(Sys::BDS, 8, {2020, 6, 25, 4, 0, 0},
                    {-3.328123129904e-04,
                     -2.412203770064e-11,
                     0.000000000000e+00,
                     1.000000000000e+00,
                     -3.151875000000e+02,
                     1.137547383415e-09,
                     -3.010606197432e+00,
                     -1.003826037049e-05,
                     4.526559961960e-03,
                     -9.072944521904e-06,
                     6.493777193069e+03,
                     3.600000000000e+05,
                     -6.742775440216e-07,
                     2.651504530378e+00,
                     4.717148840427e-07,
                     1.034960135158e+00,
                     5.508437500000e+02,
                     -2.750444730263e+00,
                     -2.572964317149e-09,
                     -2.421529437849e-10,
                     0.000000000000e+00,
                     7.550000000000e+02,
                     0,
                     2.000000000000e+00,
                     0.000000000000e+00,
                     1.100000000000e-08,
                     -1.000000000000e-09,
                     3.600180000000e+05,
                     0.000000000000e+00,
                     0,
                     0});
}

// C20 2020 06 25 00 00 00 BDT (BDS-3 MEO).
Ephemeris c20() {
  return from_rinex(Sys::BDS, 20, {2020, 6, 25, 0, 0, 0},
                    {-8.472220506519e-04,
                     5.744738018620e-12,
                     0.000000000000e+00,
                     1.000000000000e+00,
                     -6.696875000000e+01,
                     3.750870524527e-09,
                     2.812679551896e+00,
                     -3.255438059568e-06,
                     9.347028099000e-04,
                     1.147575676441e-05,
                     5.282629487991e+03,
                     3.456000000000e+05,
                     -1.583248376846e-08,
                     -2.332900030147e+00,
                     5.075708031654e-08,
                     9.637487487124e-01,
                     1.305937500000e+02,
                     -7.225925257591e-01,
                     -6.583845672171e-09,
                     2.896549224330e-10,
                     0.000000000000e+00,
                     7.550000000000e+02,
                     0,
                     2.000000000000e+00,
                     0.000000000000e+00,
                     2.310000000000e-08,
                     2.310000000000e-08,
                     3.456180000000e+05,
                     1.000000000000e+00,
                     0,
                     0});
}

GpsTime gpst(int y, int mo, int d, int h, int mi, double s) {
  return gps_from_civil(CivilTime{y, mo, d, h, mi, s});
}

struct RtkRef {
  GpsTime t;
  double x, y, z, dts_ns;
};

// |computed - RTKLIB|: RTKLIB prints the time rounded to 1 us (<= 2 mm of motion) and the
// position to 1 mm, hence 5 mm; the clock is printed to 1 ps.
void check_against_rtklib(const Ephemeris &eph, const RtkRef &ref) {
  SatState s;
  assert_true(sat_state(eph, ref.t, s));
  const double d = (s.position_m - Eigen::Vector3d(ref.x, ref.y, ref.z)).norm();
  if (d > 0.005) fail_msg("%s: %.4f m from RTKLIB", sat_name(eph.sat).c_str(), d);
  const double dc_ns = s.clock_s * 1e9 - ref.dts_ns;
  if (std::fabs(dc_ns) > 0.002)
    fail_msg("%s: clock %.4f ns from RTKLIB", sat_name(eph.sat).c_str(), dc_ns);
}

}  // namespace

static void test_kepler(void **) {
  for (double e : {0.0, 1e-4, 0.01, 0.1, 0.5, 0.9}) {
    for (double m = -7.0; m <= 7.0; m += 0.37) {
      const double ecc = kepler_eccentric_anomaly(m, e);
      assert_true(std::fabs(ecc - e * std::sin(ecc) - m) < 1e-12);
      if (e == 0.0) assert_true(ecc == m);
    }
  }
  // E - M has the sign of sin(M) and |E - M| <= e (E = M + e sin E).
  const double ecc = kepler_eccentric_anomaly(1.0, 0.02);
  assert_true(ecc > 1.0 && ecc - 1.0 <= 0.02);
  // From a nearby start (the clock's solution 1 ms earlier) the same root; a wild start
  // still converges for navigation eccentricities.
  for (double e : {1e-4, 0.01, 0.1})
    for (double m = -3.0; m <= 3.0; m += 0.29) {
      const double cold = kepler_eccentric_anomaly(m, e);
      for (double off : {1e-7, -1e-5, 0.3}) {
        const double warm = kepler_eccentric_anomaly(m, e, cold + off);
        assert_true(std::fabs(warm - cold) < 1e-13);
      }
    }
}

// spp's order: the clock at reception minus flight time, then the orbit a clock offset
// earlier, started from the clock's root and its sine and cosine (no trigonometry of its own).
// The state must be the cold start's: the same root to Kepler's tolerance, 1e-13 rad, which
// is 3 um along the orbit and a sub-ps clock.
static void test_carried_kepler_root(void **) {
  const Ephemeris e = g17();
  for (double tk = -7200; tk <= 7200; tk += 450) {
    const GpsTime t = e.toe + tk;
    KeplerRoot root;
    const double dts_s = sat_clock_s(e, t, &root);
    assert_true(std::isfinite(root.ecc_rad));
    assert_true(std::fabs(root.sin_e - std::sin(root.ecc_rad)) < 1e-15);
    assert_true(std::fabs(root.cos_e - std::cos(root.ecc_rad)) < 1e-15);
    SatState warm, cold;
    assert_true(sat_state(e, t - dts_s, warm, &root));
    assert_true(sat_state(e, t - dts_s, cold));
    assert_true((warm.position_m - cold.position_m).norm() < 3e-6);
    assert_true((warm.velocity_mps - cold.velocity_mps).norm() < 1e-9);
    assert_true(std::fabs(warm.clock_s - cold.clock_s) < 1e-15);
    assert_true(std::fabs(warm.clock_s - sat_clock_s(e, t - dts_s)) < 1e-15);
  }
  // The root's sine and cosine follow Newton's steps by rotation (series below 0.05 rad):
  // still those of the root, for eccentricities whose steps go through the series, straddle
  // its limit and leave it.
  for (double ecc : {0.0, 0.02, 0.049, 0.07, 0.3, 0.8}) {
    Ephemeris o = e;
    o.e = ecc;
    for (double tk = -7200; tk <= 7200; tk += 330) {
      KeplerRoot root;
      sat_clock_s(o, e.toe + tk, &root);
      if (!(std::fabs(root.sin_e - std::sin(root.ecc_rad)) < 1e-15 &&
            std::fabs(root.cos_e - std::cos(root.ecc_rad)) < 1e-15))
        fail_msg("e = %g: sin %.3g, cos %.3g off", ecc, root.sin_e - std::sin(root.ecc_rad),
                 root.cos_e - std::cos(root.ecc_rad));
    }
  }
  // A record with no orbit leaves no root to start from.
  Ephemeris bad = e;
  bad.sqrt_a_sqrtm = 0;
  KeplerRoot root{1.0, 0.5, 0.5};
  sat_clock_s(bad, e.toe, &root);
  assert_true(std::isnan(root.ecc_rad));
}

// The store keeps each record with its orbit terms (OrbitTerms: the semi-major axis, mean
// motion, sqrt(1 - e^2), the perigee's and i0's sine and cosine), and the solver evaluates the
// stored record through them; the inclination then moves from i0 by the sine/cosine
// addition. The state must be the plain record's to rounding, for GPS and for BeiDou GEO
// (C05), IGSO (C08) and MEO (C20), over the whole validity window. (The plain record's
// evaluation derives the same terms on the fly: this checks that the stored ones are the
// record's own, also after a healthy copy replaced an unhealthy one.)
static void test_stored_terms_same_state(void **) {
  for (const Ephemeris &e : {g17(), c05(), c08(), c20()}) {
    EphemerisStore store;
    // An unhealthy copy first (same toe and IODE, another perigee): the healthy copy that
    // replaces it must bring its own terms.
    Ephemeris sick = e;
    sick.health = 1;
    sick.omega_rad += 0.1;
    assert_null(store.add(sick));
    assert_null(store.add(e));
    const StoredEphemeris *kept = store.select(e.sat, e.toe);
    assert_non_null(kept);
    for (double tk = -7200; tk <= 7200; tk += 600) {
      const GpsTime t = e.toe + tk;
      SatState a, b;
      assert_true(sat_state(*kept, t, a));
      assert_true(sat_state(e, t, b));
      if (!((a.position_m - b.position_m).norm() < 1e-6))
        fail_msg("%s tk %.0f: %.3g m", sat_name(e.sat).c_str(), tk,
                 (a.position_m - b.position_m).norm());
      assert_true((a.velocity_mps - b.velocity_mps).norm() < 1e-9);
      assert_true(std::fabs(a.clock_s - b.clock_s) < 1e-17);
      assert_true(std::fabs(a.clock_drift_sps - b.clock_drift_sps) < 1e-20);
      assert_true(std::fabs(sat_clock_s(*kept, t) - sat_clock_s(e, t)) < 1e-17);
    }
  }
}

static void test_gps_against_rtklib_and_sp3(void **) {
  const Ephemeris e = g17();
  check_against_rtklib(e, {gpst(2020, 6, 25, 3, 14, 59.923993), 10975844.781, 20082800.943,
                           13938387.097, 285978.641});  // tk = -2700 s
  check_against_rtklib(e, {gpst(2020, 6, 25, 3, 59, 59.925187), 6058532.545, 17449233.450,
                           19525400.987, 286004.009});
  // Against the precise orbit (centre of mass; broadcast accuracy URA 2 m, block IIR-M
  // antenna offset near zero in the broadcast convention): within 3 m.
  SatState s;
  assert_true(sat_state(e, gpst(2020, 6, 25, 4, 0, 0), s));
  assert_true((s.position_m - Eigen::Vector3d(6058368.872, 17449160.901, 19525518.710)).norm() <
              3.0);
  assert_true(sat_state(e, gpst(2020, 6, 25, 3, 15, 0), s));
  assert_true((s.position_m - Eigen::Vector3d(10975735.501, 20082731.634, 13938577.957)).norm() <
              3.0);
}

static void test_bds_against_rtklib(void **) {
  // GEO, tk = +1786 s (record toe 04:00:00 BDT = 04:00:14 GPST).
  check_against_rtklib(c05(), {gpst(2020, 6, 25, 4, 29, 59.864955), 21861924.041, 36035144.402,
                               -497718.264, -517030.669});
  check_against_rtklib(c05(), {gpst(2020, 6, 25, 3, 44, 59.864881), 21863341.401, 36029432.105,
                               -682756.514, -516849.284});
  // IGSO.
  check_against_rtklib(c08(), {gpst(2020, 6, 25, 4, 29, 59.865351), -7250512.586, 35433196.301,
                               22039360.244, -332852.034});
  check_against_rtklib(c08(), {gpst(2020, 6, 25, 3, 44, 59.861868), -10582647.878, 37765871.290,
                               16002891.111, -332789.426});
  // BDS-3 MEO, across the BDT/GPST day boundary (toe 00:00:00 BDT).
  check_against_rtklib(c20(), {gpst(2020, 6, 24, 23, 59, 59.926979), 19547464.715, -879780.149,
                               19931239.208, -847222.843});
  check_against_rtklib(c20(), {gpst(2020, 6, 25, 0, 29, 59.926081), 22402973.712, 1576427.234,
                               16608147.979, -847211.981});
}

static void test_bds_geo_sanity(void **) {
  // A geostationary satellite: radius 42164 km, on the equator within its ~1.5 deg
  // inclination, at its slot 58.75 deg E, drifting far less than 0.1 deg over +-1 h. A wrong
  // sign of the Rx(-5 deg) tilt would put it ~10 deg off the equator; a wrong sign of the
  // Rz(We tk) term would make it drift 30 deg per hour.
  const Ephemeris e = c05();
  double lon0 = 0;
  for (double dt : {-3600.0, -1800.0, 0.0, 1800.0, 3600.0}) {
    SatState s;
    assert_true(sat_state(e, e.toe + dt, s));
    const double r = s.position_m.norm();
    assert_true(std::fabs(r - 42164.2e3) < 50e3);
    const double lat = std::asin(s.position_m.z() / r) / kDeg;
    const double lon = std::atan2(s.position_m.y(), s.position_m.x()) / kDeg;
    assert_true(std::fabs(lat) < 2.0);
    assert_true(std::fabs(lon - 58.75) < 0.5);
    if (dt == -3600.0) lon0 = lon;
    assert_true(std::fabs(lon - lon0) < 0.1);
    // Earth-fixed speed of a GEO: the daily north-south swing of its ~1.5 deg inclination
    // (r i We ~ 80 m/s), not the 3 km/s of its inertial motion.
    assert_true(s.velocity_mps.norm() < 100.0);
  }
}

static void test_velocity_matches_finite_difference(void **) {
  for (const Ephemeris &e : {g17(), c05(), c08(), c20()}) {
    for (double dt : {-2700.0, 0.0, 1800.0}) {
      const GpsTime t = e.toe + dt;
      SatState s, sm, sp;
      assert_true(sat_state(e, t, s));
      assert_true(sat_state(e, t + (-0.5), sm));
      assert_true(sat_state(e, t + 0.5, sp));
      const Eigen::Vector3d fd = sp.position_m - sm.position_m;  // over 1 s
      if ((s.velocity_mps - fd).norm() > 1e-3)
        fail_msg("%s dt=%.0f: velocity %.6f m/s off", sat_name(e.sat).c_str(), dt,
                 (s.velocity_mps - fd).norm());
      assert_true(std::fabs(s.clock_drift_sps - (sp.clock_s - sm.clock_s)) < 1e-15);
    }
  }
}

static void test_relativistic_term(void **) {
  // [GPS] 20.3.3.3.3.1: dtr = F e sqrt(A) sin(E), F < 0, which equals -2 r.v / c^2 for a
  // Keplerian orbit (r.v is frame-independent between ECEF and inertial). Checked on the
  // real G17 (e = 0.013, amplitude 30 ns) against r.v from the computed state; the harmonic
  // corrections make the two differ by < 0.1 ns.
  const Ephemeris e = g17();
  for (double dt : {-5400.0, -1800.0, 0.0, 2000.0, 6000.0}) {
    const GpsTime t = e.toe + dt;
    SatState s;
    assert_true(sat_state(e, t, s));
    const double poly = e.af0_s + e.af1_sps * (t - e.toc) + e.af2_sps2 * std::pow(t - e.toc, 2);
    const double rel = s.clock_s - poly;
    const double rv =
        -2.0 * s.position_m.dot(s.velocity_mps) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
    assert_true(std::fabs(rel - rv) < 0.1e-9);
    assert_true(std::fabs(rel) < 31e-9);
    // Moving away from the Earth (r.v > 0, after perigee) the correction is negative.
    if (s.position_m.dot(s.velocity_mps) > 0) assert_true(rel < 0);
  }
  // A circular orbit has no periodic relativistic term.
  Ephemeris c = g17();
  c.e = 0;
  SatState s;
  assert_true(sat_state(c, c.toe + 1000.0, s));
  assert_true(std::fabs(s.clock_s - (c.af0_s + c.af1_sps * (c.toe + 1000.0 - c.toc))) < 1e-18);
}

static void test_clock_consistency_and_no_tgd(void **) {
  for (Ephemeris e : {g17(), c05(), c20()}) {
    const GpsTime t = e.toe + 1234.5;
    SatState s;
    assert_true(sat_state(e, t, s));
    assert_true(std::fabs(sat_clock_s(e, t) - s.clock_s) < 1e-18);
    // Group delays are the caller's business: sat_state ignores them.
    e.tgd_s = {1e-6, -1e-6};
    SatState s2;
    assert_true(sat_state(e, t, s2));
    assert_true(s2.clock_s == s.clock_s);
  }
}

static void test_variance_and_bad_records(void **) {
  // The RINEX "SV accuracy" is the URA index converted to metres; the variance uses the
  // upper bound of that index bin (IS-GPS-200 20.3.3.3.1.3): 2.0 or 2.4 m -> 2.4 m.
  Ephemeris e = g17();
  SatState s;
  for (double ura : {2.0, 2.4}) {
    e.ura_m = ura;
    assert_true(sat_state(e, e.toe, s));
    assert_near(s.variance_m2, 2.4 * 2.4, 1e-12);
  }
  e.ura_m = 2.8;
  assert_true(sat_state(e, e.toe, s));
  assert_near(s.variance_m2, 3.4 * 3.4, 1e-12);
  // Zero: index 0 written as 0.0 by some merged files.
  e.ura_m = 0.0;
  assert_true(sat_state(e, e.toe, s));
  assert_near(s.variance_m2, 2.4 * 2.4, 1e-12);
  // Unknown or beyond the table: "no accuracy prediction".
  for (double ura : {kNaN, 1e5}) {
    e.ura_m = ura;
    assert_true(sat_state(e, e.toe, s));
    assert_true(s.variance_m2 >= 6144.0 * 6144.0);
  }
  e.sqrt_a_sqrtm = 0;
  assert_false(sat_state(e, e.toe, s));
}

static void test_group_delay(void **) {
  Ephemeris g = g17();  // TGD = -1.071020960808e-08
  const double tgd = g.tgd_s[0], gamma = (77.0 / 60.0) * (77.0 / 60.0);
  for (const char *c : {"C1C", "C1", "P1", "C1P", "C1W", "C1X", "C1S", "C1L", "C1Y", "C1M"})
    assert_true(group_delay_s(g, c) == tgd);
  for (const char *c : {"C2", "P2", "C2C", "C2D", "C2S", "C2L", "C2X", "C2P", "C2W", "C2Y"})
    assert_true(std::fabs(group_delay_s(g, c) - gamma * tgd) < 1e-20);
  for (const char *c : {"C5Q", "C5X", "C5I", "L1C", "D1C", "S1C", "", "C"})
    assert_true(group_delay_s(g, c) == 0.0);
  assert_true(group_delay_s(g, nullptr) == 0.0);

  Ephemeris b = c08();  // TGD1 = 1.1e-8, TGD2 = -1.0e-9
  for (const char *c : {"C2I", "C2Q", "C2X", "C1I", "C1Q", "C1X"})
    assert_true(group_delay_s(b, c) == b.tgd_s[0]);
  for (const char *c : {"C7I", "C7Q", "C7X"}) assert_true(group_delay_s(b, c) == b.tgd_s[1]);
  for (const char *c :
       {"C6I", "C6Q", "C6X", "C1D", "C1P", "C5P", "C5X", "C7D", "C7Z", "C8X", "L2I", "C2", "P2"})
    assert_true(group_delay_s(b, c) == 0.0);
}

namespace {

Ephemeris synthetic(Sys sys, int prn, const GpsTime &toe, int iode, int health = 0) {
  Ephemeris e = sys == Sys::GPS ? g17() : c20();
  e.sat = SatId{sys, prn};
  e.toe = e.toc = toe;
  e.toe_sow_s = toe.tow_s;
  e.iode = iode;
  e.health = health;
  e.ttr = toe + (-7200.0);
  return e;
}

}  // namespace

static void test_store_selection(void **) {
  const GpsTime t0{2111, 345600};
  EphemerisStore st;
  const SatId g{Sys::GPS, 3};
  assert_null(st.select(g, t0));
  st.add(synthetic(Sys::GPS, 3, t0 + 7200.0, 2));
  st.add(synthetic(Sys::GPS, 3, t0, 1));  // out of order on purpose
  st.add(synthetic(Sys::GPS, 3, t0 + 14400.0, 3, /*health=*/1));
  st.add(synthetic(Sys::GPS, 3, t0 + 21600.0, 4));
  assert_int_equal(st.size(), 4);

  // Closest toe.
  assert_int_equal(st.select(g, t0 + 3000.0)->iode, 1);
  assert_int_equal(st.select(g, t0 + 4000.0)->iode, 2);
  // The unhealthy 4 h record is the closest at 14000 s and 15500 s: skipped for the nearest
  // healthy one still within its validity.
  assert_int_equal(st.select(g, t0 + 14000.0)->iode, 2);
  assert_int_equal(st.select(g, t0 + 15500.0)->iode, 4);
  // Validity: +-2 h (4 h fit) plus 60 s.
  assert_non_null(st.select(g, t0 + (-7200.0 - 59.0)));
  assert_null(st.select(g, t0 + (-7200.0 - 61.0)));
  assert_non_null(st.select(g, t0 + 21600.0 + 7259.0));
  assert_null(st.select(g, t0 + 21600.0 + 7261.0));
  // Other satellite: nothing.
  assert_null(st.select(SatId{Sys::GPS, 4}, t0));
  assert_null(st.select(SatId{Sys::BDS, 3}, t0));
}

static void test_store_fit_interval(void **) {
  const GpsTime t0{2111, 345600};
  EphemerisStore st;
  Ephemeris e = synthetic(Sys::GPS, 5, t0, 1);
  e.fit_interval_h = 6;
  st.add(e);
  e = synthetic(Sys::GPS, 6, t0, 1);
  e.fit_interval_h = 0;  // "not known" -> 4 h
  st.add(e);
  e = synthetic(Sys::GPS, 7, t0, 1);
  e.fit_interval_h = kNaN;
  st.add(e);
  assert_non_null(st.select(SatId{Sys::GPS, 5}, t0 + 10800.0 + 59.0));
  assert_null(st.select(SatId{Sys::GPS, 5}, t0 + 10800.0 + 61.0));
  for (int prn : {6, 7}) {
    assert_non_null(st.select(SatId{Sys::GPS, prn}, t0 + 7200.0 + 59.0));
    assert_null(st.select(SatId{Sys::GPS, prn}, t0 + 7200.0 + 61.0));
  }
}

static void test_store_bds(void **) {
  const GpsTime t0 = gps_from_bdt(755, 345600);
  EphemerisStore st;
  const SatId c{Sys::BDS, 20};
  for (int h = 0; h < 4; ++h) st.add(synthetic(Sys::BDS, 20, t0 + h * 3600.0, h));
  assert_int_equal(st.select(c, t0 + 1700.0)->iode, 0);
  assert_int_equal(st.select(c, t0 + 1900.0)->iode, 1);
  assert_int_equal(st.select(c, t0 + 3 * 3600.0 + 7200.0)->iode, 3);
  assert_null(st.select(c, t0 + 3 * 3600.0 + 7201.0));
  assert_null(st.select(c, t0 + (-7201.0)));
}

static void test_store_week_rollover(void **) {
  EphemerisStore st;
  const SatId g{Sys::GPS, 9};
  st.add(synthetic(Sys::GPS, 9, GpsTime{2111, 597600}, 1));  // Sat 22:00 of week 2111
  st.add(synthetic(Sys::GPS, 9, GpsTime{2112, 0}, 2));       // Sun 00:00 of week 2112
  assert_int_equal(st.select(g, GpsTime{2111, 601000})->iode, 1);
  assert_int_equal(st.select(g, GpsTime{2111, 604700})->iode, 2);  // 100 s before toe
  assert_int_equal(st.select(g, GpsTime{2112, 5000})->iode, 2);
  assert_null(st.select(g, GpsTime{2112, 7300}));
  // Evaluating across the rollover: tk is the GPST difference, continuous in position.
  const Ephemeris *e = st.select(g, GpsTime{2111, 604799.5});
  SatState a, b, mid;
  assert_true(sat_state(*e, GpsTime{2111, 604799.5}, a));
  assert_true(sat_state(*e, GpsTime{2112, 0.5}, b));
  assert_true(sat_state(*e, GpsTime{2112, 0.0}, mid));
  assert_true((b.position_m - a.position_m - mid.velocity_mps).norm() < 1e-3);
}

static void test_store_ties_and_dedupe(void **) {
  const GpsTime t0{2111, 345600};
  const SatId g{Sys::GPS, 11};
  EphemerisStore st;
  Ephemeris a = synthetic(Sys::GPS, 11, t0, 10);
  Ephemeris b = synthetic(Sys::GPS, 11, t0, 11);  // same toe, new upload
  a.ttr = t0 + (-7200.0);
  b.ttr = t0 + (-3600.0);
  st.add(a);
  st.add(b);
  st.add(a);  // duplicate (merged files)
  assert_int_equal(st.size(), 2);
  // Both sent by t: the later transmission wins.
  assert_int_equal(st.select(g, t0 + (-1800.0))->iode, 11);
  // At t the newer one had not been sent yet: the one already transmitted wins.
  assert_int_equal(st.select(g, t0 + (-5000.0))->iode, 10);

  // Unknown ttr ranks after a known past one but before a future one.
  EphemerisStore st2;
  Ephemeris u = synthetic(Sys::GPS, 11, t0, 20);
  u.ttr.tow_s = kNaN;
  Ephemeris f = synthetic(Sys::GPS, 11, t0, 21);
  f.ttr = t0 + 100.0;
  st2.add(f);
  st2.add(u);
  assert_int_equal(st2.select(g, t0)->iode, 20);

  // Exactly midway between two toes: the record transmitted most recently.
  EphemerisStore st3;
  Ephemeris p = synthetic(Sys::GPS, 11, t0, 30);
  Ephemeris q = synthetic(Sys::GPS, 11, t0 + 7200.0, 31);
  p.ttr = t0 + (-7200.0);
  q.ttr = t0;
  st3.add(q);
  st3.add(p);
  assert_int_equal(st3.select(g, t0 + 3600.0)->iode, 31);

  // A duplicate keeps the earliest known transmission time; a healthy copy replaces an
  // unhealthy one.
  EphemerisStore st4;
  Ephemeris h1 = synthetic(Sys::GPS, 11, t0, 40, /*health=*/1);
  h1.ttr = t0 + (-5000.0);
  Ephemeris h0 = synthetic(Sys::GPS, 11, t0, 40, 0);
  h0.ttr = t0 + (-3000.0);
  st4.add(h1);
  st4.add(h0);
  assert_int_equal(st4.size(), 1);
  const Ephemeris *sel = st4.select(g, t0);
  assert_non_null(sel);
  assert_true(sel->ttr == t0 + (-5000.0));
}

static void test_store_speed(void **) {
  // A day of 30 s epochs for 60 satellites with hourly records: must stay far below the
  // cost of the rest of the epoch processing.
  EphemerisStore st;
  const GpsTime t0{2111, 345600};
  for (int prn = 1; prn <= 60; ++prn)
    for (int h = 0; h <= 24; ++h) st.add(synthetic(Sys::BDS, prn, t0 + h * 3600.0, h));
  long found = 0;
  for (int k = 0; k < 2880; ++k)
    for (int prn = 1; prn <= 60; ++prn)
      found += st.select(SatId{Sys::BDS, prn}, t0 + k * 30.0) != nullptr;
  assert_int_equal(found, 2880L * 60);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_kepler),
      cmocka_unit_test(test_carried_kepler_root),
      cmocka_unit_test(test_stored_terms_same_state),
      cmocka_unit_test(test_gps_against_rtklib_and_sp3),
      cmocka_unit_test(test_bds_against_rtklib),
      cmocka_unit_test(test_bds_geo_sanity),
      cmocka_unit_test(test_velocity_matches_finite_difference),
      cmocka_unit_test(test_relativistic_term),
      cmocka_unit_test(test_clock_consistency_and_no_tgd),
      cmocka_unit_test(test_variance_and_bad_records),
      cmocka_unit_test(test_group_delay),
      cmocka_unit_test(test_store_selection),
      cmocka_unit_test(test_store_fit_interval),
      cmocka_unit_test(test_store_bds),
      cmocka_unit_test(test_store_week_rollover),
      cmocka_unit_test(test_store_ties_and_dedupe),
      cmocka_unit_test(test_store_speed),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
