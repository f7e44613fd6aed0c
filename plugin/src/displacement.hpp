// Receiver displacement between epochs from time-differenced carrier phase (TDCP). The
// barometer's weather drift can only be told from real vertical motion by an independent
// measure of that motion; code heights are metres noisy, carrier differences millimetres.
// Summed over a continuous chain of epochs they give the receiver's height change over the
// last hour to a few decimetres, which is what separates the pressure trend of the weather
// from the receiver climbing or descending (see BaroAltimeter, drift).
#pragma once

#include <Eigen/Core>
#include <map>

#include "gnss_types.hpp"

namespace apvt {

struct Solution;
struct SppConfig;

struct DisplacementConfig {
  double max_gap_s = 120.0;     ///< longer between epochs: the chain breaks
  double max_residual_m = 0.1;  ///< per satellite after the fit; more is a slip (>= 1 cycle)
  int min_sats = 5;             ///< one more than the unknowns, so a slip can be seen
};

class CarrierDisplacement {
 public:
  explicit CarrierDisplacement(const DisplacementConfig &cfg = DisplacementConfig()) : cfg_(cfg) {}
  /// Feeds one epoch with its solution (satellite positions, clocks and corrections as the
  /// solver modelled them). Returns true and the receiver displacement [m, ECEF] since the
  /// previous fed epoch when enough satellites kept lock on both; false breaks the chain.
  bool update(const ObsEpoch &epoch, const Solution &sol, const SppConfig &spp,
              Eigen::Vector3d &delta_m);
  void reset() { have_prev_ = false; }

 private:
  struct Sat {
    double carrier_m;
    Eigen::Vector3d position_m;
    double clock_m, iono_m, tropo_m;
  };
  DisplacementConfig cfg_;
  bool have_prev_ = false;
  GpsTime prev_time_;
  Eigen::Vector3d prev_rx_m_ = Eigen::Vector3d::Zero();
  std::map<SatId, Sat> prev_;
};

}  // namespace apvt
