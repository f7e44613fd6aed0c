// Which signal of a satellite is measured and what the range model made of it: the pieces
// the solver and the carrier-phase aiding (smoothing, displacement) share, so that both work
// on the same code of the same satellite.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gnss/types.hpp"

namespace apvt {

/// Systems in use and their code priority: the first code present with a valid value is used.
struct SignalSelection {
  bool use_gps = true;
  bool use_bds = true;
  std::vector<std::string> gps_codes{"C1C", "C1W"};
  std::vector<std::string> bds_codes{"C2I", "C2Q", "C2X"};
};

/// Solver slot of a system (0 GPS, 1 BDS), -1 when the selection does not use it.
int system_slot(Sys sys, const SignalSelection &sel);

/// The first code of the system's priority list with a usable pseudorange, or nullptr.
const char *select_code(const SatObs &so, const SignalSelection &sel, double &pseudorange_m);

/// Per satellite: what the solver did with it, for logs, the integrity report and the
/// carrier-phase aiding.
struct SatUse {
  SatId sat;
  std::array<char, 4> code{0, 0, 0, 0};  ///< the signal used ("C1C"), NUL-terminated
  double pseudorange_m = kNaN;
  double azimuth_rad = kNaN, elevation_rad = kNaN;
  double sin_elevation = kNaN;  ///< from the line of sight, for the weights that use it
  double iono_m = 0, tropo_m = 0;
  /// Satellite at transmission, rotated into the reception-time frame, and its clock x c
  /// (with the signal's group delay): what the range was predicted from, so that carrier
  /// differences between epochs can be modelled consistently (CarrierDisplacement).
  Eigen::Vector3d sat_position_m = Eigen::Vector3d::Zero();
  double sat_clock_m = kNaN;
  /// The orbit as evaluated at transmission (ECEF of that instant, not rotated) with the
  /// clock drift: the range rate needs the same state, and would otherwise evaluate the
  /// ephemeris a second time. NaN drift: not evaluated.
  Eigen::Vector3d sat_tx_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_tx_velocity_mps = Eigen::Vector3d::Zero();
  double sat_clock_drift_sps = kNaN;
  double residual_m = kNaN;  ///< post-fit, metres
  double sigma_m = kNaN;
  bool used = false;
  const char *reject = "";  ///< why not used ("no ephemeris", "elevation", ...)
};

}  // namespace apvt
