// Propagation models against hand-worked values and published constants.
#include <cmath>

#include "cmocka_wrap.hpp"
#include "gnss/corrections.hpp"
#include "solver/spp.hpp"

using namespace apvt;

static const double kC = 299792458.0;

static void test_klobuchar_night_floor(void **) {
  // Night side (x beyond +-1.57): delay = F * 5 ns. At zenith E = 0.5 semicircle, so
  // F = 1 + 16 (0.53 - 0.5)^3 = 1.000432.
  KlobucharParams p;
  p.alpha = {1e-8, 0, 0, 0};
  p.beta = {72000, 0, 0, 0};
  p.valid = true;
  const Geodetic g{0.0, 0.0, 0.0};
  const double d = klobuchar_gps_m(p, g, 0.0, M_PI / 2, 0.0);  // local midnight at lon 0
  assert_near(d, kC * 5e-9 * 1.000432, 1e-6);
}

static void test_klobuchar_afternoon_peak(void **) {
  // Local 14:00 at the pierce point (tow 50400 s at lon 0): x = 0, delay = F (5 ns + A).
  KlobucharParams p;
  p.alpha = {2e-8, 0, 0, 0};
  p.beta = {100000, 0, 0, 0};
  p.valid = true;
  const double d = klobuchar_gps_m(p, Geodetic{0.0, 0.0, 0.0}, 0.0, M_PI / 2, 50400.0);
  assert_near(d, kC * 1.000432 * (5e-9 + 2e-8), 1e-6);
  // Lower elevation: obliquity grows (E = 0.1 semicircle: F = 1 + 16*0.43^3 = 2.272112),
  // night floor only, so the ratio is exactly F.
  const double low = klobuchar_gps_m(p, Geodetic{0.0, 0.0, 0.0}, 0.0, 0.1 * M_PI, 0.0);
  assert_near(low / (kC * 5e-9), 2.272112, 1e-6);
  KlobucharParams none;
  assert_near(klobuchar_gps_m(none, Geodetic{}, 0, 1.0, 0), 0.0, 0.0);
}

static void test_klobuchar_bds_floor(void **) {
  // BDS: night value 5 ns in the zenith direction, slant factor 1 at zenith.
  KlobucharParams p;
  p.alpha = {0, 0, 0, 0};
  p.beta = {72000, 0, 0, 0};
  p.valid = true;
  const double d = klobuchar_bds_m(p, Geodetic{0.5, 0.2, 10.0}, 0.0, M_PI / 2, 0.0);
  assert_near(d, kC * 5e-9, 1e-6);
}

static void test_saastamoinen_zenith(void **) {
  // Zenith hydrostatic delay at 1013.25 hPa, 45 deg latitude, sea level: 2.3069 m
  // (0.0022768 * 1013.25 / 1); the wet part at 15 C, 70 % RH adds ~0.11 m.
  const Geodetic g{M_PI / 4, 0.0, 0.0};
  const double dry_only = saastamoinen_m(g, M_PI / 2, 101325.0, 288.15, 0.0);
  assert_near(dry_only, 2.3069, 1e-3);
  const double total = saastamoinen_m(g, M_PI / 2);
  assert_true(total > 2.35 && total < 2.50);
  // 30 deg elevation: 1/cos(60 deg) = 2 times the zenith value.
  assert_near(saastamoinen_m(g, M_PI / 6), 2.0 * total, 1e-9);
  // Outside the model's height range: no correction rather than nonsense.
  assert_near(saastamoinen_m(Geodetic{0, 0, 20000.0}, 1.0), 0.0, 0.0);
  // The split form maps by the elevation's sine (the solver has it from the line of sight):
  // the same delay to rounding at any elevation, none at or below the horizon.
  const SaastamoinenZenith z = saastamoinen_zenith(g);
  for (double el : {0.05, 0.3, M_PI / 6, 1.2, M_PI / 2})
    assert_near(saastamoinen_slant_m(z, std::sin(el)), saastamoinen_m(g, el), 1e-12);
  assert_true(saastamoinen_slant_m(z, 0.0) == 0.0 && saastamoinen_m(g, 0.0) == 0.0);
  assert_true(saastamoinen_slant_m(z, -0.1) == 0.0 && saastamoinen_m(g, -0.1) == 0.0);
}

