// Velocity and clock drift from Doppler (solver/velocity.hpp) against an independent forward
// model: each range rate is the numerical derivative of the light-time range of a moving
// receiver (written out here), plus the clock drift, minus the satellite clock's rate. The
// solver works from the analytic satellite velocity instead, so agreement is a real check.
#include <cmath>

#include "gnss/constants.hpp"
#include "normal.hpp"
#include "synthetic.hpp"
#include "solver/velocity.hpp"

using namespace apvt;
using namespace synthetic;

namespace {

const Eigen::Vector3d kVelocity(12.0, -7.5, 3.0);  // ECEF, m/s: a car on a slope
const double kDrift_mps = 0.37;

// Range from the receiver at r (time of reception t), with the light time and the Earth's
// rotation during it.
double range_at(const Ephemeris &e, const GpsTime &t, const Eigen::Vector3d &r) {
  double tau = 0.075;
  SatState st;
  Eigen::Vector3d s;
  for (int i = 0; i < 10; ++i) {
    sat_state(e, t - tau, st);
    const double a = kOmegaE * tau;
    s << std::cos(a) * st.position_m.x() + std::sin(a) * st.position_m.y(),
        -std::sin(a) * st.position_m.x() + std::cos(a) * st.position_m.y(), st.position_m.z();
    tau = (s - r).norm() / kC;
  }
  return (s - r).norm();
}

// The Doppler [Hz] a receiver at kTruth moving at kVelocity with kDrift_mps measures.
double doppler_hz(const Ephemeris &e, const GpsTime &t) {
  const double h = 0.5;
  const double rr = (range_at(e, t + h, kTruth + h * kVelocity) -
                     range_at(e, t - h, kTruth - h * kVelocity)) /
                    (2 * h);
  SatState a, b;
  sat_state(e, t + h - 0.075, a);
  sat_state(e, t - h - 0.075, b);
  const double sat_clock_rate = kC * (a.clock_s - b.clock_s) / (2 * h);
  const double f = e.sat.sys == Sys::GPS ? kFreqGpsL1_hz : kFreqBdsB1I_hz;
  return -(rr + kDrift_mps - sat_clock_rate) / (kC / f);
}

Scenario moving() {
  Scenario sc = make(true);
  for (SatObs &so : sc.epoch.sats) {
    const Ephemeris *e = sc.nav.ephemerides.select(so.sat, sc.epoch.time);
    ObsValue d;
    std::strcpy(d.code.data(), so.sat.sys == Sys::GPS ? "D1C" : "D2I");
    d.value = doppler_hz(*e, sc.epoch.time);
    so.values.push_back(d);
  }
  return sc;
}

void full_geometry(void **) {
  Scenario sc = moving();
  const Solution sol = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(static_cast<int>(sol.mode), static_cast<int>(SolutionMode::Full));
  const VelocityFix v = solve_velocity(sc.epoch, sol, sc.cfg);
  assert_true(v.ok);
  print_message("velocity error %.2g m/s, drift error %.2g m/s from %d Dopplers\n",
                (v.velocity_mps - kVelocity).norm(), v.clock_drift_mps - kDrift_mps, v.n_doppler);
  assert_true((v.velocity_mps - kVelocity).norm() < 5e-4);
  assert_near(v.clock_drift_mps, kDrift_mps, 5e-4);
  assert_false(v.drift_aided || v.up_aided);
  assert_true(v.dof == v.n_doppler - 4 && v.n_doppler >= 8);
  assert_true(v.covariance_m2ps2(0, 0) > 0 && v.clock_drift_sigma_mps > 0);
}

void a_faulty_doppler_is_excluded(void **) {
  Scenario sc = moving();
  // 5 m/s off on one satellite: a carrier loop that slipped.
  SatId bad = sc.epoch.sats[2].sat;
  for (ObsValue &o : sc.epoch.sats[2].values)
    if (o.code[0] == 'D') o.value += 5.0 / (kC / kFreqGpsL1_hz);
  const Solution sol = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  const VelocityFix v = solve_velocity(sc.epoch, sol, sc.cfg);
  assert_true(v.ok);
  assert_true(v.excluded == bad);
  assert_true((v.velocity_mps - kVelocity).norm() < 5e-4);
}

// A Doppler no receiver can measure (1e256 Hz, finite: found by fuzz_solve, where it
// overflowed the filter's state to a fix with a NaN position) is no measurement at all.
void an_impossible_doppler_is_not_a_row(void **) {
  Scenario sc = moving();
  for (ObsValue &o : sc.epoch.sats[1].values)
    if (o.code[0] == 'D') o.value = -1.31e256;
  const Solution sol = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  const VelocityFix v = solve_velocity(sc.epoch, sol, sc.cfg);
  assert_true(v.ok);
  assert_int_equal(v.n_doppler, sol.n_sats - 1);
  assert_true((v.velocity_mps - kVelocity).norm() < 5e-4);
}

void two_satellites_with_the_aids(void **) {
  Scenario sc = moving();
  Solution sol = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  // Keep two satellites of different azimuth; the position fix is aided.
  int kept = 0;
  for (SatUse &u : sol.sats)
    if (u.used && u.sat.sys == Sys::GPS && kept < 2 &&
        (kept == 0 || std::fabs(std::remainder(u.azimuth_rad - sol.sats[0].azimuth_rad, 2 * M_PI)) > 1.0)) {
      ++kept;
    } else {
      u.used = false;
    }
  assert_int_equal(kept, 2);
  sol.mode = SolutionMode::ClockBaro;
  // Without the aids: two Dopplers cannot give four unknowns.
  assert_false(solve_velocity(sc.epoch, sol, sc.cfg).ok);
  VelocityAid aid;
  aid.drift_mps = kDrift_mps;
  aid.drift_sigma_mps = 0.003;  // an atomic clock's drift is known
  const Eigen::Matrix3d R = enu_rotation(geodetic_from_ecef(kTruth));
  aid.up_rate_mps = (R * kVelocity).z();
  aid.up_rate_sigma_mps = 0.05;
  const VelocityFix v = solve_velocity(sc.epoch, sol, sc.cfg, &aid);
  assert_true(v.ok && v.drift_aided && v.up_aided);
  assert_int_equal(v.n_doppler, 2);
  const Eigen::Vector3d err = R * (v.velocity_mps - kVelocity);
  print_message("two satellites + drift + barometric rate: E/N/U error %.2g %.2g %.2g m/s\n",
                err.x(), err.y(), err.z());
  assert_true(err.norm() < 1e-3);
}

// The barometer's rate: a 1 Hz sensor in a lift going up at 2 m/s, 2 Pa of noise.
void barometric_vertical_rate(void **) {
  std::deque<MetSample> s;
  Normal n(5);
  for (int k = 0; k < 20; ++k) {
    MetSample m;
    m.time = kT + k;
    const double h = 100.0 + 2.0 * k;
    m.temperature_k = 288.15;
    m.pressure_pa = hypsometric_pressure_pa(h, 288.15, 101325.0, 288.15, 0.0) + 2.0 * n();
    s.push_back(m);
  }
  const BaroRate r = baro_vertical_rate(s, kT + 19, 5.0);
  print_message("barometric rate %.3f +- %.3f m/s (true 2)\n", r.rate_mps, r.sigma_mps);
  assert_true(std::fabs(r.rate_mps - 2.0) < 4 * r.sigma_mps + 0.02);
  assert_true(r.sigma_mps > 0.01 && r.sigma_mps < 0.3);
  // A station's file every 5 min: the window stretches to its last three samples.
  std::deque<MetSample> sparse;
  for (int k = 0; k < 4; ++k) {
    MetSample m = s[0];
    m.time = kT + 300.0 * k;
    sparse.push_back(m);
  }
  const BaroRate q = baro_vertical_rate(sparse, kT + 950.0, 5.0);
  assert_true(std::isfinite(q.rate_mps) && std::fabs(q.rate_mps) < 1e-6);
  // Too few samples: nothing.
  assert_true(std::isnan(baro_vertical_rate(std::deque<MetSample>(s.begin(), s.begin() + 2), kT + 1, 5.0).rate_mps));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(full_geometry),
      cmocka_unit_test(a_faulty_doppler_is_excluded),
      cmocka_unit_test(an_impossible_doppler_is_not_a_row),
      cmocka_unit_test(two_satellites_with_the_aids),
      cmocka_unit_test(barometric_vertical_rate),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
