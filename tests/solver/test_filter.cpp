// The filter estimator (solver/filter.hpp): its Kalman update against a 1-D case worked by
// hand, the clock process noise against the h-coefficients it comes from (and the fit of
// those to Allan deviations), and the covariance's consistency (NEES) over simulated runs.
#include <cmath>
#include <cstring>
#include <random>

#include "normal.hpp"
#include "synthetic.hpp"
#include "solver/filter.hpp"

using namespace apvt;
using namespace synthetic;

namespace {

// x = 0, P = 4; measure z = 1 with R = 1: S = 5, K = 0.8, x = 0.8, P = (1-K)^2 4 + K^2 1 = 0.8.
// Then a random walk q = 0.5 for 2 s: P = 1.8; measure z = 2, R = 1: K = 1.8 / 2.8,
// x = 0.8 + K 1.2 = 1.57142857, P = 1.8 / 2.8 = 0.64285714.
void one_dimensional_by_hand(void **) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  Eigen::MatrixXd P = Eigen::MatrixXd::Constant(1, 1, 4.0);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Ones(1, 1);
  Eigen::MatrixXd K = kalman_update(x, P, H, Eigen::VectorXd::Constant(1, 1.0 - x(0)),
                                    Eigen::VectorXd::Constant(1, 1.0));
  assert_near(K(0, 0), 0.8, 1e-12);
  assert_near(x(0), 0.8, 1e-12);
  assert_near(P(0, 0), 0.8, 1e-12);
  P(0, 0) += 0.5 * 2.0;
  K = kalman_update(x, P, H, Eigen::VectorXd::Constant(1, 2.0 - x(0)),
                    Eigen::VectorXd::Constant(1, 1.0));
  assert_near(K(0, 0), 1.8 / 2.8, 1e-12);
  assert_near(x(0), 0.8 + 1.2 * 1.8 / 2.8, 1e-12);
  assert_near(P(0, 0), 1.8 / 2.8, 1e-12);
}

// The two-state clock driven by clock_process_noise must show the Allan variance the
// h-coefficients give: AVAR(tau) = h0 / (2 tau) + (2 pi^2 / 3) h_2 tau.
void process_noise_from_h(void **) {
  ClockH h;
  h.h0 = 2e-20;
  h.h_1 = 0;
  h.h_2 = 4e-23;  // an OCXO-like random walk FM, large enough to matter at 1000 s
  const double dt = 1.0;
  const Eigen::Matrix2d Q = clock_process_noise(h, dt);
  const double c2 = kSpeedOfLight_mps * kSpeedOfLight_mps;
  const double sg = 2 * M_PI * M_PI * h.h_2;
  assert_near(Q(0, 0) / c2, h.h0 / 2 * dt + sg * dt * dt * dt / 3, 1e-30);
  assert_near(Q(0, 1) / c2, sg * dt * dt / 2, 1e-33);
  assert_near(Q(1, 1) / c2, sg * dt, 1e-33);
  // Simulate x (seconds) with the model and measure AVAR at 1, 10, 100 and 1000 s.
  const Eigen::LLT<Eigen::Matrix2d> llt(Q / c2);
  const Eigen::Matrix2d L = llt.matrixL();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const int n = 400000;
  std::vector<double> xs(n);
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    s = Eigen::Vector2d(s(0) + s(1) * dt, s(1)) + L * Eigen::Vector2d(n01(rng), n01(rng));
    xs[i] = s(0);
  }
  for (int m : {1, 10, 100, 1000}) {
    const double tau = m * dt;
    const double expect = h.h0 / (2 * tau) + 2 * M_PI * M_PI / 3 * h.h_2 * tau;
    long terms = 0;
    const double adev = overlapping_adev(xs, dt, m, &terms);
    // The overlapping estimate's relative error at n/m independent-ish terms: 10 % is ~3
    // sigma at m = 1000 (EDF ~ 400 there).
    assert_true(std::fabs(adev * adev / expect - 1.0) < 0.12);
  }
  // And the fit recovers h0 and h_2 from the exact Allan deviations (plus a white-PM term
  // it must put aside).
  StabilityTable t;
  t.tau0_s = 1;
  for (int m = 1; m <= 4096; m *= 2) {
    StabilityPoint p;
    p.m = m;
    p.tau_s = m;
    p.adev = std::sqrt(1e-18 / (m * m) + h.h0 / (2.0 * m) + 2 * M_PI * M_PI / 3 * h.h_2 * m);
    p.n_adev = 100;
    t.points.push_back(p);
  }
  const ClockH f = fit_h_coefficients(t);
  assert_true(f.ok);
  assert_near(f.h0 / h.h0, 1.0, 1e-6);
  assert_near(f.h_2 / h.h_2, 1.0, 1e-6);
}

