// Barometric altimeter: eq. 1 against the paper's Table 2 and the standard atmosphere, the
// two calibration policies on synthetic moving receivers, the uncertainty curve (Table 3)
// and the sample conditioner.
#include <cstdint>
#include <deque>
#include <random>

#include "aiding/baro.hpp"
#include "experiment/met_stats.hpp"
#include "cmocka_wrap.hpp"
#include "normal.hpp"

using namespace apvt;

namespace {

const GpsTime kT0{2300, 100000.0};

MetSample sample(double dt_s, double p_pa, double t_k) {
  MetSample s;
  s.time = kT0 + dt_s;
  s.pressure_pa = p_pa;
  s.temperature_k = t_k;
  return s;
}

// An isothermal atmosphere: eq. 1 is then exact between any two levels (the mean of the
// two temperatures is the column's temperature), so calibrated heights must come back to
// rounding error.
constexpr double kIsoT = 283.15;
constexpr double kSeaP = 101325.0;
double iso_pressure(double h_m) {
  return hypsometric_pressure_pa(h_m, kIsoT, kSeaP, kIsoT, 0.0);
}

/// A receiver that climbs and descends: 250 m +- 40 m over 10 min, plus a slow climb.
double profile_m(double t_s) {
  return 250.0 + 40.0 * std::sin(2.0 * M_PI * t_s / 600.0) + 0.02 * t_s;
}

// ---------------------------------------------------------------------------------------------
// Eq. 1

void test_table2(void **) {
  // Paper Table 2: height change per 0.01 kPa (m), P in kPa by rows, T in degC by columns.
  const double p_kpa[4] = {100, 90, 80, 60};
  const double t_c[5] = {-40, -20, 0, 20, 40};
  const double paper[4][5] = {{0.68, 0.74, 0.80, 0.86, 0.92},
                              {0.76, 0.82, 0.89, 0.95, 1.02},
                              {0.85, 0.93, 1.00, 1.07, 1.15},
                              {1.14, 1.24, 1.33, 1.43, 1.53}};
  double worst = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c) {
      const double h = pressure_step_height_m(p_kpa[r] * 1e3, t_c[c] + 273.15, 10.0);
      worst = std::max(worst, std::fabs(h - paper[r][c]));
      // Printed to 0.01 m: half a unit of rounding plus margin for how the paper took the
      // step (derivative or finite difference: 1e-4 relative, 1e-4 m).
      assert_near(h, paper[r][c], 0.006);
    }
  std::printf("Table 2: largest |eq. 1 - paper| = %.4f m\n", worst);
  // The paper's worked example: 100 kPa, 20 C -> 0.86 m.
  assert_near(pressure_step_height_m(100e3, 293.15, 10.0), 0.858, 0.001);
}

void test_isa_1000m(void **) {
  // ISA (ICAO Doc 7488): 101325 Pa / 288.15 K at 0 m, 89874.6 Pa / 281.65 K at 1000 m.
  // Eq. 1 differs from the exact linear-lapse result by: the arithmetic instead of the
  // logarithmic mean temperature, +(dT/T)^2/12 = +4.3e-5 -> +0.043 m; Rd = 287.05 against
  // the ISA's R*/M = 287.0531, -1.1e-5 -> -0.011 m; the table's 0.05 Pa rounding of P at
  // 0.085 m/Pa -> +-0.004 m. Together < 0.06 m: tolerance 0.1 m.
  const double h = hypsometric_height_m(89874.6, 281.65, 101325.0, 288.15, 0.0);
  std::printf("ISA 1000 m by eq. 1: %.4f m\n", h);
  assert_near(h, 1000.0, 0.1);
  // Both heights shift with H0; swapping the two points reverses the sign.
  assert_near(hypsometric_height_m(89874.6, 281.65, 101325.0, 288.15, 55.0), h + 55.0, 1e-9);
  assert_near(hypsometric_height_m(101325.0, 288.15, 89874.6, 281.65, 0.0), -h, 1e-9);
  // The inverse.
  const double p = hypsometric_pressure_pa(1000.0, 281.65, 101325.0, 288.15, 0.0);
  assert_near(hypsometric_height_m(p, 281.65, 101325.0, 288.15, 0.0), 1000.0, 1e-9);
  assert_near(p, 89874.6, 3.0);  // 0.03 m of the above at 0.085 m/Pa is 0.35 Pa
}

// ---------------------------------------------------------------------------------------------
// Calibration policy (a): the last epoch with PDOP < 6

