// Receiver velocity and clock drift from Doppler: the range rate of every satellite used in
// the position fix, -lambda D = u . (v_s - v) + d - c dts_dot (+ the Earth's rotation during
// the flight), with u the unit line of sight, v the receiver's ECEF velocity and d = c x the
// receiver clock's drift, all four by weighted least squares in one step (the model is linear
// in them). Where the satellites are too few, the aiding completes it as it does the position:
// the clock model's drift (an atomic standard's is its frequency offset, known) and the
// barometer's vertical rate, each a pseudo-observation with its sigma.
#pragma once

#include <Eigen/Core>
#include <deque>

#include "gnss/types.hpp"
#include "solver/spp.hpp"

namespace apvt {

/// What the aiding knows of the rates (NaN: unknown).
struct VelocityAid {
  double drift_mps = kNaN, drift_sigma_mps = kNaN;      ///< c x clock drift, predicted
  double up_rate_mps = kNaN, up_rate_sigma_mps = kNaN;  ///< barometric vertical rate
};

struct VelocityFix {
  bool ok = false;
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Constant(kNaN);  ///< ECEF
  Eigen::Matrix3d covariance_m2ps2 = Eigen::Matrix3d::Constant(kNaN);
  double clock_drift_mps = kNaN;  ///< c x receiver clock drift
  double clock_drift_sigma_mps = kNaN;
  int n_doppler = 0;  ///< Doppler rows used
  bool drift_aided = false, up_aided = false;
  double chi2 = kNaN;
  int dof = 0;
  SatId excluded;  ///< a Doppler the residual test excluded (prn 0: none)
};

/// One satellite's Doppler as a range-rate measurement at receiver position r: y = h_v . v + d
/// with d = c x the receiver clock drift, from the satellite state the position fix evaluated
/// (u.sat_tx_*). False without Doppler, that state or the signal's frequency.
struct RangeRate {
  Eigen::Vector3d h_v = Eigen::Vector3d::Zero();
  double y_mps = kNaN;  ///< measured range rate less the satellite's motion and clock drift
  double var_m2ps2 = kNaN;
};
bool range_rate_row(const SatObs &obs, const SatUse &u, const Eigen::Vector3d &r,
                    const SppConfig &cfg, RangeRate &out);

/// The velocity at the fix sol (its position and used satellites) from the epoch's Doppler.
/// Doppler sigma: cfg.doppler_sigma_mps at 45 dB-Hz, growing as 1/sqrt(C/N0) below it (or as
/// 1/sqrt(sin el) without C/N0). The residual test and a single exclusion as the position
/// fix's (cfg.chi2_alpha). Aid rows enter when the position fix was aided, or when the Doppler
/// rows alone leave the four unknowns undetermined. Not ok without a position or with fewer
/// than four rows.
VelocityFix solve_velocity(const ObsEpoch &epoch, const Solution &sol, const SppConfig &cfg,
                           const VelocityAid *aid = nullptr);

}  // namespace apvt