// NEES: a static receiver, code rows with a constant bias per satellite drawn from the bias
// variance the model assigns and white noise from its noise variance. Averaged over runs and
// epochs, e' P^-1 e of the position must be near 3 (chi-square, 3 dof): far above says the
// covariance is too small (integrity), far below too large.
void covariance_consistency(void **) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  double sum = 0;
  long count = 0;
  for (int run = 0; run < 20; ++run) {
    FilterConfig fc;
    fc.dynamics = Dynamics::Static;
    fc.clock_h0 = 2e-20;  // a rubidium-like clock, given
    fc.clock_h_2 = 1e-30;
    Scenario base = make(false);
    NavFilter f(fc, base.cfg);
    std::map<SatId, double> bias;
    for (int k = 0; k < 120; ++k) {
      Scenario sc = make(false, 0.0, kT + 10.0 * k);
      // Bias and noise variances as the model has them for each satellite here.
      Solution probe;
      const std::vector<RangeRow> rows =
          range_rows(sc.epoch, sc.nav, sc.cfg, kTruth, nullptr, probe);
      for (const RangeRow &r : rows) {
        const SatId sat = probe.sats[r.use_index].sat;
        if (!bias.count(sat)) bias[sat] = std::sqrt(r.bias_var_m2) * n01(rng);
        for (SatObs &so : sc.epoch.sats)
          if (so.sat == sat)
            so.values[0].value += bias[sat] + std::sqrt(r.noise_var_m2) * n01(rng);
      }
      const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
      Solution out;
      if (!f.step(sc.epoch, sc.nav, nullptr, snap, out)) continue;
      if (k < 5) continue;  // after the start-up
      const Eigen::Vector3d e = out.position_m - kTruth;
      sum += e.dot(out.covariance_m2.ldlt().solve(e));
      ++count;
    }
  }
  assert_true(count > 1000);
  const double nees = sum / count;
  print_message("mean NEES %.2f over %ld epochs (3 expected)\n", nees, count);
  assert_true(nees > 1.0 && nees < 6.0);
}


// Adds the carrier (L1C, cycles) to every GPS code of an epoch: the code's range less a
// constant offset per satellite, as a receiver's carrier with an arbitrary start.
void add_carrier(ObsEpoch &ep) {
  const double lambda_m = kSpeedOfLight_mps / 1575.42e6;
  for (SatObs &so : ep.sats) {
    ObsValue l;
    std::strcpy(l.code.data(), "L1C");
    l.value = (so.values[0].value - 1000.0 - 10.0 * so.sat.prn) / lambda_m;
    so.values.push_back(l);
  }
}

// A receiver clock with white phase jitter (0.5 m rms per epoch, as the ESBC receiver's):
// the clock module's Allan deviations show it as a tau^-2 term, which a fit for the
// oscillator alone would put aside as the fixes' noise. Then two satellites: every epoch's
// jitter goes into the position through the clock, and the covariance must carry it
// (NEES near 3, not far above).
void clock_jitter_is_carried(void **) {
  const double jitter_m = 0.5;
  const double sx_s = jitter_m / kSpeedOfLight_mps;
  StabilityTable t;
  t.tau0_s = 10;
  for (int m = 1; m <= 64; m *= 2) {
    StabilityPoint p;
    p.m = m;
    p.tau_s = 10.0 * m;
    p.adev = std::sqrt(3 * sx_s * sx_s / (p.tau_s * p.tau_s) + 2e-20 / (2.0 * p.tau_s));
    p.n_adev = 100;
    t.points.push_back(p);
  }
  const ClockH h = fit_h_coefficients(t);
  assert_true(h.ok);
  assert_near(h.white_pm_s2 / (sx_s * sx_s), 1.0, 1e-6);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  double sum = 0;
  long count = 0;
  for (int run = 0; run < 10; ++run) {
    FilterConfig fc;
    fc.dynamics = Dynamics::Static;
    Scenario base = make(false);
    NavFilter f(fc, base.cfg);
    f.set_clock_stability(h);
    std::map<SatId, double> bias;
    for (int k = 0; k < 100; ++k) {
      Scenario sc = make(false, 0.0, kT + 10.0 * k);
      // Biases and noise as the model has them (as in covariance_consistency), plus the jitter.
      Solution probe;
      const std::vector<RangeRow> rows =
          range_rows(sc.epoch, sc.nav, sc.cfg, kTruth, nullptr, probe);
      const double jitter = jitter_m * n01(rng);
      for (const RangeRow &r : rows) {
        const SatId sat = probe.sats[r.use_index].sat;
        if (!bias.count(sat)) bias[sat] = std::sqrt(r.bias_var_m2) * n01(rng);
        for (SatObs &so : sc.epoch.sats)
          if (so.sat == sat)
            so.values[0].value += bias[sat] + jitter + std::sqrt(r.noise_var_m2) * n01(rng);
      }
      const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
      if (k >= 20) keep_two_highest(sc.epoch, sc.nav);
      Solution out;
      if (!f.step(sc.epoch, sc.nav, nullptr, snap, out)) continue;
      if (k < 20) continue;
      // The clock was last seen at k = 19 (four and more satellites): aided fixes say how long
      // ago (they said 0 when every code update counted).
      assert_near(out.clock_age_s, 10.0 * (k - 19), 1e-9);
      if (k < 25) continue;
      assert_int_equal(out.n_sats, 2);
      const Eigen::Vector3d e = out.position_m - kTruth;
      sum += e.dot(out.covariance_m2.ldlt().solve(e));
      ++count;
    }
  }
  assert_true(count > 500);
  const double nees = sum / count;
  print_message("2-satellite NEES with clock jitter %.2f over %ld epochs (3 expected)\n", nees,
                count);
  assert_true(nees > 1.0 && nees < 6.0);
}

