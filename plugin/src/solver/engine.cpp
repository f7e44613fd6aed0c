#include "solver/engine.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "gnss/geodesy.hpp"
#include "solver/velocity.hpp"

namespace apvt {

namespace {

const char *const kKindNames[] = {"endpoint", "mean", "linear"};

// How much clock history the noise identification looks at: enough for B1 at tau0 to be
// meaningful (tens of samples), short enough to follow a clock whose behaviour changes.
constexpr double kNoiseLogSpan_s = 4 * 3600.0;
constexpr double kReidentify_s = 600.0;
// Standing still, for the barometer's drift: carrier displacement between trusted epochs within
// its noise (satellite clocks: ~3 cm in 30 s) plus a creep far below any walking speed.
constexpr double kStillStep_m = 0.15;
constexpr double kStillSpeed_mps = 0.005;

BaroConfig baro_config(const EngineConfig &c, BaroCalibration policy, double window_s) {
  BaroConfig b;
  b.policy = policy;
  b.max_pdop = c.spp.max_pdop;
  b.calibration_window_s = window_s;
  b.max_calibration_age_s = c.baro_max_age_s;
  b.sensor_above_antenna_m = c.baro_sensor_above_antenna_m;
  b.conditioner.max_sample_age_s = c.baro_max_sample_age_s;
  b.drift_window_s = c.baro_drift_window_s;
  // A tendency seen for an hour is taken to last about an hour.
  b.drift_persistence_s = c.baro_drift_window_s;
  return b;
}

// The speeds the dynamics models allow: a static antenna is at most carried by hand, a
// pedestrian at most runs (10 m/s is a sprint); a vehicle's is the configured bound
// (PVT.max_speed_mps, which also caps the other two).
constexpr double kStaticSpeed_mps = 1.0;
constexpr double kPedestrianSpeed_mps = 10.0;
// The mirror of a two-satellite fix lies across the plane through both satellites and the
// Earth's centre: for satellites well above the horizon, thousands of km away (test_aided).
// A region of 1000 km radius around the last trusted fix then may hold both, and the last fix
// no longer tells which is the receiver: beyond it, the prior is dropped. At 100 m/s that is
// after 2.8 h, well past the clock prediction's own limit (PVT.clock_max_age_s, 1 h).
constexpr double kMaxPriorRadius_m = 1.0e6;

}  // namespace

double mirror_prior_radius_m(const EngineConfig &cfg, double prior_sigma_m, double elapsed_s) {
  double speed_mps = cfg.spp.max_speed_mps;
  if (cfg.filter.dynamics == Dynamics::Static) speed_mps = std::min(speed_mps, kStaticSpeed_mps);
  if (cfg.filter.dynamics == Dynamics::Pedestrian)
    speed_mps = std::min(speed_mps, kPedestrianSpeed_mps);
  // The last trusted fix's uncertainty (5 sigma, and 50 m for what its covariance misses) plus
  // the distance the receiver can have travelled since.
  const double r = 5.0 * prior_sigma_m + 50.0 + speed_mps * std::max(0.0, elapsed_s);
  return r <= kMaxPriorRadius_m ? r : kNaN;
}

Engine::Engine(const EngineConfig &cfg)
    : cfg_(cfg),
      filter_(cfg.filter, cfg.spp),
      smoother_(SmootherConfig{cfg.carrier_smoothing_s}),
      baro_last_(baro_config(cfg, BaroCalibration::LastGoodEpoch, cfg.baro_window_s)),
      // "follow": the averaging window is the clock's, so both average the same epochs.
      baro_average_(baro_config(cfg, BaroCalibration::WindowAverage,
                                cfg.baro_calibration == BaroCalibrationChoice::Average
                                    ? cfg.baro_window_s
                                    : cfg.clock_window_s)) {
  ClockPredictorConfig pc;
  pc.window_s = cfg.clock_window_s;
  for (int k = 0; k < kKinds; ++k)
    for (int s = 0; s < 2; ++s) clocks_[k][s] = make_predictor(kKindNames[k], pc);
  if (cfg.clock_predictor != ClockPredictorChoice::Auto) {
    // Endpoint, Mean, Linear in the order of kKindNames.
    chosen_ = static_cast<int>(cfg.clock_predictor) - 1;
    fixed_predictor_ = true;
  }
  follow_clock_ = cfg.baro_calibration == BaroCalibrationChoice::Follow;
  baro_average_fixed_ = cfg.baro_calibration == BaroCalibrationChoice::Average;
  status_.clock_predictor = kKindNames[chosen_];
}

BaroReject Engine::add_baro_sample(const MetSample &m) {
  const BaroReject r = baro_last_.push(m);
  baro_average_.push(m);
  if (r == BaroReject::None && cfg_.baro_aiding && cfg_.estimator == Estimator::Filter)
    filter_.add_baro(m);
  status_.baro_counters = baro_last_.conditioner().counters();
  return r;
}

const BaroAltimeter &Engine::altimeter() const {
  // The barometer calibration follows the clock predictor unless configured: the endpoint
  // clock pairs with the last-epoch height, the averaging predictors with the window average,
  // so the two aids always share their calibration epochs (their errors then cancel).
  const bool average = follow_clock_ ? chosen_ != 0 : baro_average_fixed_;
  return average ? baro_average_ : baro_last_;
}

void Engine::choose_predictor() {
  identified_since_calibration_ = true;
  // Identify on the slot with the longest log (the system most used in open sky).
  const int slot = clock_log_[0].size() >= clock_log_[1].size() ? 0 : 1;
  if (clock_log_[slot].size() < 16) return;  // too short for any statistic
  std::vector<ClockSample> samples(clock_log_[slot].begin(), clock_log_[slot].end());
  const ClockSeries series = make_series(std::move(samples));
  if (series.tau0_s <= 0) return;
  const std::vector<double> x =
      remove_jumps(series.seconds(), ClockPredictorConfig().jump_threshold_m / kSpeedOfLight_mps,
                   kMillisecond_m / kSpeedOfLight_mps);
  const StabilityTable table = stability_table(x, series.tau0_s);
  // Only the filter's process noise uses the h-coefficients (15 least-squares fits).
  if (cfg_.estimator == Estimator::Filter) filter_.set_clock_stability(fit_h_coefficients(table));
  // A frequency offset the log shows beyond doubt is followed by every predictor (a crystal's
  // 1e-8 is 3 m/s); one within its noise is left out rather than extrapolated.
  // The rate is the log's mean frequency; the frequency now differs from it by the clock's
  // own wander over about half the log's span, sigma_y(T/2), which for a crystal (random-walk
  // FM) is far larger than the mean's estimation error: both go into the rate's sigma.
  const FrequencyEstimate f = estimate_frequency(x, series.tau0_s);
  const double half_span_s = 0.5 * series.tau0_s * static_cast<double>(x.size());
  const TimePredictionModel model = TimePredictionModel::from_table(table);
  const double wander = model.sigma_x_s(half_span_s) / half_span_s;
  status_.clock_rate_mps = f.significant ? f.rate * kSpeedOfLight_mps : 0.0;
  // The drift the velocity fix may lean on: the same rate, and where none was significant 0
  // with the estimate itself counted into the sigma.
  if (std::isfinite(f.rate)) {
    drift_prior_mps_ = status_.clock_rate_mps;
    drift_prior_sigma_mps_ = kSpeedOfLight_mps *
                             std::hypot(f.significant ? f.sigma : std::hypot(f.rate, f.sigma), wander);
  }
  status_.clock_rate_sigma_mps =
      f.significant ? std::hypot(f.sigma, wander) * kSpeedOfLight_mps : 0.0;
  for (auto &kind : clocks_)
    for (auto &p : kind) {
      p->set_stability(model);
      p->set_rate(status_.clock_rate_mps, status_.clock_rate_sigma_mps);
    }
  if (fixed_predictor_) return;
  status_.noise = identify_noise(x, series.tau0_s, 1, &table);
  const std::unique_ptr<ClockPredictor> probe = make_predictor_for(status_.noise.type);
  for (int k = 0; k < kKinds; ++k)
    if (std::strcmp(probe->name(), kKindNames[k]) == 0) chosen_ = k;
  status_.clock_predictor = kKindNames[chosen_];
}

AidingInput Engine::aiding_at(const GpsTime &t) {
  AidingInput a;
  if (!cfg_.aiding) return a;
  // The noise type of hours of history does not change from one epoch to the next:
  // identify again only after kReidentify_s of new calibration data.
  if (!identified_since_calibration_ &&
      (!have_identified_ || last_calibration_time_ - identified_at_ >= kReidentify_s)) {
    choose_predictor();
    have_identified_ = true;
    identified_at_ = last_calibration_time_;
  }
  for (int s = 0; s < 2; ++s) {
    const ClockPrediction p = predictor(s).predict(t);
    if (!p.valid) continue;
    a.clock_m[s] = p.bias_m;
    a.clock_available = true;
    // One sigma and age for the epoch: the worst of the systems predicted.
    if (!(p.sigma_m <= a.clock_sigma_m)) a.clock_sigma_m = p.sigma_m;
    if (!(p.age_s <= a.clock_age_s)) a.clock_age_s = p.age_s;
  }
  if (!cfg_.clock_aiding) a.clock_available = false;
  a.clock_stale = a.clock_available && (a.clock_age_s > cfg_.clock_max_age_s ||
                                        !(a.clock_sigma_m <= cfg_.clock_max_sigma_m));
  const BaroHeight h = altimeter().height(t);
  baro_rate_ = h.vertical_rate;
  if (cfg_.baro_aiding && h.valid) {  // calibrated, a finite height, a sample not stale
    a.height_available = true;
    a.height_m = h.height_m;
    a.height_sigma_m = h.sigma_m;
    a.height_age_s = h.calibration_age_s;
    a.height_stale = h.stale;
  }
  if (cfg_.range_bias_carry && a.clock_available) {
    // Same epochs as the clock and the height: the latest calibration fix for the endpoint
    // predictor, the averaging window otherwise.
    const double window = chosen_ == 0 ? 0.0 : cfg_.clock_window_s;
    a.range_bias_m.reserve(residuals_.size());
    for (const auto &kv : residuals_) {
      double sum = 0;
      int n = 0;
      for (const auto &r : kv.second)
        if (last_calibration_time_ - r.first <= window + 1e-6) {
          sum += r.second;
          ++n;
        }
      if (n) a.range_bias_m.push_back({kv.first, sum / n});
    }
  }
  if (have_prior_) {
    a.prior_radius_m = mirror_prior_radius_m(cfg_, prior_sigma_m_, t - prior_time_);
    a.have_prior = std::isfinite(a.prior_radius_m);
    a.prior_m = prior_m_;
  }
  return a;
}

void Engine::calibrate(const Solution &sol, bool stationary) {
  // Clock per system slot: the first used system's clock, plus the ISB for BDS when mixed.
  const bool gps = std::any_of(sol.sats.begin(), sol.sats.end(),
                               [](const SatUse &u) { return u.used && u.sat.sys == Sys::GPS; });
  const bool bds = std::any_of(sol.sats.begin(), sol.sats.end(),
                               [](const SatUse &u) { return u.used && u.sat.sys == Sys::BDS; });
  double clock[2] = {kNaN, kNaN};
  if (gps) clock[0] = sol.clock_bias_m;
  if (bds) clock[1] = gps ? sol.clock_bias_m + sol.isb_m : sol.clock_bias_m;
  for (int s = 0; s < 2; ++s) {
    if (!std::isfinite(clock[s])) continue;
    for (auto &kind : clocks_) {
      if (kind[s]->add(sol.time, clock[s], sol.clock_sigma_m) == ClockPredictor::AddResult::Jump &&
          &kind == &clocks_[chosen_])
        ++status_.clock_jumps;
    }
    clock_log_[s].push_back({sol.time, clock[s], sol.clock_sigma_m});
    while (!clock_log_[s].empty() && sol.time - clock_log_[s].front().t > kNoiseLogSpan_s)
      clock_log_[s].pop_front();
  }
  // The fix's frame: its conversion is the one enu_frame remembers from the solve.
  const EnuFrame frame = enu_frame(sol.position_m);
  const Geodetic &g = frame.geo;
  const Eigen::Matrix3d &R = frame.rotation;
  const double sigma_u = std::sqrt(std::max(0.0, (R * sol.covariance_m2 * R.transpose())(2, 2)));
  baro_last_.calibrate(sol.time, g.height_m, sigma_u, sol.dop.pdop, stationary);
  baro_average_.calibrate(sol.time, g.height_m, sigma_u, sol.dop.pdop, stationary);
  for (const SatUse &u : sol.sats)
    if (u.used && std::isfinite(u.residual_m))
      residuals_[u.sat].push_back({sol.time, u.residual_m});
  // Every satellite's history, used now or not, keeps only the window: a satellite that set
  // (or a PRN never seen again) leaves no entry behind.
  for (auto it = residuals_.begin(); it != residuals_.end();) {
    auto &h = it->second;
    while (!h.empty() && sol.time - h.front().first > cfg_.clock_window_s) h.pop_front();
    it = h.empty() ? residuals_.erase(it) : std::next(it);
  }
  ++status_.calibrations;
  status_.baro_drift_mps = altimeter().calibration_epoch().drift_mps;
  last_calibration_time_ = sol.time;
  identified_since_calibration_ = false;
}

SolveStatus Engine::solve(const ObsEpoch &epoch, Solution &sol) {
  if (have_last_ && !(last_time_ < epoch.time)) return SolveStatus::OutOfOrder;
  have_last_ = true;
  last_time_ = epoch.time;
  // Epochs only go forward: what no later epoch can use is dropped, so that a node running
  // for months holds the state of the satellites of the last hours only.
  nav_.ephemerides.forget_before(epoch.time);
  smoother_.forget_unseen(epoch.time);
  // New broadcast ionosphere parameters: the smoother's model rates are from the old ones.
  const auto same = [](const KlobucharParams &a, const KlobucharParams &b) {
    return a.valid == b.valid && a.alpha == b.alpha && a.beta == b.beta;
  };
  if (!same(nav_.gps_iono, iono_seen_[0]) || !same(nav_.bds_iono, iono_seen_[1])) {
    smoother_.model_changed();
    iono_seen_[0] = nav_.gps_iono;
    iono_seen_[1] = nav_.bds_iono;
  }
  displacement_.note(epoch);
  const AidingInput aid = aiding_at(epoch.time);
  const ObsEpoch *input = &epoch;
  if (smoother_.enabled()) {
    smoothed_ = epoch;  // assignment into the kept buffer reuses its allocations
    smoother_.apply(smoothed_, cfg_.spp);
    input = &smoothed_;
  }
  solve_spp_into(*input, nav_, cfg_.spp, last_position_m_, have_met_ ? &met_ : nullptr,
                 cfg_.aiding ? &aid : nullptr, sol);
  // Only a trusted fix seeds the next epoch: one flagged MIRROR_POSSIBLE (or failing the
  // residual test, or with a stale aid) may be the wrong one of two solutions, and starting
  // there would pull the next epoch's iteration towards it.
  if (sol.trusted) last_position_m_ = sol.position_m;
  // Doppler from the raw epoch (the smoother does not touch it), aided like the position.
  VelocityAid vaid;
  if (cfg_.aiding && cfg_.clock_aiding && aid.clock_available) {
    vaid.drift_mps = drift_prior_mps_;
    vaid.drift_sigma_mps = drift_prior_sigma_mps_;
  }
  if (cfg_.aiding && cfg_.baro_aiding && aid.height_available) {
    vaid.up_rate_mps = baro_rate_.rate_mps;  // the altimeter's, measured for this epoch
    vaid.up_rate_sigma_mps = baro_rate_.sigma_mps;
  }
  const VelocityFix vf = solve_velocity(epoch, sol, cfg_.spp, &vaid);
  if (vf.ok) {
    sol.velocity_mps = vf.velocity_mps;
    sol.velocity_covariance_m2ps2 = vf.covariance_m2ps2;
    sol.clock_drift_mps = vf.clock_drift_mps;
    sol.clock_drift_sigma_mps = vf.clock_drift_sigma_mps;
  }
  smoother_.observe(sol.time, sol.sats);
  status_.smoothing_restarts = smoother_.restarts();
  // Only self-contained fixes with good geometry calibrate the aiding (the paper's PDOP < 6);
  // an aided fix feeding its own aids would close the loop on their errors.
  if (sol.mode == SolutionMode::Full && sol.trusted) {
    bool stationary = false;
    Eigen::Vector3d delta_m;
    std::vector<SatId> slipped;
    if (((cfg_.aiding && cfg_.baro_drift_window_s > 0) || smoother_.enabled()) &&
        displacement_.update(*input, sol.position_m, sol.sats, delta_m, &slipped))
      stationary = delta_m.norm() <= kStillStep_m + kStillSpeed_mps * (sol.time - last_trusted_);
    // A slip too small for the smoother's code test, caught by the carrier differences.
    for (const SatId &s : slipped) smoother_.restart(s);
    last_trusted_ = sol.time;
    if (cfg_.aiding) calibrate(sol, stationary);
  }
  if (sol.trusted) {
    have_prior_ = true;
    prior_time_ = sol.time;
    prior_m_ = sol.position_m;
    prior_sigma_m_ = std::sqrt(std::max(0.0, sol.covariance_m2.trace()));
  }
  if (cfg_.estimator == Estimator::Filter) {
    // The filter takes the raw code: it smooths with the carrier itself (phase rows), and a
    // Hatch-smoothed code would count the carrier twice.
    Solution filtered;
    if (filter_.step(epoch, nav_, have_met_ ? &met_ : nullptr, sol, filtered)) sol = filtered;
    else sol.valid = false;  // the snapshot's, while the filter waits for its first good fix
  }
  if (sol.mode != SolutionMode::None) return SolveStatus::Ok;
  if (sol.flags & kFlagTooFewSats) return SolveStatus::TooFewSats;
  if (sol.flags & kFlagNotConverged) return SolveStatus::NotConverged;
  if (sol.flags & kFlagResidualFailed) return SolveStatus::Residuals;
  return SolveStatus::Geometry;
}

}  // namespace apvt
