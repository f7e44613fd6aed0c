// Receiver-clock module (plugin/src/clock.*): stability statistics against their closed-form
// expectations on synthetic power-law noise, the Barnes B1 function and noise identification,
// the predictors on hand-made series, clock-jump handling and the backtest.
//
// Tolerances on ADEV/MDEV come from the confidence of the estimators, not from trial: the
// variance estimate is chi-square with edf degrees of freedom, so the deviation's relative
// standard deviation is about 1/sqrt(2 edf), and every point is checked at 4 of those (a false
// alarm chance of ~6e-5 per point, and fixed seeds make the run deterministic anyway).
// clang-format off
// C++ headers before cmocka_wrap.hpp: cmocka defines fail(), which clashes with std::basic_ios.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "experiment/clock_backtest.hpp"
#include "normal.hpp"
#include "cmocka_wrap.hpp"
// clang-format on

using namespace apvt;

namespace {

const GpsTime kT0{1306, 345600.0};

std::vector<double> white(size_t n, double sigma, std::mt19937 &g) {
  std::normal_distribution<double> nd(0.0, sigma);
  std::vector<double> v(n);
  for (double &x : v) x = nd(g);
  return v;
}

/// Phase from frequency: x_0 = 0, x_{i+1} = x_i + y_i tau0 (n+1 points).
std::vector<double> integrate(const std::vector<double> &y, double tau0) {
  std::vector<double> x(y.size() + 1, 0.0);
  for (size_t i = 0; i < y.size(); ++i) x[i + 1] = x[i] + y[i] * tau0;
  return x;
}

/// Power-law noise with S(f) ~ 1/f^q by Kasdin & Walter's fractional-differencing filter
/// (N. J. Kasdin, "Discrete simulation of colored noise and stochastic processes and 1/f^alpha
/// power law noise generation", Proc. IEEE 83(5), 1995; Kasdin & Walter, FCS 1992): white noise
/// convolved with h_0 = 1, h_k = h_{k-1} (q/2 + k - 1) / k. q = 1 gives flicker noise; the
/// filter is truncated at the series length, so the spectrum is 1/f down to about 1/N.
/// Direct convolution, O(n^2): fine for the few thousand samples used here.
std::vector<double> kasdin(size_t n, double q, std::mt19937 &g) {
  const std::vector<double> w = white(n, 1.0, g);
  std::vector<double> h(n), out(n, 0.0);
  h[0] = 1.0;
  for (size_t k = 1; k < n; ++k) h[k] = h[k - 1] * (q / 2.0 + static_cast<double>(k) - 1.0) / k;
  for (size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (size_t k = 0; k <= i; ++k) s += h[k] * w[i - k];
    out[i] = s;
  }
  return out;
}

/// |log(a / b)| <= log(1 + rel): a is within a relative band of b.
void check_rel(double a, double b, double rel, const char *what, int m) {
  if (!(std::isfinite(a) && std::fabs(std::log(a / b)) <= std::log1p(rel))) {
    print_error("%s at m=%d: %.6g, expected %.6g within %.2f %%\n", what, m, a, b, 100 * rel);
    fail();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Stability statistics

// White FM: the phase is a random walk of the frequency samples, and for discrete white FM the
// overlapping AVAR is exactly sigma_y^2 / m (each second difference is tau0 times the
// difference of two m-sample sums of y, variance 2 m sigma^2 tau0^2).
static void test_adev_white_fm(void **) {
  std::mt19937 g(20180601);
  const double sigma = 1e-11, tau0 = 1.0;
  const std::vector<double> x = integrate(white(20000, sigma, g), tau0);
  const StabilityTable t = stability_table(x, tau0);
  assert_true(t.points.size() >= 12);  // m = 1 .. 4096 for N = 20001
  for (const StabilityPoint &p : t.points) {
    assert_int_equal(p.n_adev, static_cast<long>(x.size()) - 2 * p.m);
    const double edf = oadev_edf(NoiseType::WhiteFM, x.size(), p.m);
    const double tol = 4.0 / std::sqrt(2.0 * edf);
    if (p.m == 1) assert_true(tol < 0.04);  // the test has teeth where the data are plenty
    check_rel(p.adev, sigma / std::sqrt(p.tau_s / tau0), tol, "white FM ADEV", p.m);
  }
  // MDEV of white FM tends to ADEV / sqrt(2) (R(n) -> 1/2 for large n).
  const StabilityPoint *p64 = t.at_m(64);
  assert_non_null(p64);
  check_rel(p64->mdev / p64->adev, 1.0 / std::sqrt(2.0), 0.15, "white FM MDEV/ADEV", 64);
}

// White PM: E[(x_{i+2m} - 2 x_{i+m} + x_i)^2] = 6 sigma^2, so AVAR = 3 sigma^2 / (m tau0)^2
// (slope tau^-1); the inner m-sum of MVAR has variance 6 m sigma^2, so MVAR = 3 sigma^2 /
// (m^3 tau0^2) (slope tau^-1.5). MDEV edf: no closed form at hand, so a conservative lower
// bound, the number of non-overlapping outer terms (N - 3m + 1) / (3m), sets its tolerance.
static void test_white_pm_slopes(void **) {
  std::mt19937 g(7);
  const double sigma = 1e-9, tau0 = 30.0;
  const std::vector<double> x = white(65536, sigma, g);
  const StabilityTable t = stability_table(x, tau0, {1, 2, 4, 8, 16, 32, 64, 128, 256});
  double tol_a[2] = {0, 0}, tol_m[2] = {0, 0};
  for (const StabilityPoint &p : t.points) {
    const double ta = 4.0 / std::sqrt(2.0 * oadev_edf(NoiseType::WhitePM, x.size(), p.m));
    const double edf_m = (static_cast<double>(x.size()) - 3.0 * p.m + 1.0) / (3.0 * p.m);
    const double tm = 4.0 / std::sqrt(2.0 * edf_m);
    check_rel(p.adev, std::sqrt(3.0) * sigma / p.tau_s, ta, "white PM ADEV", p.m);
    check_rel(p.mdev, std::sqrt(3.0) * sigma / (p.m * std::sqrt(p.m) * tau0), tm, "white PM MDEV",
              p.m);
    if (p.m == 1) tol_a[0] = ta, tol_m[0] = tm;
    tol_a[1] = ta, tol_m[1] = tm;
    assert_int_equal(p.n_mdev, static_cast<long>(x.size()) - 3 * p.m + 1);
  }
  // Slopes between the end points; with both points inside their bands the slope error is
  // bounded by the sum of the bands over the lever arm.
  const StabilityPoint &a = t.points.front(), &b = t.points.back();
  const double lever = std::log(b.tau_s / a.tau_s);
  const double sa = std::log(b.adev / a.adev) / lever, sm = std::log(b.mdev / a.mdev) / lever;
  assert_near(sa, -1.0, (std::log1p(tol_a[0]) + std::log1p(tol_a[1])) / lever);
  assert_near(sm, -1.5, (std::log1p(tol_m[0]) + std::log1p(tol_m[1])) / lever);
  // MDEV = ADEV at m = 1 by definition; TDEV = tau MDEV / sqrt(3).
  assert_near(a.mdev, a.adev, 1e-12 * a.adev);
  assert_near(b.tdev_s, b.tau_s * b.mdev / std::sqrt(3.0), 1e-20);
}

// A gap sample is skipped: it touches 3 second differences at every m (at 500 - 2m, 500 - m,
// 500), and for MDEV the outer terms whose m-window of differences holds one of those: the
// windows starting in [500 - 3m + 1, 500], 3m of them.
static void test_gaps(void **) {
  std::mt19937 g(3);
  std::vector<double> x = integrate(white(999, 1e-11, g), 1.0);
  const size_t N = x.size();
  x[500] = kNaN;
  for (int m : {1, 2, 4, 8}) {
    long na = 0, nm = 0;
    const double a = overlapping_adev(x, 1.0, m, &na);
    const double md = modified_adev(x, 1.0, m, &nm);
    assert_true(std::isfinite(a) && std::isfinite(md));
    assert_int_equal(na, static_cast<long>(N) - 2 * m - 3);
    assert_int_equal(nm, static_cast<long>(N) - 3 * m + 1 - 3 * m);
  }
  // All gaps: no terms, NaN. Too short: NaN.
  std::vector<double> nan(10, kNaN);
  long n = -1;
  assert_true(std::isnan(overlapping_adev(nan, 1.0, 1, &n)));
  assert_int_equal(n, 0);
  assert_true(std::isnan(modified_adev({1.0, 2.0}, 1.0, 1)));
  assert_int_equal(static_cast<int>(octave_factors(4096).back()), 1024);
  assert_int_equal(static_cast<int>(octave_factors(3).size()), 0);
}

// ---------------------------------------------------------------------------------------------
// B1 and noise identification

// The closed forms (derivation in clock.cpp): B1(N,-1) = 1, B1(N,-2) = 2(N+1)/(3N),
// B1(N,1) = N/2, B1(N,2) = N(N+1)/6, B1(N,0) = N ln N / (2(N-1) ln 2). Note: N(N+1)/6 belongs
// to mu = 2 (random-run FM), not to random-walk FM (mu = 1), whose B1 is N/2 (Howe et al.
// 2000, Table 3; allantools' b1_theory agrees).
// A free-running crystal's offset found in a noisy log, and none found where there is none:
// 1e-8 (3 m/s) under 1 m of white noise per second over 30 min is far beyond its sigma; with no
// offset, fewer than 2 % of 300 logs of white measurement noise (an SPP clock of a steered
// receiver) are taken for one (the batch-mean t test at 5 sigma with 6 degrees of freedom:
// about 0.2 %). A white-FM clock's log has a real mean frequency (its random walk's), which
// the test may well find; the engine then counts the clock's wander into the rate's sigma.
static void test_frequency_offset(void **) {
  Normal n(77);
  const double c = kSpeedOfLight_mps;
  std::vector<double> x(1800);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 1e-8 * i + n() / c;
  x[100] = x[900] = kNaN;  // gaps are skipped
  const FrequencyEstimate f = estimate_frequency(x, 1.0);
  assert_true(f.significant);
  assert_int_equal(f.batches, kFrequencyBatches);
  assert_true(std::fabs(f.rate - 1e-8) < 4 * f.sigma);
  assert_true(f.sigma * c < 0.01);
  int false_alarms = 0;
  for (int run = 0; run < 300; ++run) {
    for (size_t i = 0; i < x.size(); ++i) x[i] = n() / c;
    false_alarms += estimate_frequency(x, 1.0).significant;
  }
  print_message("frequency offset: %.4g +- %.2g (true 1e-8); false alarms %d of 300\n", f.rate,
                f.sigma, false_alarms);
  assert_true(false_alarms <= 6);
  // Too little data: no estimate.
  assert_false(estimate_frequency(std::vector<double>(10, 0.0), 1.0).significant);
}

// A predictor given the rate follows it: 20 s after the last sample of a 3 m/s clock the
// endpoint is 60 m on, and its sigma has grown by the rate's sigma times the age.
static void test_predictor_follows_rate(void **) {
  EndpointPredictor p;
  for (int k = 0; k < 50; ++k) p.add(GpsTime{2000, 100.0 + k}, 5.0 + 3.0 * k, 1.0);
  const GpsTime later{2000, 169.0};
  const ClockPrediction before = p.predict(later);
  assert_float_equal(before.bias_m, 5.0 + 3.0 * 49, 1e-9);  // no rate: the last value
  p.set_rate(3.0, 0.05);
  const ClockPrediction after = p.predict(later);
  assert_float_equal(after.bias_m, 5.0 + 3.0 * 69, 1e-6);
  assert_true(after.sigma_m > before.sigma_m);
  assert_float_equal(after.sigma_m * after.sigma_m - before.sigma_m * before.sigma_m,
                     (0.05 * 20) * (0.05 * 20), 1e-6);
  // New samples keep following it; a sample on the line is no jump.
  assert_int_equal(static_cast<int>(p.add(GpsTime{2000, 200.0}, 5.0 + 3.0 * 100, 1.0)),
                   static_cast<int>(ClockPredictor::AddResult::Accepted));
  assert_float_equal(p.predict(GpsTime{2000, 210.0}).bias_m, 5.0 + 3.0 * 110, 1e-6);
}

// SP 1065's EDF formulas at values worked by hand: they grow with the data for every noise.
static void test_edf_values(void **) {
  // Flicker FM, m = 1: 2 (N-2)^2 / (2.3 N - 4.9) = 2 * 998^2 / 2295.1 = 867.9.
  check_rel(oadev_edf(NoiseType::FlickerFM, 1000, 1), 867.94, 1e-4, "EDF flicker FM", 1);
  // m >= 2: 5 N^2 / (4 m (N + 3 m)) = 5e6 / (40 * 1030) = 121.36.
  check_rel(oadev_edf(NoiseType::FlickerFM, 1000, 10), 121.36, 1e-4, "EDF flicker FM", 10);
  for (NoiseType t : {NoiseType::WhitePM, NoiseType::FlickerPM, NoiseType::WhiteFM,
                      NoiseType::FlickerFM, NoiseType::RandomWalkFM})
    for (int m : {1, 2, 16}) assert_true(oadev_edf(t, 10000, m) > 4 * oadev_edf(t, 1000, m) * 0.9);
}

static void test_b1_theory(void **) {
  for (long n : {3L, 4L, 10L, 100L, 2879L}) {
    const double N = static_cast<double>(n);
    assert_near(b1_theory(n, -1.0), 1.0, 1e-12);
    assert_near(b1_theory(n, -2.0), 2.0 * (N + 1.0) / (3.0 * N), 1e-12);
    assert_near(b1_theory(n, 1.0), N / 2.0, 1e-9 * N);
    assert_near(b1_theory(n, 2.0), N * (N + 1.0) / 6.0, 1e-9 * N * N);
    const double ffm = N * std::log(N) / (2.0 * (N - 1.0) * std::log(2.0));
    assert_near(b1_theory(n, 0.0), ffm, 1e-12);
    // The mu = 0 form is the limit of the general one.
    assert_near(b1_theory(n, 1e-6), ffm, 1e-4 * ffm);
    assert_near(b1_theory(n, -1e-6), ffm, 1e-4 * ffm);
  }
  for (double mu : {-2.0, -1.0, 0.0, 1.0, 2.0}) assert_near(b1_theory(2, mu), 1.0, 1e-12);
  assert_true(std::isnan(b1_theory(1, 0.0)));
  assert_near(noise_mu(NoiseType::RandomWalkFM), 1.0, 0.0);
  assert_near(noise_mu(NoiseType::FlickerPM), -2.0, 0.0);
}

// B1 at tau0 identifies synthetic series of each noise type. Checked beforehand over 100 seeds
// (N = 4096): white PM, flicker PM, white FM and flicker FM were identified 100/100, RW FM
// 99/100 (once taken for flicker FM: a single random walk's classical variance scatters a lot).
static void test_identify(void **) {
  std::mt19937 g(42);
  const size_t n = 4096;
  struct Case {
    const char *what;
    std::vector<double> x;
    NoiseType expect;
  };
  std::vector<Case> cases;
  cases.push_back({"white PM", white(n, 1e-9, g), NoiseType::WhitePM});
  cases.push_back({"white FM", integrate(white(n, 1e-11, g), 1.0), NoiseType::WhiteFM});
  cases.push_back(
      {"RW FM", integrate(integrate(white(n, 1e-13, g), 1.0), 1.0), NoiseType::RandomWalkFM});
  cases.push_back({"flicker PM", kasdin(n, 1.0, g), NoiseType::FlickerPM});
  cases.push_back({"flicker FM", integrate(kasdin(n, 1.0, g), 1.0), NoiseType::FlickerFM});
  for (const Case &c : cases) {
    const NoiseId id = identify_noise(c.x, 1.0, 1);
    std::printf("  %-10s B1 = %9.3f (N %ld)  R(%d) = %.3f  -> %s\n", c.what, id.b1_measured, id.n,
                id.rn_n, id.rn_measured, noise_name(id.type));
    assert_int_equal(static_cast<int>(id.type), static_cast<int>(c.expect));
    assert_int_equal(static_cast<int>(id.b1_table.size()), 5);
    assert_near(id.mu, noise_mu(c.expect), 0.0);
    // Given the stability table of the same log (as the engine does), the same answer to the
    // bit: its deviations are the ones identify_noise would compute.
    const StabilityTable table = stability_table(c.x, 1.0);
    const NoiseId k = identify_noise(c.x, 1.0, 1, &table);
    assert_int_equal(static_cast<int>(k.type), static_cast<int>(id.type));
    assert_true(k.b1_measured == id.b1_measured);
    assert_int_equal(k.rn_n, id.rn_n);
    assert_true(k.rn_measured == id.rn_measured ||
                (std::isnan(k.rn_measured) && std::isnan(id.rn_measured)));
  }
  // White PM: for discrete white PM 2(N+1)/(3N) is the exact expectation of the ratio's parts
  // (E[s_N^2] = 2 sigma^2 (N+1)/N, AVAR = 3 sigma^2). Tolerance: each variance comes from ~N
  // terms, relative sd ~sqrt(2/N); doubled for the correlation of neighbouring terms, 4 sigma.
  const NoiseId w = identify_noise(cases[0].x, 1.0, 1);
  assert_near(w.b1_measured, 2.0 * (w.n + 1.0) / (3.0 * w.n), 4.0 * 0.667 * std::sqrt(4.0 / w.n));
  assert_near(w.rn_white_pm, 1.0 / 8.0, 1e-15);
  assert_int_equal(w.rn_n, 8);
  // Expected R(n) for flicker PM at n = 8: 3.37 / (1.038 + 3 ln(8 pi)).
  assert_near(rn_theory(NoiseType::FlickerPM, 8), 3.37 / (1.038 + 3.0 * std::log(8.0 * M_PI)),
              1e-15);
  // Not enough data: unknown.
  assert_int_equal(static_cast<int>(identify_noise({0.0, 1.0}, 1.0, 1).type),
                   static_cast<int>(NoiseType::Unknown));
}

static void test_predictor_choice(void **) {
  auto is = [](NoiseType t, const char *name) {
    assert_string_equal(make_predictor_for(t)->name(), name);
  };
  is(NoiseType::WhitePM, "mean");
  is(NoiseType::FlickerPM, "mean");
  is(NoiseType::WhiteOrFlickerPM, "mean");
  is(NoiseType::WhiteFM, "endpoint");
  is(NoiseType::FlickerFM, "endpoint");
  is(NoiseType::RandomWalkFM, "linear");
  is(NoiseType::RandomRunFM, "linear");
  is(NoiseType::Unknown, "endpoint");
  assert_null(make_predictor("kalman").get());
  assert_string_equal(make_predictor("linear")->name(), "linear");
}

// ---------------------------------------------------------------------------------------------
// Predictors on hand-made series

static void test_endpoint(void **) {
  EndpointPredictor p;
  assert_false(p.predict(kT0).valid);  // no history
  assert_int_equal(static_cast<int>(p.add(kT0, 100.0, 2.0)),
                   static_cast<int>(ClockPredictor::AddResult::Accepted));
  p.add(kT0 + 30.0, 101.0, 2.0);
  p.add(kT0 + 60.0, 102.5, 2.0);
  const ClockPrediction c = p.predict(kT0 + 90.0);
  assert_true(c.valid);
  assert_near(c.bias_m, 102.5, 1e-12);
  assert_near(c.age_s, 30.0, 1e-9);
  const double sx = p.stability().sigma_x_m(30.0);
  assert_near(c.sigma_m, std::sqrt(4.0 + sx * sx), 1e-12);
  // Rejected: same or earlier time, non-finite value.
  assert_int_equal(static_cast<int>(p.add(kT0 + 60.0, 1.0, 1.0)),
                   static_cast<int>(ClockPredictor::AddResult::Rejected));
  assert_int_equal(static_cast<int>(p.add(kT0 + 90.0, kNaN, 1.0)),
                   static_cast<int>(ClockPredictor::AddResult::Rejected));
  assert_near(p.predict(kT0 + 90.0).bias_m, 102.5, 1e-12);
  p.reset();
  assert_false(p.predict(kT0).valid);
}

// 30 samples every 30 s; the window of 10 min keeps the 20 newest (t = 300 .. 870 s), which
// alternate 9 / 11, while the older ones are 50 and must not count.
static void test_mean(void **) {
  MeanPredictor p;
  for (int i = 0; i < 30; ++i) p.add(kT0 + 30.0 * i, i < 10 ? 50.0 : (i % 2 ? 11.0 : 9.0), 1.0);
  assert_int_equal(static_cast<int>(p.history().size()), 20);
  const ClockPrediction c = p.predict(kT0 + 900.0);
  assert_true(c.valid);
  assert_near(c.bias_m, 10.0, 1e-12);
  // Anchor: max(formal 1/sqrt(20), empirical s/sqrt(n) with s^2 = 20/19); the wander term is
  // counted from the mean epoch (585 s) to 900 s.
  const double anchor = std::max(1.0 / std::sqrt(20.0), std::sqrt(20.0 / 19.0) / std::sqrt(20.0));
  const double sx = p.stability().sigma_x_m(900.0 - 585.0);
  assert_near(c.sigma_m, std::sqrt(anchor * anchor + sx * sx), 1e-12);
  assert_near(c.age_s, 30.0, 1e-9);
}

// An exact line is extrapolated exactly; with too short a history the fit falls back to the
// mean.
static void test_linear(void **) {
  LinearFitPredictor p;
  for (int i = 0; i < 21; ++i) p.add(kT0 + 30.0 * i, 5.0 + 0.1 * 30.0 * i, 1.0);
  const ClockPrediction c = p.predict(kT0 + 600.0 + 300.0);
  assert_near(c.bias_m, 5.0 + 0.1 * 900.0, 1e-9);
  // The formal sigma grows with the extrapolation distance.
  assert_true(p.predict(kT0 + 3600.0).sigma_m > c.sigma_m);
  LinearFitPredictor q;
  q.add(kT0, 1.0, 1.0);
  q.add(kT0 + 30.0, 2.0, 1.0);
  q.add(kT0 + 60.0, 6.0, 1.0);  // span 60 s < min_fit_span_s: mean of 1, 2, 6
  assert_near(q.predict(kT0 + 3600.0).bias_m, 3.0, 1e-12);
  // Single sample: that value.
  LinearFitPredictor r;
  r.add(kT0, 7.0, 1.0);
  assert_near(r.predict(kT0 + 60.0).bias_m, 7.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Jumps

// A 1 ms step (299792.458 m) in a 200 m clock with +-0.5 m of ripple is detected once, at the
// right epoch and size; the history restarts there, and the next prediction is the new level.
static void test_jump_detection(void **) {
  auto value = [](int i) {
    return 200.0 + 0.5 * std::sin(0.7 * i) + (i >= 50 ? kMillisecond_m : 0);
  };
  EndpointPredictor e;
  MeanPredictor m;
  for (int i = 0; i < 100; ++i) {
    const ClockPredictor::AddResult re = e.add(kT0 + 30.0 * i, value(i), 1.0);
    const ClockPredictor::AddResult rm = m.add(kT0 + 30.0 * i, value(i), 1.0);
    const int expect = static_cast<int>(i == 50 ? ClockPredictor::AddResult::Jump
                                                : ClockPredictor::AddResult::Accepted);
    assert_int_equal(static_cast<int>(re), expect);
    assert_int_equal(static_cast<int>(rm), expect);
    if (i == 50) {
      assert_int_equal(static_cast<int>(m.history().size()), 1);
      assert_near(e.predict(kT0 + 30.0 * 51).bias_m, value(50), 1e-9);
      assert_near(m.predict(kT0 + 30.0 * 51).bias_m, value(50), 1e-9);
    }
  }
  for (const ClockPredictor *p :
       {static_cast<ClockPredictor *>(&e), static_cast<ClockPredictor *>(&m)}) {
    assert_int_equal(static_cast<int>(p->jumps().size()), 1);
    assert_near(p->jumps()[0].size, kMillisecond_m, 2.0);
    assert_true(p->jumps()[0].time == kT0 + 30.0 * 50);
    assert_int_equal(static_cast<int>(p->jumps()[0].index), 50);
  }
  // After the step the mean is over the new level only.
  assert_near(m.predict(kT0 + 30.0 * 100).bias_m, 200.0 + kMillisecond_m, 0.5);
  // With a threshold above 1 ms the step goes unnoticed (and would poison the history): the
  // threshold must sit between the clock's wander and the step size, as the default does.
  ClockPredictorConfig cfg;
  cfg.jump_threshold_m = 1e9;
  EndpointPredictor none(cfg);
  for (int i = 0; i < 100; ++i) none.add(kT0 + 30.0 * i, value(i), 1.0);
  assert_int_equal(static_cast<int>(none.jumps().size()), 0);
}

// remove_jumps gives back the continuous clock: with the step a whole millisecond, it is
// removed exactly and the ADEV table equals the one without the step.
static void test_remove_jumps(void **) {
  std::mt19937 g(11);
  const std::vector<double> x = integrate(white(2000, 1e-11, g), 30.0);  // seconds
  std::vector<double> stepped = x;
  for (size_t i = 1200; i < stepped.size(); ++i) stepped[i] += 1e-3;
  stepped[700] = kNaN;  // a gap elsewhere does not matter
  std::vector<double> gap = x;
  gap[700] = kNaN;
  std::vector<ClockJump> j;
  const double thr = 1000.0 / kSpeedOfLight_mps;
  const std::vector<double> fixed = remove_jumps(stepped, thr, 1e-3, &j);
  assert_int_equal(static_cast<int>(j.size()), 1);
  assert_int_equal(static_cast<int>(j[0].index), 1200);
  assert_near(j[0].size, 1e-3, 0.0);
  const StabilityTable a = stability_table(gap, 30.0), b = stability_table(fixed, 30.0);
  const StabilityTable c = stability_table(stepped, 30.0);
  for (size_t k = 0; k < a.points.size(); ++k) {
    assert_near(b.points[k].adev, a.points[k].adev, 1e-9 * a.points[k].adev);
    assert_near(b.points[k].mdev, a.points[k].mdev, 1e-9 * a.points[k].mdev);
    assert_true(c.points[k].adev > 100.0 * a.points[k].adev);  // the step would dominate
  }
  // Without a quantum the step is the difference less the clock's motion (median increment).
  std::vector<double> ramp(100);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = 2.0 * i + (i >= 40 ? 5000.0 : 0.0);
  std::vector<ClockJump> j2;
  const std::vector<double> r = remove_jumps(ramp, 1000.0, 0.0, &j2);
  assert_int_equal(static_cast<int>(j2.size()), 1);
  assert_near(j2[0].size, 5000.0, 1e-9);
  assert_near(r[99], 198.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Uncertainty growth

// sigma(age) never decreases: default model, a measured white-FM table (where
// sigma_x = tau ADEV = sigma sqrt(tau tau0) exactly, interpolation included), and a table with
// a falling tail (noisy long-tau points), which the running maximum keeps from shrinking.
static void test_sigma_growth(void **) {
  const double s = 1e-11;
  std::vector<std::pair<double, double>> wfm;
  for (double tau = 1; tau <= 1e4; tau *= 2) wfm.push_back({tau, s / std::sqrt(tau)});
  const TimePredictionModel mw(wfm);
  assert_true(mw.measured());
  for (double tau : {1.0, 3.0, 100.0, 777.0, 8192.0, 1e5})
    assert_near(mw.sigma_x_s(tau), s * std::sqrt(tau), 1e-9 * s * std::sqrt(tau));
  const TimePredictionModel def;
  assert_false(def.measured());
  assert_near(def.sigma_x_m(3600.0), 3600.0 * 1e-12 * kSpeedOfLight_mps, 1e-9);
  const TimePredictionModel bad({{30, 1e-10}, {60, 5e-11}, {120, 2e-11}, {240, 1e-12}});
  for (const TimePredictionModel *mdl : {&mw, &def, &bad}) {
    EndpointPredictor p;
    p.set_stability(*mdl);
    p.add(kT0, 0.0, 1.0);
    double last = 0.0;
    for (double age = 0.1; age < 1e6; age *= 1.3) {
      const double sg = p.predict(kT0 + age).sigma_m;
      assert_true(sg >= last);
      last = sg;
    }
    assert_true(last > 1.0);
  }
  // set_stability from a table.
  StabilityTable t;
  t.points.push_back({1, 30.0, 1e-10, 10, kNaN, 0, kNaN});
  MeanPredictor m;
  m.set_stability(t);
  assert_near(m.stability().sigma_x_s(30.0), 3e-9, 1e-20);
}

// ---------------------------------------------------------------------------------------------
// Series and backtest

// On pure synthetic noises the backtest ranks the predictors as the theory says (checked on 5
// seeds beforehand, all horizons): white PM -> mean, white FM -> endpoint, RW FM -> line.
static void test_backtest(void **) {
  std::mt19937 g(5);
  const size_t n = 2880;
  const std::vector<double> w = white(n, 1.0, g);
  std::vector<double> wfm(n), rw(n);
  double a = 0, b = 0;
  for (size_t i = 0; i < n; ++i) {
    a += w[i];
    b += a;
    wfm[i] = a;
    rw[i] = b;
  }
  const std::vector<std::pair<std::vector<double>, std::string>> cases = {
      {w, "mean"}, {wfm, "endpoint"}, {rw, "linear"}};
  for (const auto &c : cases) {
    ClockSeries s;
    s.t0 = kT0;
    s.tau0_s = 30.0;
    s.bias_m = c.first;
    EndpointPredictor e;
    MeanPredictor m;
    LinearFitPredictor l;
    const BacktestResult r = backtest(s, {60.0, 900.0, 3600.0, 45.0}, {&e, &m, &l}, 600.0, 1.0);
    assert_int_equal(static_cast<int>(r.names.size()), 3);
    for (size_t h = 0; h < 3; ++h) {
      assert_string_equal(r.names[static_cast<size_t>(r.best_at(h))].c_str(), c.second.c_str());
      // anchors after the 10 min warm-up whose horizon stays inside the series
      assert_int_equal(r.cells[0][h].n,
                       static_cast<long>(n) - 20 - static_cast<long>(r.horizons_s[h] / 30.0));
    }
    assert_int_equal(r.cells[0][3].n, 0);  // 45 s is not a multiple of tau0
    assert_int_equal(r.best_at(3), -1);
  }
  // Endpoint on white PM of unit sigma: error = difference of two samples, rms sqrt(2).
  ClockSeries s;
  s.t0 = kT0;
  s.tau0_s = 30.0;
  s.bias_m = w;
  EndpointPredictor e;
  const BacktestResult r = backtest(s, {300.0}, {&e}, 600.0);
  // Errors of anchors 10 samples apart share a sample (correlation -1/2, of the squares 1/4),
  // so the mean square has relative variance (2/n)(1 + 2/4); the rms half that relative sd.
  const double ne = static_cast<double>(r.cells[0][0].n);
  assert_near(r.cells[0][0].rms_m, std::sqrt(2.0),
              4.0 * std::sqrt(2.0) * 0.5 * std::sqrt(3.0 / ne));
}

static void test_series_and_csv(void **) {
  // Gridding with a missing epoch and an automatically found tau0.
  std::vector<ClockSample> v;
  for (int i : {0, 1, 2, 4, 5}) v.push_back({kT0 + 30.0 * i + 0.001, 10.0 + i, kNaN});
  const ClockSeries s = make_series(v);
  assert_near(s.tau0_s, 30.0, 1e-9);
  assert_int_equal(static_cast<int>(s.bias_m.size()), 6);
  assert_true(std::isnan(s.bias_m[3]));
  assert_near(s.bias_m[5], 15.0, 0.0);
  assert_int_equal(static_cast<int>(s.valid_count()), 5);
  assert_near(s.seconds()[1], 11.0 / kSpeedOfLight_mps, 1e-20);
  // apvt-solve CSV: FULL rows with a clock value only.
  char path[] = "/tmp/apvt_test_clock_XXXXXX";
  const int fd = mkstemp(path);
  assert_true(fd >= 0);
  close(fd);
  {
    std::ofstream o(path);
    o << "week,tow_s,x_m,y_m,z_m,lat_deg,lon_deg,height_m,clock_bias_m,mode,n_sats\n"
         "1306,345600.000,1,2,3,0,0,0,204.25,FULL,7\n"
         "1306,345630.000,1,2,3,0,0,0,199.5,CLOCK,7\n"
         "1306,345660.000,,,,,,,,NONE,0\n"
         "1306,345690.000,1,2,3,0,0,0,201.0,FULL,7\n";
  }
  std::vector<ClockSample> got;
  std::string err;
  assert_true(read_solution_clock(path, got, err));
  assert_int_equal(static_cast<int>(got.size()), 2);
  assert_near(got[1].bias_m, 201.0, 0.0);
  assert_near(got[1].t.tow_s, 345690.0, 0.0);
  std::remove(path);
  assert_false(read_solution_clock("/nonexistent/x.csv", got, err));
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_adev_white_fm), cmocka_unit_test(test_white_pm_slopes),
      cmocka_unit_test(test_gaps),          cmocka_unit_test(test_b1_theory),
      cmocka_unit_test(test_identify),      cmocka_unit_test(test_predictor_choice),
      cmocka_unit_test(test_endpoint),      cmocka_unit_test(test_mean),
      cmocka_unit_test(test_linear),        cmocka_unit_test(test_jump_detection),
      cmocka_unit_test(test_remove_jumps),  cmocka_unit_test(test_sigma_growth),
      cmocka_unit_test(test_backtest),      cmocka_unit_test(test_series_and_csv),
      cmocka_unit_test(test_edf_values),
      cmocka_unit_test(test_frequency_offset),
      cmocka_unit_test(test_predictor_follows_rate)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