void test_last_good_epoch(void **) {
  BaroConfig cfg;
  cfg.conditioner.max_sample_age_s = 5.0;
  BaroAltimeter alt(cfg);
  for (int i = 0; i <= 1200; ++i) alt.push(sample(i, iso_pressure(profile_m(i)), kIsoT));
  assert_int_equal(alt.conditioner().counters().accepted, 1201);

  // Not calibrated yet.
  BaroHeight h = alt.height(kT0 + 10.0);
  assert_false(h.calibrated);
  assert_false(h.valid);
  assert_false(alt.calibration_epoch().valid);

  // Open sky for 100 s: every epoch re-calibrates, the latest one is the anchor.
  for (int i = 0; i <= 100; ++i) {
    assert_true(alt.calibrate(kT0 + i, profile_m(i), 2.0, 2.5));
    assert_true(alt.calibration_epoch().time == kT0 + i);
  }
  // Obstructed: PDOP >= 6 (6 itself included, "PDOP < 6") and NaN never calibrate, even
  // with a GNSS height 40 m off.
  for (int i = 101; i <= 1000; ++i) {
    const double pdop = i == 101 ? 6.0 : i == 102 ? kNaN : 8.0 + (i % 7);
    assert_false(alt.calibrate(kT0 + i, profile_m(i) + 40.0, 2.0, pdop));
  }
  const BaroCalibrationEpoch c = alt.calibration_epoch();
  assert_true(c.valid);
  assert_true(c.time == kT0 + 100.0);
  assert_int_equal(c.n_epochs, 1);
  assert_near(c.h0_sensor_m, profile_m(100), 1e-9);
  assert_near(c.p0_pa, iso_pressure(profile_m(100)), 1e-9);
  assert_near(c.t0_k, kIsoT, 1e-12);
  assert_near(c.sigma_m, 2.0, 1e-12);
  // Heights recovered exactly through the whole climb and descent.
  for (int i = 100; i <= 1000; i += 7) {
    h = alt.height(kT0 + i);
    assert_true(h.calibrated && h.valid && !h.stale);
    assert_near(h.height_m, profile_m(i), 1e-6);
    assert_near(h.calibration_age_s, i - 100.0, 1e-9);
  }
  // Good again: the new epoch is the anchor.
  assert_true(alt.calibrate(kT0 + 1001.0, profile_m(1001) + 1.5, 1.0, 3.0));
  assert_true(alt.calibration_epoch().time == kT0 + 1001.0);
  assert_near(alt.height(kT0 + 1100.0).height_m, profile_m(1100) + 1.5, 1e-6);
  // Repeated or older epochs are ignored; so is an epoch with no fresh met sample.
  assert_false(alt.calibrate(kT0 + 1001.0, 0.0, 1.0, 2.0));
  assert_false(alt.calibrate(kT0 + 500.0, 0.0, 1.0, 2.0));
  assert_false(alt.calibrate(kT0 + 1300.0, 0.0, 1.0, 2.0));  // last sample 100 s before
  assert_true(alt.calibration_epoch().time == kT0 + 1001.0);
  assert_false(alt.height(kT0 + 1300.0).valid);  // stale sample: flagged
  assert_true(alt.height(kT0 + 1300.0).calibrated);
  // Bad height or sigma never calibrate.
  assert_false(alt.calibrate(kT0 + 1100.0, kNaN, 1.0, 2.0));
  assert_false(alt.calibrate(kT0 + 1100.0, 100.0, kNaN, 2.0));
  assert_false(alt.calibrate(kT0 + 1100.0, 100.0, -1.0, 2.0));
}

