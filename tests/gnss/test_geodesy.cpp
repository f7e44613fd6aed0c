// The ENU frame: the rotation the solver takes once per position (GeographicLib's Reverse
// with its rotation matrix) against the formula it replaced (Forward at the geodetic point),
// and no heap allocation on the per-satellite path.
#include <GeographicLib/Geocentric.hpp>
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "cmocka_wrap.hpp"
#include "gnss/constants.hpp"
#include "gnss/geodesy.hpp"

using namespace apvt;

// Every allocation of this program is counted: the test reads the count around the calls.
static std::atomic<long> g_allocations{0};

void *operator new(std::size_t n) {
  ++g_allocations;
  if (void *p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// Out of line: GCC 12 pairs an inlined free() with the replaced operator new and warns
// (-Wmismatched-new-delete), though the two are this file's own matched pair.
[[gnu::noinline]] static void release(void *p) noexcept { std::free(p); }
void operator delete(void *p) noexcept { release(p); }
void operator delete(void *p, std::size_t) noexcept { release(p); }

// The rotation as enu_rotation computed it before: Forward at the geodetic point, its
// ENU -> ECEF matrix (row-major, columns east, north, up) transposed.
static Eigen::Matrix3d old_rotation(const Geodetic &g) {
  std::vector<double> m(9);
  double x, y, z;
  GeographicLib::Geocentric::WGS84().Forward(g.lat_rad / kDegToRad, g.lon_rad / kDegToRad,
                                             g.height_m, x, y, z, m);
  Eigen::Matrix3d enu_to_ecef;
  enu_to_ecef << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return enu_to_ecef.transpose();
}

static const Eigen::Vector3d kPoints[] = {
    {1112189.9031, -4842955.0319, 3985352.2376},  // USNO
    {6378137.0, 0.0, 0.0},                        // equator, Greenwich
    {-2148744.0, 4426641.0, 4044655.0},           // mid latitude, east
    {0.0, 1000.0, 6356752.3},                     // near the north pole
    {-4.0e6, -3.0e6, -3.5e6},                     // southern hemisphere
    {1.5e7, 2.0e7, 1.0e7},                        // a satellite's altitude
};

static void test_frame_equals_old_formula(void **) {
  for (const Eigen::Vector3d &p : kPoints) {
    const EnuFrame f = enu_frame(p);
    const Geodetic g = geodetic_from_ecef(p);
    assert_near(f.geo.lat_rad, g.lat_rad, 0);
    assert_near(f.geo.lon_rad, g.lon_rad, 0);
    assert_near(f.geo.height_m, g.height_m, 0);
    const Eigen::Matrix3d old = old_rotation(g);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        assert_near(f.rotation(r, c), old(r, c), 1e-12);
        assert_near(enu_rotation(g)(r, c), old(r, c), 1e-12);
      }
    // Azimuth and elevation from the frame equal those from the geodetic point.
    const Eigen::Vector3d los(0.3, -0.5, 0.8);
    double az0, el0, az1, el1;
    azimuth_elevation(g, los, az0, el0);
    azimuth_elevation(f, los, az1, el1);
    assert_near(az1, az0, 1e-12);
    assert_near(el1, el0, 1e-12);
  }
}

// The look angles' sines and cosines (from the line of sight's ENU components) are those of
// the angles azimuth_elevation gives, in every quadrant, at the zenith and below the horizon.
static void test_look_angles_match_angles(void **) {
  const EnuFrame f = enu_frame(kPoints[0]);
  const Eigen::Vector3d e = f.rotation.row(0), n = f.rotation.row(1), u = f.rotation.row(2);
  for (double az_deg = -170; az_deg < 360; az_deg += 37)
    for (double el_deg : {-10.0, 0.0, 5.0, 45.0, 89.9, 90.0}) {
      const double az = az_deg * M_PI / 180, el = el_deg * M_PI / 180;
      const Eigen::Vector3d los =
          2.5e7 * (std::cos(el) * (std::sin(az) * e + std::cos(az) * n) + std::sin(el) * u);
      double az0, el0;
      azimuth_elevation(f, los, az0, el0);
      const LookAngles a = look_angles(f, los);
      assert_true(a.az_rad == az0 && a.el_rad == el0);
      assert_near(a.sin_el, std::sin(el0), 1e-15);
      assert_near(a.sin_az, std::sin(az0), 1e-9);
      assert_near(a.cos_az, std::cos(az0), 1e-9);
      const LookAngles b = look_angles(az0, el0);
      assert_true(b.sin_az == std::sin(az0) && b.cos_az == std::cos(az0) &&
                  b.sin_el == std::sin(el0));
    }
  // Exactly at the zenith (no horizontal component at all) the azimuth is atan2(0, 0) = 0.
  const LookAngles z = look_angles(EnuFrame{}, Eigen::Vector3d(0, 0, 3));
  assert_true(z.az_rad == 0 && z.sin_az == 0 && z.cos_az == 1 && z.sin_el == 1);
}

static void test_no_allocation_per_call(void **) {
  const Eigen::Vector3d p = kPoints[0];
  const Geodetic g = geodetic_from_ecef(p);
  double az, el;
  // First calls may set up per-thread buffers; after that, none may allocate.
  enu_frame(p);
  enu_rotation(g);
  azimuth_elevation(g, Eigen::Vector3d(0, 0, 1), az, el);
  const long before = g_allocations.load();
  double sum = 0;
  for (int i = 0; i < 1000; ++i) {
    const EnuFrame f = enu_frame(p + Eigen::Vector3d(i, 0, 0));
    azimuth_elevation(f, Eigen::Vector3d(0.1 * i, 1, 1), az, el);
    sum += el + enu_rotation(f.geo)(2, 2);
    azimuth_elevation(g, Eigen::Vector3d(1, 0.1 * i, 1), az, el);
    sum += el;
  }
  assert_true(std::isfinite(sum));
  assert_int_equal(g_allocations.load() - before, 0);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_frame_equals_old_formula),
      cmocka_unit_test(test_look_angles_match_angles),
      cmocka_unit_test(test_no_allocation_per_call),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
