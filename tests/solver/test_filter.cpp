// The filter estimator (solver/filter.hpp): its Kalman update against a 1-D case worked by
// hand, the clock process noise against the h-coefficients it comes from (and the fit of
// those to Allan deviations), and the covariance's consistency (NEES) over simulated runs.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "normal.hpp"
#include "synthetic.hpp"
#include "gnss/geodesy.hpp"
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

// A rubidium-like clock, given (not measured), with the dynamics of the test.
FilterConfig given_clock(Dynamics dynamics) {
  FilterConfig fc;
  fc.dynamics = dynamics;
  fc.clock_h0 = 2e-20;
  fc.clock_h_2 = 1e-30;
  return fc;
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
    FilterConfig fc = given_clock(Dynamics::Static);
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

// Receiver noise on an epoch with carrier (add_carrier): 0.5 m on each code, 1 cm on each
// carrier (in L1 cycles), drawn satellite by satellite.
void add_noise(ObsEpoch &ep, std::mt19937_64 &rng, std::normal_distribution<double> &n01) {
  for (SatObs &so : ep.sats) {
    so.values[0].value += 0.5 * n01(rng);
    so.values[1].value += 0.01 * n01(rng) / 0.19;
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
  FilterConfig fc = given_clock(Dynamics::Vehicle);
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
    add_noise(sc.epoch, rng, n01);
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
  FilterConfig fc = given_clock(Dynamics::Static);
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

// Moves a receiver at kTruth by d [m, ECEF] in an epoch's code and carrier: each range changes
// by -los.d (exact to |d|^2 / range, a micrometre here).
void displace(ObsEpoch &ep, const NavContext &nav, const SppConfig &cfg, const Eigen::Vector3d &d) {
  Solution probe;
  const std::vector<RangeRow> rows = range_rows(ep, nav, cfg, kTruth, nullptr, probe);
  const double lambda_m = kSpeedOfLight_mps / 1575.42e6;
  for (const RangeRow &r : rows)
    for (SatObs &so : ep.sats)
      if (so.sat == probe.sats[r.use_index].sat)
        for (ObsValue &v : so.values)
          v.value -= r.los.dot(d) / (v.code[0] == 'L' ? lambda_m : 1.0);
}

// A barometer sample at the receiver's height: 1013.25 hPa at the USNO marker's level, 5 C.
MetSample baro_at(const GpsTime &t) {
  MetSample m;
  m.time = t;
  m.pressure_pa = 101325.0;
  m.temperature_k = 278.15;
  return m;
}

// Vehicle dynamics on a parked receiver: two satellites after 20 epochs, a barometer every
// epoch. Between 30-s epochs a 10 m^2/s^3 vehicle can be ~300 m away across the two lines of
// sight; standing still, it is not. With the standstill hypothesis the filter must find that
// (flag), hold the fix to the metre and stay consistent (NEES); without it the same run's
// 2-satellite fixes are loose by tens of metres.
void standstill_holds_a_parked_receiver(void **) {
  for (const bool standstill : {true, false}) {
    std::mt19937_64 rng(17);
    std::normal_distribution<double> n01;
    FilterConfig fc = given_clock(Dynamics::Vehicle);
    fc.standstill = standstill;
    Scenario base = make(false);
    NavFilter f(fc, base.cfg);
    double sum = 0, worst_m = 0, hpl_m = 0;
    int count = 0, flagged = 0;
    for (int k = 0; k < 60; ++k) {
      Scenario sc = make(false, 0.0, kT + 30.0 * k);
      add_carrier(sc.epoch);
      add_noise(sc.epoch, rng, n01);
      const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
      if (k >= 20) keep_two_highest(sc.epoch, sc.nav);
      f.add_baro(baro_at(sc.epoch.time));
      Solution out;
      assert_true(f.step(sc.epoch, sc.nav, nullptr, snap, out));
      if (k > 0 && (out.flags & kFlagStandstill)) ++flagged;
      if (k < 25) continue;
      assert_int_equal(out.n_sats, 2);
      const Eigen::Vector3d e = out.position_m - kTruth;
      worst_m = std::max(worst_m, e.norm());
      hpl_m = std::max(hpl_m, out.hpl_m);
      sum += e.dot(out.covariance_m2.ldlt().solve(e));
      ++count;
    }
    print_message("standstill %d: flagged %d of 59, worst 2-satellite error %.2f m, largest HPL "
                  "%.1f m, NEES %.2f\n",
                  standstill, flagged, worst_m, hpl_m, sum / count);
    if (standstill) {
      assert_int_equal(flagged, 59);
      assert_true(worst_m < 1.5);
      assert_true(sum / count < 6.0);
    } else {
      assert_int_equal(flagged, 0);
      assert_true(hpl_m > 40.0);  // the alert limit: the fixes are not valid, and say so
    }
  }
}

// The hypothesis must not hold a receiver that moves: from epoch 20 on it drives east at
// 10 m/s (vehicle dynamics, eight and more satellites, carrier). No epoch of the drive may be
// flagged standing still, and its fixes follow it; when it stops again, the flag comes back.
void standstill_rejected_when_moving(void **) {
  std::mt19937_64 rng(19);
  std::normal_distribution<double> n01;
  FilterConfig fc = given_clock(Dynamics::Vehicle);
  Scenario base = make(false);
  NavFilter f(fc, base.cfg);
  const Eigen::Matrix3d R = enu_rotation(geodetic_from_ecef(kTruth));
  const Eigen::Vector3d east = R.row(0).transpose();
  for (int k = 0; k < 60; ++k) {
    Scenario sc = make(false, 0.0, kT + 30.0 * k);
    add_carrier(sc.epoch);
    add_noise(sc.epoch, rng, n01);
    // Drives for 20 epochs (6 km), then stands at the end.
    const double along_m = 300.0 * std::clamp(k - 20, 0, 20);
    const Eigen::Vector3d d = east * along_m;
    displace(sc.epoch, sc.nav, sc.cfg, d);
    const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth + d);
    Solution out;
    assert_true(f.step(sc.epoch, sc.nav, nullptr, snap, out));
    const bool still = (out.flags & kFlagStandstill) != 0;
    if (k >= 21 && k <= 40) assert_false(still);
    if (k >= 44 || (k >= 2 && k < 20)) assert_true(still);
    if (k >= 22) assert_true((out.position_m - (kTruth + d)).norm() < 3.0);
  }
}

// The ionosphere model's error is shared by the whole sky: here every satellite's delay is the
// broadcast model's times 1 + e, e = +-1 sigma of the model's stated accuracy
// (SppConfig::iono_error_ratio), on code and (advanced) carrier. Independent per-satellite biases
// cannot tell it from the height and clock; one shared state can, in the open phase, from the
// spread of the delays with elevation. The 2-satellite phase's height must then be kept clear
// of it, with the covariance consistent (NEES) and no height beyond its protection level.
void common_ionosphere_error_is_carried(void **) {
  for (const Dynamics dyn : {Dynamics::Static, Dynamics::Vehicle}) {
    std::mt19937_64 rng(23);
    std::normal_distribution<double> n01;
    double sum = 0, sum_u = 0;
    long count = 0;
    int beyond = 0;
    for (int run = 0; run < 20; ++run) {
      FilterConfig fc = given_clock(dyn);
      Scenario base = make(false);
      base.cfg.iono = IonoModel::Klobuchar;
      NavFilter f(fc, base.cfg);
      const double e_iono = base.cfg.iono_error_ratio * (run % 2 ? 1.0 : -1.0);
      for (int k = 0; k < 80; ++k) {
        Scenario sc = make(false, 0.0, kT + 30.0 * k);
        sc.cfg.iono = IonoModel::Klobuchar;
        // The day's broadcast coefficients (USNO, 2005-01-20): metres of slant delay at L1.
        sc.nav.gps_iono.alpha = {0.1490e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06};
        sc.nav.gps_iono.beta = {0.1249e+06, -0.1311e+06, 0.0, -0.6554e+05};
        sc.nav.gps_iono.valid = true;
        add_carrier(sc.epoch);
        Solution probe;
        const std::vector<RangeRow> rows =
            range_rows(sc.epoch, sc.nav, sc.cfg, kTruth, nullptr, probe);
        const double lambda_m = kSpeedOfLight_mps / 1575.42e6;
        for (const RangeRow &r : rows)
          for (SatObs &so : sc.epoch.sats)
            if (so.sat == probe.sats[r.use_index].sat) {
              const double iono = (1.0 + e_iono) * probe.sats[r.use_index].iono_m;
              so.values[0].value += iono + std::sqrt(r.noise_var_m2) * n01(rng);
              so.values[1].value += (-iono + 0.01 * n01(rng)) / lambda_m;
            }
        const Solution snap = solve_spp(sc.epoch, sc.nav, sc.cfg, kTruth);
        if (k >= 40) keep_two_highest(sc.epoch, sc.nav);
        f.add_baro(baro_at(sc.epoch.time));
        Solution out;
        if (!f.step(sc.epoch, sc.nav, nullptr, snap, out)) continue;
        if (k < 45) continue;
        const Eigen::Vector3d e = out.position_m - kTruth;
        const Eigen::Matrix3d R = enu_rotation(geodetic_from_ecef(kTruth));
        const double u = (R * e)(2);
        sum_u += std::fabs(u);
        if (std::fabs(u) > out.vpl_m) ++beyond;
        sum += e.dot(out.covariance_m2.ldlt().solve(e));
        ++count;
      }
    }
    print_message("%s: 2-satellite NEES with a common ionosphere error %.2f, mean |U| %.2f m, "
                  "%d beyond VPL, over %ld epochs\n",
                  dynamics_name(dyn), sum / count, sum_u / count, beyond, count);
    // Without the state (per-satellite biases only) the static run gave 1.87 m: the shared
    // error went into the height.
    assert_true(count > 500);
    assert_true(sum_u / count < 0.7);
    assert_true(sum / count < 6.0);
    assert_int_equal(beyond, 0);
  }
}

// The filter's weather model comes from the measured drift curve the snapshot's altimeter uses
// (the paper's Table 3), not from a constant: its drift sigma after a calibration must
// reproduce the curve (the earlier constants, 2.8 m/h and 1e-4 m^2/s, gave 0.75 m at 15 min
// and 3.0 m at 60 min against 1.54 and 4.97).
void weather_model_from_table3(void **) {
  const std::vector<BaroSigmaPoint> t3 = paper_table3_sigma();
  const WeatherDrift w = weather_drift_from(t3);
  print_message("weather drift: tendency %.2f m/h, random walk %.2e m^2/s\n",
                w.rate_sigma_mps * 3600.0, w.bias_psd_m2ps);
  assert_true(t3.size() >= 4);
  for (const BaroSigmaPoint &p : t3) {
    const double model_m = std::sqrt(w.rate_sigma_mps * w.rate_sigma_mps * p.age_s * p.age_s +
                                     w.bias_psd_m2ps * p.age_s);
    assert_true(std::fabs(model_m / p.sigma_m - 1.0) < 0.1);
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
      cmocka_unit_test(standstill_holds_a_parked_receiver),
      cmocka_unit_test(standstill_rejected_when_moving),
      cmocka_unit_test(common_ionosphere_error_is_carried),
      cmocka_unit_test(weather_model_from_table3),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