void test_sensor_offset(void **) {
  // USNO: the PR sensor is 0.724 m above the antenna reference point.
  const double off = 0.724;
  BaroConfig cfg;
  cfg.sensor_above_antenna_m = off;
  BaroAltimeter alt(cfg);
  BaroConfig cfg0;  // the same data with the offset left out
  BaroAltimeter alt0(cfg0);
  for (int i = 0; i <= 600; ++i) {
    const MetSample s = sample(i, iso_pressure(profile_m(i) + off), kIsoT);  // at the sensor
    alt.push(s);
    alt0.push(s);
  }
  assert_true(alt.calibrate(kT0 + 60.0, profile_m(60), 1.0, 2.0));  // antenna height
  assert_true(alt0.calibrate(kT0 + 60.0, profile_m(60), 1.0, 2.0));
  // H0 is the sensor's height: antenna + offset.
  assert_near(alt.calibration_epoch().h0_sensor_m, profile_m(60) + off, 1e-9);
  assert_near(alt0.calibration_epoch().h0_sensor_m, profile_m(60), 1e-9);
  for (int i = 60; i <= 600; i += 30) {
    // The output is the antenna's height.
    assert_near(alt.height(kT0 + i).height_m, profile_m(i), 1e-6);
    // A rigid, constant offset cancels in the self-calibrated height: it only makes H0 the
    // sensor's absolute height.
    assert_near(alt0.height(kT0 + i).height_m, profile_m(i), 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Calibration policy (b): averaging over the window

void test_window_average_exact(void **) {
  // Noise-free GNSS on a moving receiver: averaging carries each epoch to the anchor's
  // P0/T0, so the motion inside the window drops out and H0 is exact.
  BaroConfig cfg;
  cfg.policy = BaroCalibration::WindowAverage;
  cfg.calibration_window_s = 300.0;
  cfg.gnss_height_correlation_s = 0.0;
  BaroAltimeter alt(cfg);
  for (int i = 0; i <= 1500; ++i) alt.push(sample(i, iso_pressure(profile_m(i)), kIsoT));
  for (int i = 0; i <= 400; ++i) assert_true(alt.calibrate(kT0 + i, profile_m(i), 3.0, 2.0));
  const BaroCalibrationEpoch c = alt.calibration_epoch();
  assert_true(c.time == kT0 + 400.0);
  assert_true(c.first_time == kT0 + 101.0);  // t_latest - t_i < 300 s
  assert_int_equal(c.n_epochs, 300);
  assert_near(c.h0_sensor_m, profile_m(400), 1e-6);
  assert_near(c.p0_pa, iso_pressure(profile_m(400)), 1e-9);
  assert_near(c.sigma_m, 3.0 / std::sqrt(300.0), 1e-12);
  for (int i = 400; i <= 1500; i += 11)
    assert_near(alt.height(kT0 + i).height_m, profile_m(i), 1e-6);
  // Default 60 s correlation: n_eff = 1 + 299 / 60.
  BaroConfig cfg2 = cfg;
  cfg2.gnss_height_correlation_s = 60.0;
  BaroAltimeter alt2(cfg2);
  for (int i = 0; i <= 500; ++i) alt2.push(sample(i, iso_pressure(profile_m(i)), kIsoT));
  for (int i = 0; i <= 400; ++i) alt2.calibrate(kT0 + i, profile_m(i), 3.0, 2.0);
  assert_near(alt2.calibration_epoch().sigma_m, 3.0 / std::sqrt(1.0 + 299.0 / 60.0), 1e-12);
  // A window of one epoch is policy (a).
  BaroConfig cfg3 = cfg;
  cfg3.calibration_window_s = 0.5;
  BaroAltimeter alt3(cfg3);
  for (int i = 0; i <= 500; ++i) alt3.push(sample(i, iso_pressure(profile_m(i)), kIsoT));
  for (int i = 0; i <= 400; ++i) alt3.calibrate(kT0 + i, profile_m(i) + (i % 3), 3.0, 2.0);
  assert_int_equal(alt3.calibration_epoch().n_epochs, 1);
  assert_near(alt3.calibration_epoch().h0_sensor_m, profile_m(400) + 400 % 3, 1e-9);
}

void test_window_average_noise(void **) {
  // GNSS heights with independent N(0, sigma^2) errors at 1 Hz, 400 s of open sky, then an
  // outage. Policy (a) inherits the error of one epoch: variance sigma^2. Policy (b)
  // averages the n = 300 epochs of its window: sigma^2 / n. Over N trials a sample variance
  // has relative standard error sqrt(2 / (N - 1)) = 3.2 % for N = 2000; tolerance 15 %
  // (4.7 standard errors; the seed is fixed, so the outcome is too).
  const double sigma = 3.0;
  const int trials = 2000, n_good = 400, n_win = 300;
  BaroConfig ca, cb;
  ca.conditioner.history_s = 0;
  cb = ca;
  cb.policy = BaroCalibration::WindowAverage;
  cb.calibration_window_s = n_win;
  cb.gnss_height_correlation_s = 0.0;
  BaroAltimeter a(ca), b(cb);
  Normal rng(20180901);
  double sa = 0, sb = 0, ma = 0, mb = 0;
  const double t_meas = n_good - 1 + 900.0;  // 15 min after the last good epoch
  for (int k = 0; k < trials; ++k) {
    a.reset();
    b.reset();
    for (int i = 0; i < n_good; ++i) {
      const MetSample s = sample(i, iso_pressure(profile_m(i)), kIsoT);
      a.push(s);
      b.push(s);
    }
    const MetSample s = sample(t_meas, iso_pressure(profile_m(t_meas)), kIsoT);
    a.push(s);
    b.push(s);
    for (int i = 0; i < n_good; ++i) {
      const double hg = profile_m(i) + sigma * rng();
      assert_true(a.calibrate(kT0 + i, hg, sigma, 1.8));
      assert_true(b.calibrate(kT0 + i, hg, sigma, 1.8));
    }
    const double ea = a.height(kT0 + t_meas).height_m - profile_m(t_meas);
    const double eb = b.height(kT0 + t_meas).height_m - profile_m(t_meas);
    sa += ea * ea;
    sb += eb * eb;
    ma += ea;
    mb += eb;
  }
  const double va = sa / trials, vb = sb / trials;
  std::printf(
      "height error variance: last good epoch %.4f m^2 (theory %.4f), "
      "window average %.5f m^2 (theory %.5f); means %.3f, %.4f m\n",
      va, sigma * sigma, vb, sigma * sigma / n_win, ma / trials, mb / trials);
  assert_near(va / (sigma * sigma), 1.0, 0.15);
  assert_near(vb / (sigma * sigma / n_win), 1.0, 0.15);
  // Unbiased: the mean error within 4 standard errors of zero.
  assert_near(ma / trials, 0.0, 4.0 * sigma / std::sqrt(trials));
  assert_near(mb / trials, 0.0, 4.0 * sigma / std::sqrt(n_win * trials));
  // The reported sigma follows: rss(sigma / sqrt(n), age curve at 15 min).
  assert_near(b.height(kT0 + t_meas).sigma_m, std::hypot(sigma / std::sqrt(n_win), 1.54), 1e-9);
  assert_near(a.height(kT0 + t_meas).sigma_m, std::hypot(sigma, 1.54), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Uncertainty with calibration age

void test_age_sigma(void **) {
  BaroAltimeter alt;  // the paper's Table 3
  assert_near(alt.age_sigma_m(0.0), 0.0, 1e-12);
  assert_near(alt.age_sigma_m(7.5 * 60), 0.77, 1e-12);  // half of 1.54
  assert_near(alt.age_sigma_m(15 * 60), 1.54, 1e-12);
  assert_near(alt.age_sigma_m(50 * 60), 3.97 + (4.97 - 3.97) / 3.0, 1e-12);
  assert_near(alt.age_sigma_m(90 * 60), 4.97 + 2.0 * (4.97 - 3.97), 1e-12);  // last slope
  assert_near(alt.age_sigma_m(-15 * 60), 1.54, 1e-12);  // queries before the anchor
  // A configured curve, unsorted on input.
  BaroConfig cfg;
  cfg.age_sigma = {{1200.0, 3.0}, {600.0, 1.0}};
  BaroAltimeter c(cfg);
  assert_near(c.age_sigma_m(300.0), 0.5, 1e-12);
  assert_near(c.age_sigma_m(900.0), 2.0, 1e-12);
  assert_near(c.age_sigma_m(1800.0), 5.0, 1e-12);  // last slope 2 m / 600 s
  cfg.age_sigma = {{600.0, 1.0}};                  // one point: the slope from (0, 0)
  assert_near(BaroAltimeter(cfg).age_sigma_m(1800.0), 3.0, 1e-12);

  // In height(): rss with the GNSS sigma at calibration; stale beyond 3600 s, value given.
  BaroConfig hc;
  hc.conditioner.max_sample_age_s = 120.0;
  hc.conditioner.history_s = 0;  // all samples are pushed first, then queried back in time
  BaroAltimeter h(hc);
  for (int i = 0; i <= 6000; i += 60) h.push(sample(i, iso_pressure(300.0), kIsoT));
  assert_true(h.calibrate(kT0, 300.0, 2.0, 2.0));
  BaroHeight b = h.height(kT0);
  assert_near(b.sigma_m, 2.0, 1e-12);
  b = h.height(kT0 + 3000.0);
  assert_near(b.sigma_m, std::hypot(2.0, 3.97 + 1.0 / 3.0), 1e-12);
  assert_false(b.stale);
  b = h.height(kT0 + 3600.0);
  assert_false(b.stale);
  b = h.height(kT0 + 5400.0);
  assert_true(b.stale && b.valid && b.calibrated);
  assert_near(b.height_m, 300.0, 1e-9);
  assert_near(b.sigma_m, std::hypot(2.0, 6.97), 1e-12);

  // Between samples the sensor has not seen the motion since the last one: the hold term,
  // the rate the barometer measures (1 m/s climb here) times the sample's age (30 s).
  BaroConfig mc;
  mc.conditioner.history_s = 0;
  BaroAltimeter m(mc);
  for (int i = 0; i <= 600; i += 60) m.push(sample(i, iso_pressure(300.0 + i), kIsoT));
  assert_true(m.calibrate(kT0, 300.0, 2.0, 2.0));
  assert_near(m.height(kT0).sigma_m, 2.0, 1e-12);  // on a sample: no hold term
  b = m.height(kT0 + 330.0);
  assert_true(b.valid);
  const double sa = m.age_sigma_m(330.0);
  const double hold = std::sqrt(b.sigma_m * b.sigma_m - 4.0 - sa * sa);
  std::printf("hold term 30 s after a sample of a 1 m/s climb: %.3f m\n", hold);
  assert_near(hold, 30.0, 0.3);
  // Standing still the term is the rate's own uncertainty only (1 Pa over 2 min: mm).
  BaroAltimeter still(mc);
  for (int i = 0; i <= 600; i += 60) still.push(sample(i, iso_pressure(300.0), kIsoT));
  assert_true(still.calibrate(kT0, 300.0, 2.0, 2.0));
  b = still.height(kT0 + 330.0);
  assert_near(b.sigma_m, std::hypot(2.0, sa), 0.01);
}

// ---------------------------------------------------------------------------------------------
// Conditioner

void test_conditioner_rejects(void **) {
  BaroConditionerConfig cfg;
  cfg.max_sample_age_s = 3.0;
  BaroConditioner c(cfg);
  const double p = 95000.0, t = 290.0;
  for (int i = 0; i < 10; ++i) assert_true(c.push(sample(i, p + i, t)) == BaroReject::None);
  const std::deque<MetSample> before = c.accepted();
  assert_true(c.push(sample(10, kNaN, t)) == BaroReject::NonFinite);
  assert_true(c.push(sample(10, p, kNaN)) == BaroReject::NonFinite);
  assert_true(c.push(sample(10, 29000.0, t)) == BaroReject::PressureRange);
  assert_true(c.push(sample(10, 111000.0, t)) == BaroReject::PressureRange);
  assert_true(c.push(sample(10, p, 179.0)) == BaroReject::TemperatureRange);
  assert_true(c.push(sample(10, p, 341.0)) == BaroReject::TemperatureRange);
  assert_true(c.push(sample(9, p, t)) == BaroReject::Duplicate);
  assert_true(c.push(sample(5, p, t)) == BaroReject::OutOfOrder);
  // Spike: 10 hPa in 1 s is ~85 m; the allowance against the 5-sample window is
  // 3 m + 10 m/s * 5 s = 53 m.
  assert_true(c.push(sample(10, p - 1000.0, t)) == BaroReject::PressureSpike);
  // Temperature: 8 K against 5 K + 0.1 K/s * 5 s.
  assert_true(c.push(sample(10.5, p + 10, t + 8.0)) == BaroReject::TemperatureSpike);
  // Nothing already accepted was lost or changed.
  assert_int_equal(c.accepted().size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    assert_true(c.accepted()[i].time == before[i].time);
    assert_near(c.accepted()[i].pressure_pa, before[i].pressure_pa, 0.0);
  }
  const BaroCounters &k = c.counters();
  assert_int_equal(k.accepted, 10);
  assert_int_equal(k.nonfinite, 2);
  assert_int_equal(k.pressure_range, 2);
  assert_int_equal(k.temperature_range, 2);
  assert_int_equal(k.duplicate, 1);
  assert_int_equal(k.out_of_order, 1);
  assert_int_equal(k.pressure_spike, 1);
  assert_int_equal(k.temperature_spike, 1);
  assert_int_equal(k.rejected(), 10);
  // Spike-rejected samples stay in the median window, so order is kept against them too.
  assert_true(c.push(sample(10.2, p + 10, t)) == BaroReject::OutOfOrder);
  // The stream goes on: the next good sample is accepted, the spike did not move the median.
  assert_true(c.push(sample(11, p + 11, t)) == BaroReject::None);
  assert_true(c.push(sample(10.8, p + 11, t)) == BaroReject::OutOfOrder);
  assert_near(c.at(kT0 + 11.0).pressure_pa, p + 11, 1e-9);
}

void test_conditioner_motion_and_steps(void **) {
  BaroConditionerConfig cfg;
  cfg.max_sample_age_s = 3.0;
  // A fast but genuine climb at 8 m/s, 1 Hz: all accepted.
  BaroConditioner c(cfg);
  for (int i = 0; i < 120; ++i)
    assert_true(c.push(sample(i, iso_pressure(100.0 + 8.0 * i), kIsoT)) == BaroReject::None);
  // A persistent step (the sensor moved into a pressurised cabin, say): rejected while the
  // old level is the window's median, then accepted once the new level is.
  int first_accepted = -1;
  for (int i = 120; i < 130; ++i) {
    const BaroReject r = c.push(sample(i, iso_pressure(100.0 + 8.0 * 119 - 500.0), kIsoT));
    if (r == BaroReject::None && first_accepted < 0) first_accepted = i;
    if (first_accepted < 0) assert_true(r == BaroReject::PressureSpike);
  }
  std::printf("persistent 500 m step accepted from its sample %d\n", first_accepted - 120 + 1);
  assert_int_equal(first_accepted, 123);  // the 4th: then 3 of the 5 in the window are new
  // After a gap longer than max_sample_age_s there is nothing to compare with: the first
  // sample starts a new window even far from the old level.
  assert_true(c.push(sample(200, 60000.0, kIsoT)) == BaroReject::None);
}

void test_conditioner_interpolation_and_stale(void **) {
  BaroConditionerConfig cfg;  // the age limit from the sampling: twice 300 s here
  BaroConditioner c(cfg);
  BaroSample s = c.at(kT0);
  assert_false(s.valid);
  assert_true(s.stale);
  c.push(sample(0, 100000.0, 280.0));
  c.push(sample(300, 100030.0, 281.0));
  c.push(sample(600, 100000.0, 283.0));
  c.push(sample(2000, 100100.0, 290.0));  // 1400 s gap
  s = c.at(kT0 + 150.0);
  assert_true(s.valid && !s.stale);
  assert_near(s.pressure_pa, 100015.0, 1e-9);
  assert_near(s.temperature_k, 280.5, 1e-9);
  assert_near(s.age_s, 150.0, 1e-9);
  s = c.at(kT0 + 300.0);  // exactly on a sample
  assert_near(s.pressure_pa, 100030.0, 1e-9);
  assert_near(s.age_s, 0.0, 1e-9);
  s = c.at(kT0 + 400.0);
  assert_near(s.pressure_pa, 100020.0, 1e-9);
  assert_near(s.age_s, 100.0, 1e-9);
  // Before the first / after the last: the nearest, within max age.
  s = c.at(kT0 - 100.0);
  assert_true(s.valid);
  assert_near(s.pressure_pa, 100000.0, 1e-9);
  assert_near(s.age_s, 100.0, 1e-9);
  s = c.at(kT0 + 2600.0);
  assert_true(s.valid);
  assert_near(s.pressure_pa, 100100.0, 1e-9);
  s = c.at(kT0 + 2601.0);
  assert_true(s.stale && !s.valid);
  assert_near(s.pressure_pa, 100100.0, 1e-9);  // the value is still given
  // Inside the gap: 700 s from both ends is stale, 600 s from one end is not.
  assert_false(c.at(kT0 + 1300.0).valid);
  assert_true(c.at(kT0 + 1200.0).valid);
  assert_true(c.at(kT0 + 1400.0).valid);

  // The limit follows the sensor's own interval (the median of the last ones, so a lost
  // sample does not set it), and an explicit one overrides it.
  {
    BaroConditionerConfig file;  // a station's met file at 30 min, one record lost (at 90 min),
    file.history_s = 0;          // all pushed before the queries
    BaroConditioner m(file);
    assert_false(m.at(kT0).valid);
    m.push(sample(0, 100000.0, 280.0));
    assert_true(m.at(kT0).valid);  // one sample: valid at its own time only, as its
    assert_false(m.at(kT0 + 1.0).valid);  // interval is not known yet
    for (double t_s : {1800.0, 3600.0, 7200.0, 9000.0}) m.push(sample(t_s, 100000.0, 280.0));
    s = m.at(kT0 + 900.0);
    assert_true(s.valid);
    assert_near(s.max_age_s, 3600.0, 0.0);
    assert_true(m.at(kT0 + 5400.0).valid);  // the lost record: 30 min from both neighbours
    assert_true(m.at(kT0 + 9000.0 + 3600.0).valid);
    assert_false(m.at(kT0 + 9000.0 + 3601.0).valid);
    BaroConditionerConfig fixed;
    fixed.max_sample_age_s = 600.0;
    BaroConditioner f(fixed);
    for (double t_s : {0.0, 1800.0, 3600.0}) f.push(sample(t_s, 100000.0, 280.0));
    assert_false(f.at(kT0 + 900.0).valid);
    assert_near(f.at(kT0 + 900.0).max_age_s, 600.0, 0.0);
    BaroConditioner hz;  // 1 Hz
    for (int i = 0; i < 20; ++i) hz.push(sample(i, 100000.0, 280.0));
    assert_true(hz.at(kT0 + 21.0).valid);
    assert_false(hz.at(kT0 + 21.5).valid);
  }

  // A live sensor: a few seconds of max age, and the history bounded.
  BaroConditionerConfig live;
  live.max_sample_age_s = 2.0;
  live.history_s = 10.0;
  BaroConditioner l(live);
  for (int i = 0; i <= 20; ++i) l.push(sample(0.5 * i, 100000.0 - i, 280.0));
  assert_true(l.at(kT0 + 10.0).valid);
  assert_true(l.at(kT0 + 12.0).valid);
  assert_false(l.at(kT0 + 12.5).valid);
  assert_true(l.accepted().front().time == kT0 + 0.0);  // 10 s of history kept
  l.push(sample(10.5, 99979.0, 280.0));
  assert_true(l.accepted().front().time == kT0 + 0.5);
  assert_int_equal(l.accepted().size(), 21);
}

void test_window_stats(void **) {
  // A linear pressure fall of 12 Pa per 5 min and a temperature rise of 0.1 K per 5 min,
  // with one missing record: windows across the gap are skipped.
  std::deque<MetSample> s;
  for (int i = 0; i < 40; ++i) {
    if (i == 30) continue;
    s.push_back(sample(300.0 * i, 100000.0 - 12.0 * i, 280.0 + 0.1 * i));
  }
  const std::vector<MetWindowStats> st = met_window_stats(s, {900.0, 1050.0}, 450.0);
  assert_int_equal(st.size(), 2);
  // 15 min: starts 0..26 and 31..36 (27 + 6); a window from 27..29 would cross the gap.
  assert_int_equal(st[0].windows, 27 + 6);
  assert_near(st[0].rms_range_pa, 36.0, 1e-9);
  assert_near(st[0].max_range_pa, 36.0, 1e-9);
  assert_near(st[0].rms_step_pa, 36.0, 1e-9);
  assert_near(st[0].rms_range_k, 0.3, 1e-9);
  // The height error is eq. 1 with the changed P and T: ~36 Pa * 0.082 m/Pa.
  const double h0 = hypsometric_height_m(100000.0 - 36.0, 280.3, 100000.0, 280.0, 0.0);
  assert_true(st[0].rms_height_error_m > 2.9 && st[0].rms_height_error_m < 3.05);
  // T/P (the scale of eq. 1) varies by 2 % over the set.
  assert_near(st[0].rms_height_error_m, h0, 0.05);
  assert_near(st[0].rms_height_worst_m, st[0].rms_height_error_m, 1e-12);  // monotonic
  // 17.5 min: the end is interpolated halfway between two records.
  assert_near(st[1].rms_range_pa, 42.0, 1e-9);
  assert_int_equal(st[1].windows, 26 + 5);
}

// ---------------------------------------------------------------------------------------------
// Weather drift (BaroConfig::drift_*)

// Weather lowering the pressure at 2 m/h of apparent climb (0.24 hPa/h near sea level).
constexpr double kWeather_mps = 2.0 / 3600.0;

BaroAltimeter drift_altimeter(double persistence_s, double climb_at_s = -1, double climb_m = 0) {
  BaroConfig cfg;
  cfg.drift_window_s = 3600.0;
  cfg.drift_persistence_s = persistence_s;
  cfg.conditioner.max_sample_age_s = 600.0;  // 5-min samples, as in a RINEX met file
  cfg.conditioner.history_s = 0.0;           // the whole file is pushed first
  BaroAltimeter alt(cfg);
  // 5-min samples over 3 h of a receiver at 100 m (plus a climb), isothermal atmosphere.
  for (int i = 0; i <= 36; ++i) {
    const double t = 300.0 * i;
    const double h = 100.0 + (climb_at_s >= 0 && t >= climb_at_s ? climb_m : 0.0);
    alt.push(sample(t, iso_pressure(h + kWeather_mps * t), kIsoT));
  }
  return alt;
}

void test_drift_static(void **) {
  // A still receiver: GNSS calibrates for an hour, then the blockage. With a linear (undamped)
  // drift the weather is taken out exactly; without the drift model it is all in the height.
  BaroAltimeter alt = drift_altimeter(0.0);
  for (int i = 0; i <= 120; ++i) assert_true(alt.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, i > 0));
  const BaroCalibrationEpoch c = alt.calibration_epoch();
  assert_near(c.drift_mps, kWeather_mps, 1e-9);
  for (double a = 0; a <= 3600.0; a += 300.0) {
    const BaroHeight h = alt.height(kT0 + 3600.0 + a);
    assert_true(h.valid);
    assert_near(h.height_m, 100.0, 1e-6);
  }
  BaroConfig off;
  off.conditioner.max_sample_age_s = 600.0;
  off.conditioner.history_s = 0.0;
  BaroAltimeter plain(off);
  for (int i = 0; i <= 36; ++i)
    plain.push(sample(300.0 * i, iso_pressure(100.0 + kWeather_mps * 300.0 * i), kIsoT));
  for (int i = 0; i <= 120; ++i) plain.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, true);
  assert_near(plain.calibration_epoch().drift_mps, 0.0, 0.0);
  assert_near(plain.height(kT0 + 7200.0).height_m, 102.0, 1e-6);  // 1 h of weather: 2 m

  // Damped: the correction saturates at slope x tau; after one tau it is (1 - 1/e) of that.
  BaroAltimeter damped = drift_altimeter(1800.0);
  for (int i = 0; i <= 120; ++i) damped.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, i > 0);
  const double apparent = kWeather_mps * 1800.0;  // weather since calibration
  const double removed = kWeather_mps * 1800.0 * (1.0 - std::exp(-1.0));
  assert_near(damped.height(kT0 + 5400.0).height_m, 100.0 + apparent - removed, 1e-6);
}

void test_drift_moving(void **) {
  // The receiver climbs 20 m between the 25- and 30-min samples (moving there, as its carrier
  // phase would say): each still stretch keeps its own offset, so the climb does not leak
  // into the weather slope.
  BaroAltimeter alt = drift_altimeter(0.0, 1800.0, 20.0);
  for (int i = 0; i <= 120; ++i) {
    const double t = 30.0 * i;
    const double h = t >= 1800.0 ? 120.0 : 100.0;
    assert_true(alt.calibrate(kT0 + t, h, 1.0, 2.0, i > 0 && !(t > 1500.0 && t <= 1800.0)));
  }
  assert_near(alt.calibration_epoch().drift_mps, kWeather_mps, 1e-9);
  // (Taken as one stretch the climb would come out as weather: ~5x the true slope.)

  // Never still: no slope can be told from climbing.
  BaroAltimeter moving = drift_altimeter(0.0);
  for (int i = 0; i <= 120; ++i) moving.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, false);
  assert_near(moving.calibration_epoch().drift_mps, 0.0, 0.0);
}

void test_drift_limits(void **) {
  // Less still time than drift_min_span_s (30 min): no slope.
  BaroAltimeter young = drift_altimeter(0.0);
  for (int i = 0; i <= 50; ++i) young.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, i > 0);
  assert_near(young.calibration_epoch().drift_mps, 0.0, 0.0);
  for (int i = 51; i <= 70; ++i) young.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, true);
  assert_near(young.calibration_epoch().drift_mps, kWeather_mps, 1e-9);  // 35 min now
  // A storm-like slope (10 hPa/h, ~85 m/h) is not taken for weather drift.
  BaroConfig cfg;
  cfg.drift_window_s = 3600.0;
  cfg.conditioner.max_sample_age_s = 600.0;
  cfg.conditioner.history_s = 0.0;
  BaroAltimeter storm(cfg);
  for (int i = 0; i <= 24; ++i)
    storm.push(sample(300.0 * i, kSeaP - 1000.0 / 3600.0 * 300.0 * i, kIsoT));
  for (int i = 0; i <= 120; ++i) storm.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, i > 0);
  assert_near(storm.calibration_epoch().drift_mps, 0.0, 0.0);
}