// The zenith delays' height rate (what the solver carries a reused slant delay with) against
// a central difference of the delays themselves: the standard atmosphere (pressure and
// temperature falling with height), measured weather (only the model's small height term),
// dry air, and a latitude; below 0 m the model holds the sea-level values (rate 0).
static void test_saastamoinen_height_rate(void **) {
  struct Case {
    double lat_rad, h_m, p_pa, t_k, rh;
  } cases[] = {{M_PI / 4, 0.5, kNaN, kNaN, 0.7},  {0.9, 200.0, kNaN, kNaN, 0.7},
               {-0.3, 3000.0, kNaN, kNaN, 0.4},   {0.2, 8000.0, kNaN, kNaN, 0.0},
               {0.7, 120.0, 99500.0, 281.0, 0.8}, {0.7, 120.0, kNaN, 281.0, 0.8}};
  for (const Case &c : cases) {
    const auto total = [&](double h) {
      const SaastamoinenZenith z =
          saastamoinen_zenith(Geodetic{c.lat_rad, 0.3, h}, c.p_pa, c.t_k, c.rh);
      return z.dry_m + z.wet_m;
    };
    const SaastamoinenZenith z =
        saastamoinen_zenith(Geodetic{c.lat_rad, 0.3, c.h_m}, c.p_pa, c.t_k, c.rh);
    const double numeric = (total(c.h_m + 0.25) - total(c.h_m - 0.25)) / 0.5;
    if (!(std::fabs(z.per_up_m - numeric) < 1e-9))
      fail_msg("h %.1f m: %.6g m/m, numerically %.6g", c.h_m, z.per_up_m, numeric);
  }
  // The standard atmosphere at sea level: -3.2e-4 m of zenith delay per metre up (the dry
  // part's pressure -2.7e-4, the wet part's cooling -0.5e-4).
  const double sea = saastamoinen_zenith(Geodetic{M_PI / 4, 0, 0.5}).per_up_m;
  assert_true(sea < -3.0e-4 && sea > -3.4e-4);
  assert_true(saastamoinen_zenith(Geodetic{M_PI / 4, 0, -50.0}).per_up_m == 0.0);
}

static void test_sagnac_rotation(void **) {
  // A satellite at 26 600 km on the x axis, 0.07 s flight: the frame rotates by
  // omega*tau = 5.104e-6 rad, moving the position by -r*omega*tau along y (~135.8 m).
  const Eigen::Vector3d s(26.6e6, 0, 0);
  const Eigen::Vector3d r = rotate_earth(s, 0.07);
  assert_near(r.y(), -26.6e6 * 7.2921151467e-5 * 0.07, 1e-3);
  assert_near(r.norm(), s.norm(), 1e-6);
}

static void test_frequencies(void **) {
  assert_near(code_frequency_hz(Sys::GPS, "C1C"), 1575.42e6, 0);
  assert_near(code_frequency_hz(Sys::GPS, "C1W"), 1575.42e6, 0);
  assert_near(code_frequency_hz(Sys::BDS, "C2I"), 1561.098e6, 0);
  assert_near(code_frequency_hz(Sys::BDS, "C6I"), 1268.52e6, 0);
  assert_near(code_frequency_hz(Sys::BDS, "C7I"), 1207.14e6, 0);
  assert_near(code_frequency_hz(Sys::GAL, "C1C"), 0.0, 0);
}

static void test_chi2_quantiles(void **) {
  // Tabulated upper 0.1 % points of the chi-square distribution.
  assert_near(chi2_quantile_upper(1, 1e-3), 10.828, 2e-3);
  assert_near(chi2_quantile_upper(5, 1e-3), 20.515, 2e-3);
  assert_near(chi2_quantile_upper(10, 1e-3), 29.588, 2e-3);
  assert_near(chi2_quantile_upper(30, 1e-3), 59.703, 2e-3);
  // Upper 5 % point, dof 3.
  assert_near(chi2_quantile_upper(3, 0.05), 7.815, 2e-3);
}

int main() {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_klobuchar_night_floor),
                                     cmocka_unit_test(test_klobuchar_afternoon_peak),
                                     cmocka_unit_test(test_klobuchar_bds_floor),
                                     cmocka_unit_test(test_saastamoinen_zenith),
                                     cmocka_unit_test(test_saastamoinen_height_rate),
                                     cmocka_unit_test(test_sagnac_rotation),
                                     cmocka_unit_test(test_frequencies),
                                     cmocka_unit_test(test_chi2_quantiles)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
