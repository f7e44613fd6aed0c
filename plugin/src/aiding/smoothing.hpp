// Carrier-smoothed code (Hatch filter). The aiding is calibrated from open-sky fixes (clock,
// height, each satellite's residual) and a two-satellite fix multiplies whatever error those
// carry by its PDOP of 5-25; the carrier of the same signal follows the range change to
// millimetres, so blending it with the code keeps the code's absolute level with far less
// noise and multipath. Single-frequency, so the ionosphere makes code and carrier diverge by
// twice its change over the window; the broadcast model's rate of change, fed back from the
// solver (see observe), takes most of that out. Without it the 600 s default moved the
// whole-day mean east error of ESBC's GPS fixes by 0.18 m.
#pragma once

#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "gnss/signals.hpp"
#include "gnss/types.hpp"

namespace apvt {

struct SmootherConfig {
  double window_s = 0;       ///< filter length; 0 = off
  double max_gap_s = 120;    ///< a longer gap in a satellite's carrier restarts its filter
  double max_jump_m = 10.0;  ///< code minus carrier moving more: cycle slip, restart
  /// Correct the code-carrier divergence with the broadcast ionosphere model's rate.
  bool model_divergence = true;
  /// A model rate above this is a model change, not the ionosphere (storms reach ~0.003
  /// m/s on L1): ignored.
  double max_iono_rate_mps = 0.01;
};

/// Per satellite and signal. Works on the code the solver will select (same priority list),
/// so the smoothed value replaces exactly the pseudorange used.
class CarrierSmoother {
 public:
  explicit CarrierSmoother(const SmootherConfig &cfg) : cfg_(cfg) {}
  bool enabled() const { return cfg_.window_s > 0; }

  /// Replaces the selected pseudorange of every satellite with a continuous carrier by its
  /// smoothed value. Satellites without carrier (or after a slip) pass through unchanged.
  void apply(ObsEpoch &epoch, const SignalSelection &signals);

  /// After solving the epoch at t: each used satellite's modelled ionospheric delay, whose
  /// rate the next epochs' divergence correction uses.
  void observe(const GpsTime &t, const std::vector<SatUse> &sats);
  /// A slip seen elsewhere (the carrier-displacement test): that satellite's filter starts
  /// again at its next epoch.
  void restart(const SatId &sat);
  /// The ionosphere model's parameters changed: its old rates mean nothing.
  void model_changed();
  void reset();

  /// Filters restarted on loss of lock, a slip or a gap (not counting new arcs).
  long restarts() const { return restarts_; }

  /// Forgets the satellites unseen since before t - kForget_s: a long-running receiver sees
  /// every satellite of the sky in turn, and their filters must not pile up. A satellite back
  /// after that long starts a new arc (not a restart).
  void forget_unseen(const GpsTime &t);
  static constexpr double kForget_s = 3600.0;
  /// Satellite-signal filters and satellite entries held (for tests of the bound).
  size_t entries() const { return state_.size() + iono_.size() + slipped_.size(); }

 private:
  struct State {
    GpsTime t;
    double carrier_m = 0;
    double smoothed_m = 0;
    int n = 0;
  };
  struct Iono {
    GpsTime t;
    double delay_m = 0;
    double rate_mps = 0;
  };
  // Both sorted (find_sorted): every satellite is looked up each epoch.
  std::vector<std::pair<SatId, Iono>> iono_;
  std::set<SatId> slipped_;
  SmootherConfig cfg_;
  // Keyed by satellite and signal code packed in one integer (filter_key): no string to
  // build and one comparison a step of the search.
  std::vector<std::pair<uint64_t, State>> state_;
  long restarts_ = 0;
};

}  // namespace apvt