void test_drift_significance(void **) {
  // A 1 Hz sensor with 5 Pa (0.4 m) of noise, weather 2 m/h. Still the whole hour: the slope
  // comes back within 3 standard errors (0.02 m/h each). Stop-and-go (still 40 s of every
  // minute, e.g. traffic lights): one slope from 60 short stretches has a standard error of
  // ~2.7 m/h, more than the weather itself, so none is used.
  for (int stop_and_go = 0; stop_and_go < 2; ++stop_and_go) {
    BaroConfig cfg;
    cfg.drift_window_s = 3600.0;
    cfg.conditioner.max_sample_age_s = 5.0;
    cfg.conditioner.history_s = 0.0;
    BaroAltimeter alt(cfg);
    Normal noise(11);
    for (int i = 0; i <= 3600; ++i)
      alt.push(sample(i, iso_pressure(100.0 + kWeather_mps * i) + 5.0 * noise(), kIsoT));
    for (int i = 0; i <= 3600; ++i) {
      const bool still = i > 0 && !(stop_and_go && i % 60 >= 40);
      alt.calibrate(kT0 + i, 100.0, 1.0, 2.0, still);
    }
    const double drift = alt.calibration_epoch().drift_mps;
    std::printf("drift, %s: %.3f m/h (weather 2 m/h)\n", stop_and_go ? "stop-and-go" : "still",
                drift * 3600.0);
    if (stop_and_go)
      assert_near(drift, 0.0, 0.0);
    else
      assert_near(drift, kWeather_mps, 3.0 * 0.025 / 3600.0);
  }
}

