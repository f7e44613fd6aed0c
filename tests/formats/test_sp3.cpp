// SP3 reader and interpolator on hand-made fixtures (tests/data/sp3, invented values whose
// generating formulas are repeated here).
#include <unistd.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "formats/sp3.hpp"
// cmocka last: its macros clash with standard headers included after it.
#include "cmocka_wrap.hpp"

using namespace apvt;

namespace {

constexpr double kWe = 7.2921151467e-5;
// Not a global GpsTime: gps_from_civil depends on a dynamically initialised constant of
// gnss_time.cpp, and the initialisation order across files is unspecified.
GpsTime first_epoch() {
  return gps_from_civil(CivilTime{2020, 6, 25, 0, 0, 0});
}

const SatId kG01{Sys::GPS, 1}, kC20{Sys::BDS, 20}, kE05{Sys::GAL, 5};

std::string fixture(const char *name) {
  return apvt_test_path("APVT_FIXTURES", std::string("sp3/") + name);
}

/// The fixture's G01 (and, shifted by 5000 s, E05): circular orbit, r 26560 km, i 55 deg,
/// node 30 deg, u = 10 deg + n t, rotated to ECEF by Rz(We t).
Eigen::Vector3d circular(double t) {
  const double r = 26560e3, n = std::sqrt(3.986005e14 / (r * r * r));
  const double i = 55 * M_PI / 180, o = 30 * M_PI / 180, u = 10 * M_PI / 180 + n * t;
  const double x = r * std::cos(u), y = r * std::sin(u);
  const Eigen::Vector3d p(x * std::cos(o) - y * std::cos(i) * std::sin(o),
                          x * std::sin(o) + y * std::cos(i) * std::cos(o), y * std::sin(i));
  const double th = kWe * t;
  return Eigen::Vector3d(p.x() * std::cos(th) + p.y() * std::sin(th),
                         -p.x() * std::sin(th) + p.y() * std::cos(th), p.z());
}

Eigen::Vector3d circular_velocity(double t) {
  const double h = 0.01;
  return (circular(t + h) - circular(t - h)) / (2 * h);
}

/// The fixture's C20: a cubic in hours, which a degree-9 interpolation must reproduce.
Eigen::Vector3d cubic(double t) {
  const double s = t / 3600.0;
  return Eigen::Vector3d(12000e3 + 1500e3 * s - 80e3 * s * s + 2e3 * s * s * s,
                         -15000e3 + 900e3 * s + 40e3 * s * s,
                         21000e3 - 700e3 * s + 10e3 * s * s - 1e3 * s * s * s);
}

Eigen::Vector3d cubic_velocity(double t) {
  const double s = t / 3600.0;
  return Eigen::Vector3d(1500e3 - 160e3 * s + 6e3 * s * s, 900e3 + 80e3 * s,
                         -700e3 + 20e3 * s - 3e3 * s * s) /
         3600.0;
}

bool has_diag(const Diagnostics &d, long line, const char *text) {
  for (const Diagnostic &e : d.entries)
    if ((line < 0 || e.line == line) && e.message.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

static void test_parse(void **) {
  Sp3 sp3;
  Diagnostics diag;
  assert_true(sp3.read(fixture("synthetic_d.sp3"), diag));
  assert_int_equal(sp3.version(), 'd');
  assert_string_equal(sp3.time_system().c_str(), "GPS");
  assert_int_equal(sp3.satellites().size(), 3);
  const std::vector<GpsTime> ep = sp3.epochs();
  assert_int_equal(ep.size(), 14);
  assert_true(ep.front() == first_epoch());
  assert_near(ep.back() - first_epoch(), 13 * 900.0, 1e-9);
  assert_int_equal(sp3.sample_count(kG01), 14);
  assert_int_equal(sp3.sample_count(kC20), 14);
  assert_int_equal(sp3.sample_count(kE05), 13);  // 0.000000 position = absent
  // The one malformed record (unknown system letter) is reported with its line, skipped.
  assert_true(has_diag(diag, 40, "bad SP3 position record"));
  assert_int_equal(diag.skipped_records, 1);
  assert_int_equal(diag.entries.size(), 1);
  // At the nodes: the file values (km with 6 decimals -> m), clock us -> s.
  Sp3State s;
  assert_true(sp3.interpolate(kG01, first_epoch(), s));
  assert_near(s.position_m.x(), 21329493.530, 1e-6);
  assert_near(s.position_m.y(), 15369221.347, 1e-6);
  assert_near(s.position_m.z(), 3778007.538, 1e-6);
  assert_near(s.clock_s, 100e-6, 1e-15);
}

static void test_interpolation_exact(void **) {
  Sp3 sp3;
  Diagnostics diag;
  assert_true(sp3.read(fixture("synthetic_d.sp3"), diag));
  // Where the 10-point window is centred (t from node 4 to node 9 of 0..13) and in the
  // edge intervals, where it cannot be and the polynomial error grows.
  double worst_p[2] = {0, 0}, worst_v[2] = {0, 0}, worst_pc = 0, worst_vc = 0;
  for (double t = 0; t <= 13 * 900.0; t += 37.0) {
    Sp3State s;
    assert_true(sp3.interpolate(kG01, first_epoch() + t, s));
    const int edge = (t < 4 * 900.0 || t > 9 * 900.0) ? 1 : 0;
    worst_p[edge] = std::max(worst_p[edge], (s.position_m - circular(t)).norm());
    worst_v[edge] = std::max(worst_v[edge], (s.velocity_mps - circular_velocity(t)).norm());
    // Linear clock 100 us + 1e-9 s/s: exact.
    assert_near(s.clock_s, 100e-6 + 1e-9 * t, 1e-15);
    assert_true(sp3.interpolate(kC20, first_epoch() + t, s));
    worst_pc = std::max(worst_pc, (s.position_m - cubic(t)).norm());
    worst_vc = std::max(worst_vc, (s.velocity_mps - cubic_velocity(t)).norm());
  }
  // The file rounds to 0.5 mm. For the circular orbit (ECEF frequencies up to n + We) the
  // degree-9 polynomial adds < 1 mm with a centred window and ~1 cm in the first and last
  // sample intervals (measured 9.3 mm); a cubic is reproduced exactly.
  if (worst_p[0] > 2e-3) fail_msg("circular, centred: %.4f m", worst_p[0]);
  if (worst_p[1] > 2e-2) fail_msg("circular, edges: %.4f m", worst_p[1]);
  if (worst_v[0] > 1e-5) fail_msg("circular velocity, centred: %.7f m/s", worst_v[0]);
  if (worst_v[1] > 3e-4) fail_msg("circular velocity, edges: %.7f m/s", worst_v[1]);
  if (worst_pc > 1e-3) fail_msg("cubic: %.4f m", worst_pc);
  if (worst_vc > 1e-5) fail_msg("cubic velocity: %.7f m/s", worst_vc);
  printf("circular: centred %.4f m %.2e m/s, edges %.4f m %.2e m/s\n", worst_p[0], worst_v[0],
         worst_p[1], worst_v[1]);
}

static void test_no_extrapolation_and_gaps(void **) {
  Sp3 sp3;
  Diagnostics diag;
  assert_true(sp3.read(fixture("synthetic_d.sp3"), diag));
  Sp3State s;
  assert_true(sp3.interpolate(kG01, first_epoch(), s));
  assert_true(sp3.interpolate(kG01, first_epoch() + 13 * 900.0, s));
  assert_false(sp3.interpolate(kG01, first_epoch() + (-1.0), s));
  assert_false(sp3.interpolate(kG01, first_epoch() + (13 * 900.0 + 1.0), s));
  assert_false(sp3.interpolate(SatId{Sys::GPS, 2}, first_epoch() + 900.0, s));
  // E05 lacks epoch 8: no interpolation across the 30 min gap...
  assert_false(sp3.interpolate(kE05, first_epoch() + 7.5 * 900.0, s));
  assert_false(sp3.interpolate(kE05, first_epoch() + 8 * 900.0, s));
  // ...but a window that merely contains it still interpolates the orbit.
  for (double t : {2.5 * 900.0, 11.5 * 900.0}) {
    assert_true(sp3.interpolate(kE05, first_epoch() + t, s));
    assert_true((s.position_m - circular(t + 5000.0)).norm() < 2e-3);
  }
  // C20: clock flagged bad at epoch 6 -> NaN next to it, valid elsewhere.
  assert_true(sp3.interpolate(kC20, first_epoch() + 6 * 900.0, s));
  assert_true(std::isnan(s.clock_s));
  assert_true(sp3.interpolate(kC20, first_epoch() + 5.5 * 900.0, s));
  assert_true(std::isnan(s.clock_s));
  assert_true(sp3.interpolate(kC20, first_epoch() + 5 * 900.0, s));
  assert_near(s.clock_s, (-200.0 - 0.0005 * 5 * 900) * 1e-6, 1e-15);
  assert_true(sp3.interpolate(kC20, first_epoch() + 7.5 * 900.0, s));
  assert_near(s.clock_s, (-200.0 - 0.0005 * 7.5 * 900) * 1e-6, 1e-15);
}

static void test_time_systems(void **) {
  // SP3-c in BDT: epochs are BDT, 14 s behind GPST.
  Sp3 bdt;
  Diagnostics diag;
  assert_true(bdt.read(fixture("synthetic_c_bdt.sp3"), diag));
  assert_int_equal(bdt.version(), 'c');
  assert_string_equal(bdt.time_system().c_str(), "BDT");
  assert_true(bdt.epochs().front() == first_epoch() + 14.0);
  Sp3State s;
  assert_true(bdt.interpolate(kG01, first_epoch() + (14.0 + 1000.0), s));
  assert_true((s.position_m - circular(1000.0)).norm() < 2e-3);
  // UTC would need the leap seconds: refused with a message.
  Sp3 utc;
  Diagnostics d2;
  assert_false(utc.read(fixture("synthetic_utc.sp3"), d2));
  assert_true(has_diag(d2, 13, "time system 'UTC' not supported"));
}

static void test_gzip_and_bad_files(void **) {
  std::ifstream in(fixture("synthetic_d.sp3"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  assert_true(text.size() > 1000);
  char tmpl[] = "/tmp/apvt_sp3_XXXXXX";
  const int fd = mkstemp(tmpl);
  assert_true(fd >= 0);
  gzFile gz = gzdopen(fd, "wb");
  assert_int_equal(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())),
                   static_cast<int>(text.size()));
  gzclose(gz);
  Sp3 sp3;
  Diagnostics diag;
  assert_true(sp3.read(tmpl, diag));
  assert_int_equal(sp3.sample_count(kG01), 14);
  assert_true(has_diag(diag, 40, "bad SP3 position record"));
  // Reading the same data again merges without duplicating epochs.
  assert_true(sp3.read(fixture("synthetic_d.sp3"), diag));
  assert_int_equal(sp3.sample_count(kG01), 14);
  std::remove(tmpl);

  Sp3 none;
  Diagnostics d2;
  assert_false(none.read(fixture("does_not_exist.sp3"), d2));
  assert_true(has_diag(d2, -1, "cannot open"));
  char tmpl2[] = "/tmp/apvt_sp3_XXXXXX";
  const int fd2 = mkstemp(tmpl2);
  assert_true(fd2 >= 0);
  const char junk[] = "     3.05           NAVIGATION DATA     M                   RINEX VERSION\n";
  assert_true(write(fd2, junk, sizeof junk - 1) == static_cast<ssize_t>(sizeof junk - 1));
  close(fd2);
  assert_false(none.read(tmpl2, d2));
  assert_true(has_diag(d2, 1, "not an SP3 file"));
  std::remove(tmpl2);
}

// Found by fuzz_sp3: an epoch line's year was not bounded, and year 99999999 overflowed the
// week number (an int) in gps_from_civil. Such a line is a bad epoch, skipped with its records.
static void test_epoch_year_out_of_range(void **) {
  const std::string head =
      "#dP2020  6 25  0  0  0.00000000       2 ORBIT IGS14 HLM  APVT\n"
      "%c G  cc GPS ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n";
  const std::string good = "*  2020  6 25  0  0  0.00000000\n"
                           "PG01  17099.963253  14722.565850  14009.672071    103.600000\n";
  for (const char *year : {"99999999", "1979", "2200"}) {
    apvt::Sp3 sp3;
    apvt::Diagnostics diag;
    apvt::LineReader in;
    in.open_text("year.sp3", head + good + "*  " + year +
                                 "  6 25  0 15  0.00000000\n"
                                 "PG01  17099.963253  14722.565850  14009.672071    103.600000\n"
                                 "EOF\n");
    assert_true(sp3.read(in, diag));
    // The bad epoch and its position record: two records skipped, one epoch kept.
    assert_int_equal(diag.skipped_records, 2);
    assert_int_equal(sp3.epochs().size(), 1);
    assert_int_equal(sp3.epochs().front().week, 2111);
  }
}

static void test_add_out_of_order(void **) {
  Sp3 sp3;
  for (int k : {5, 1, 9, 0, 3, 2, 8, 7, 4, 6, 11, 10, 3})  // 3 twice: ignored
    sp3.add(kG01, first_epoch() + k * 900.0, circular(k * 900.0), 1e-6 * k);
  assert_int_equal(sp3.sample_count(kG01), 12);
  Sp3State s;
  assert_true(sp3.interpolate(kG01, first_epoch() + 4444.0, s));
  assert_true((s.position_m - circular(4444.0)).norm() < 1e-4);
  assert_near(s.clock_s, 1e-6 * 4444.0 / 900.0, 1e-15);
  // Fewer samples than the polynomial needs: refused.
  Sp3 few;
  for (int k = 0; k < Sp3::kLagrangePoints - 1; ++k)
    few.add(kG01, first_epoch() + k * 900.0, circular(k * 900.0), 0);
  assert_false(few.interpolate(kG01, first_epoch() + 1000.0, s));
}


int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_parse),
      cmocka_unit_test(test_interpolation_exact),
      cmocka_unit_test(test_no_extrapolation_and_gaps),
      cmocka_unit_test(test_time_systems),
      cmocka_unit_test(test_gzip_and_bad_files),
      cmocka_unit_test(test_add_out_of_order),
      cmocka_unit_test(test_epoch_year_out_of_range),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
