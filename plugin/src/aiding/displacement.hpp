// Receiver displacement between epochs from time-differenced carrier phase (TDCP). The
// barometer's weather drift can only be told from real vertical motion by an independent
// measure of that motion; code heights are metres noisy, carrier differences between two
// epochs centimetres (satellite clocks). The engine uses each step to decide whether the
// receiver stood still (BaroAltimeter's drift); steps are not summed, because over an hour
// their sum wanders by metres (broadcast orbit and clock changes, ionosphere).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "gnss/signals.hpp"
#include "gnss/types.hpp"

namespace apvt {

struct DisplacementConfig {
  double max_gap_s = 120.0;  ///< longer between epochs: the chain breaks
  /// Per satellite after the fit; more is a slip of a cycle or more (a half-cycle slip,
  /// 0.095 m on L1, passes: it cannot push a step over the 0.15 m stillness limit alone).
  double max_residual_m = 0.1;
  int min_sats = 5;  ///< one more than the unknowns, so a slip can be seen
};

class CarrierDisplacement {
 public:
  explicit CarrierDisplacement(const DisplacementConfig &cfg = DisplacementConfig()) : cfg_(cfg) {}
  /// Feeds one epoch with the receiver position solved for it and the solver's range model
  /// of each satellite (its signal, satellite position, clock and corrections). Returns true and
  /// the receiver displacement [m, ECEF] since the previous fed epoch when enough satellites kept
  /// lock on both; false breaks the chain. slipped (may be null) receives the satellites
  /// excluded as slips.
  bool update(const ObsEpoch &epoch, const Eigen::Vector3d &rx_position_m,
              const std::vector<SatUse> &sats, Eigen::Vector3d &delta_m,
              std::vector<SatId> *slipped = nullptr);
  /// Every epoch, fed or not: a loss of lock flagged in between, or a power failure (RINEX
  /// epoch flag 1), must break the differences that would span it.
  void note(const ObsEpoch &epoch);
  void reset() {
    have_prev_ = false;
    prev_.clear();
  }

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
  // Sorted by satellite, the last epoch's and this one's (kept to reuse their storage: this
  // runs every epoch, and a map allocated a node per satellite).
  using Sats = std::vector<std::pair<SatId, Sat>>;
  Sats prev_, now_;
  // An update's between-epoch rows (line of sight, carrier change) and their satellites.
  struct Obs {
    Eigen::Vector3d los;
    double y;
  };
  std::vector<Obs> obs_;
  std::vector<SatId> ids_;
};

}  // namespace apvt