// A code step of 25 m on one satellite, its carrier untouched, with vehicle dynamics: the
// position is loose, so the code and carrier rows of that satellite move together and the
// step shows only in their difference. The innovation test must blame that code row (and
// pass without it), not the rows whose innovations merely look large on the diagonal.
void code_step_is_excluded(void **) {
  FilterConfig fc;
  fc.dynamics = Dynamics::Vehicle;
  fc.clock_h0 = 2e-20;
  fc.clock_h_2 = 1e-30;
  Scenario base = make(false);
  NavFilter f(fc, base.cfg);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  SatId faulty;
  for (int k = 0; k < 40; ++k) {
    Scenario sc = make(false, 0.0, kT + 30.0 * k);
    if (k == 0) faulty = sc.epoch.sats[1].sat;
    if (k >= 30)
      for (SatObs &so : sc.epoch.sats)
        if (so.sat == faulty) so.values[0].value += 25.0;
    add_carrier(sc.epoch);
    for (SatObs &so : sc.epoch.sats) {
      so.values[0].value += 0.5 * n01(rng);
      so.values[1].value += 0.01 * n01(rng) / 0.19;
    }
    const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
    Solution out;
    assert_true(f.step(sc.epoch, sc.nav, nullptr, snap, out));
    if (k < 30) continue;
    assert_false(out.flags & kFlagResidualFailed);
    bool excluded = false;
    for (const SatUse &u : out.sats)
      if (u.sat == faulty) excluded = !u.used;
    assert_true(excluded);
    assert_true((out.position_m - kTruth).norm() < 1.0);
  }
}

// The snapshot of an epoch can be wrong where the filter is not: a fault a few sigma in size
// passes a single epoch's residual test but not the filter's prediction. A filter whose own
// innovations pass keeps its state; only one that fails them starts again from the snapshot.
void consistent_filter_keeps_its_state(void **) {
  FilterConfig fc;
  fc.dynamics = Dynamics::Static;
  fc.clock_h0 = 2e-20;
  fc.clock_h_2 = 1e-30;
  Scenario base = make(false);
  NavFilter f(fc, base.cfg);
  for (int k = 0; k < 30; ++k) {
    Scenario sc = make(false, 0.0, kT + 30.0 * k);
    Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
    assert_int_equal(static_cast<int>(snap.mode), static_cast<int>(SolutionMode::Full));
    if (k >= 20) snap.position_m += Eigen::Vector3d(20.0, -15.0, 10.0);  // trusted, but wrong
    Solution out;
    assert_true(f.step(sc.epoch, sc.nav, nullptr, snap, out));
    if (k < 20) continue;
    assert_false(out.flags & kFlagResidualFailed);
    assert_true((out.position_m - kTruth).norm() < 1.0);
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(one_dimensional_by_hand),
      cmocka_unit_test(process_noise_from_h),
      cmocka_unit_test(covariance_consistency),
      cmocka_unit_test(clock_jitter_is_carried),
      cmocka_unit_test(code_step_is_excluded),
      cmocka_unit_test(consistent_filter_keeps_its_state),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
