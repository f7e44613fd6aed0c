// The stateful per-receiver engine behind the C API handle: holds the navigation context,
// the clock predictors and the barometric altimeter, enforces time order and seeds each
// epoch with the last trusted fix. Both the C API and the offline tools go through this
// class, so there is one way to turn epochs into solutions.
#pragma once

#include <array>
#include <deque>
#include <map>
#include <memory>
#include <string>

#include "aiding/baro.hpp"
#include "aiding/clock_predictor.hpp"
#include "aiding/displacement.hpp"
#include "aiding/smoothing.hpp"
#include "solver/engine_config.hpp"
#include "solver/filter.hpp"
#include "solver/spp.hpp"

namespace apvt {

/// What the aiding did last, for logs and status messages.
struct AidingStatus {
  std::string clock_predictor;  ///< in use ("endpoint", "mean", "linear")
  NoiseId noise;                ///< the last identification (auto mode)
  /// The receiver clock's frequency offset the predictors follow, c * (s/s) [m/s], and its
  /// 1-sigma: 0 while the calibration log shows none beyond its noise.
  double clock_rate_mps = 0, clock_rate_sigma_mps = 0;
  long clock_jumps = 0;
  long calibrations = 0;  ///< epochs that fed clock and barometer
  BaroCounters baro_counters;
  double baro_drift_mps = 0;  ///< weather drift of the altimeter in use (0: none)
  long smoothing_restarts = 0;
};

/// How an epoch went. OutOfOrder leaves the engine untouched; the others still fill the
/// solution (mode None, flags saying why).
enum class SolveStatus : uint8_t { Ok, OutOfOrder, TooFewSats, NotConverged, Residuals, Geometry };

/// How far from its last trusted fix the receiver may be after elapsed_s [m], for telling a
/// two-satellite fix from its mirror; NaN when that region is too large to tell them apart
/// (no prior then: a mirror that converges is flagged, not guessed away). See engine.cpp.
double mirror_prior_radius_m(const EngineConfig &cfg, double prior_sigma_m, double elapsed_s);

class Engine {
 public:
  /// cfg must have passed EngineConfig::validate().
  explicit Engine(const EngineConfig &cfg);
  NavContext &nav() { return nav_; }
  const SppConfig &spp_config() const { return cfg_.spp; }

  /// Solves one epoch (see SolveStatus).
  SolveStatus solve(const ObsEpoch &epoch, Solution &sol);

  /// Surface meteorology for the troposphere model from now on (NaN fields: standard
  /// atmosphere for that quantity).
  void set_surface_met(const MetSample &m) {
    met_ = m;
    have_met_ = true;
  }
  /// A barometer sample for the altimeter (time order; rejected samples change nothing).
  BaroReject add_baro_sample(const MetSample &m);

  const Eigen::Vector3d &last_position() const { return last_position_m_; }
  const AidingStatus &aiding_status() const { return status_; }
  /// Per-satellite entries of the engine's own state (residual histories, smoothing filters;
  /// the filter estimator bounds its own): for tests that it stays bounded.
  size_t per_satellite_entries() const { return residuals_.size() + smoother_.entries(); }

 private:
  AidingInput aiding_at(const GpsTime &t);
  void calibrate(const Solution &sol, bool stationary);
  void choose_predictor();
  ClockPredictor &predictor(int slot) { return *clocks_[chosen_][slot]; }
  const BaroAltimeter &altimeter() const;

  EngineConfig cfg_;
  NavFilter filter_;  // PVT.estimator = filter: fed the snapshot fix and the barometer
  CarrierSmoother smoother_;
  ObsEpoch smoothed_;  // the epoch as solved when smoothing (a buffer kept across epochs)
  CarrierDisplacement displacement_;  // is the receiver still? (the barometer's drift)
  GpsTime last_trusted_;
  KlobucharParams iono_seen_[2];  // GPS, BDS: as the smoother's rates were taken
  NavContext nav_;
  bool have_last_ = false;
  GpsTime last_time_;
  MetSample met_;
  bool have_met_ = false;
  Eigen::Vector3d last_position_m_ = Eigen::Vector3d::Zero();

  // Aiding. Every predictor kind and both barometer policies are fed from the same trusted
  // epochs, so switching the choice (auto mode) never starts from an empty history.
  static constexpr int kKinds = 3;  // endpoint, mean, linear
  std::array<std::array<std::unique_ptr<ClockPredictor>, 2>, kKinds> clocks_;
  int chosen_ = 0;
  bool fixed_predictor_ = false;
  std::deque<ClockSample> clock_log_[2];  // for noise identification
  bool identified_since_calibration_ = false;
  bool have_identified_ = false;
  GpsTime identified_at_, last_calibration_time_;
  BaroAltimeter baro_last_, baro_average_;
  bool follow_clock_ = true, baro_average_fixed_ = false;
  // Post-fit residual of each satellite in the calibration fixes (range_bias_carry).
  std::map<SatId, std::deque<std::pair<GpsTime, double>>> residuals_;
  bool have_prior_ = false;
  GpsTime prior_time_;
  Eigen::Vector3d prior_m_ = Eigen::Vector3d::Zero();
  double prior_sigma_m_ = 0;
  // The clock drift a velocity fix short of Dopplers leans on (NaN until identified).
  double drift_prior_mps_ = kNaN, drift_prior_sigma_mps_ = kNaN;
  BaroRate baro_rate_;  ///< the altimeter's vertical rate at the epoch (for the velocity fix)
  AidingStatus status_;
};

}  // namespace apvt