void test_drift_false_alarm(void **) {
  // No weather, 3 Pa of sensor noise on 5-min samples, 30 s epochs: one point per sample (not
  // per epoch, which would repeat each reading ten times and shrink the standard error by
  // ~3), so the 3-standard-error gate passes a slope rarely: with 10 degrees of freedom a
  // Student t beyond 3 has a 1.3 % chance. 400 noise draws: at most 5 % may pass.
  int passed = 0;
  for (uint64_t seed = 1; seed <= 400; ++seed) {
    BaroConfig cfg;
    cfg.drift_window_s = 3600.0;
    cfg.conditioner.max_sample_age_s = 600.0;
    cfg.conditioner.history_s = 0.0;
    BaroAltimeter alt(cfg);
    Normal noise(seed);
    for (int i = 0; i <= 12; ++i)
      alt.push(sample(300.0 * i, iso_pressure(100.0) + 3.0 * noise(), kIsoT));
    for (int i = 0; i <= 120; ++i) alt.calibrate(kT0 + 30.0 * i, 100.0, 1.0, 2.0, i > 0);
    passed += alt.calibration_epoch().drift_mps != 0.0;
  }
  std::printf("zero-trend slopes passing the gate: %d of 400\n", passed);
  assert_true(passed <= 20);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table2),
      cmocka_unit_test(test_isa_1000m),
      cmocka_unit_test(test_last_good_epoch),
      cmocka_unit_test(test_sensor_offset),
      cmocka_unit_test(test_window_average_exact),
      cmocka_unit_test(test_window_average_noise),
      cmocka_unit_test(test_age_sigma),
      cmocka_unit_test(test_conditioner_rejects),
      cmocka_unit_test(test_conditioner_motion_and_steps),
      cmocka_unit_test(test_conditioner_interpolation_and_stale),
      cmocka_unit_test(test_window_stats),
      cmocka_unit_test(test_drift_static),
      cmocka_unit_test(test_drift_moving),
      cmocka_unit_test(test_drift_limits),
      cmocka_unit_test(test_drift_significance),
      cmocka_unit_test(test_drift_false_alarm),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
