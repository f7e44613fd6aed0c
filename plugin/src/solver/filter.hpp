// The filter estimator (PVT.estimator = filter): an extended Kalman filter that carries the
// position, velocity, receiver clock and barometer bias from epoch to epoch, so that a fix
// from two satellites rests on everything seen before, not only on that epoch's geometry.
//
// States (ECEF, SI): position r, velocity v; receiver clock b (GPS time scale) and the BDS
// offset isb; clock drift d (c x frequency offset); the clock's white phase jitter j of the
// epoch (no memory); barometric height bias hb and its rate
// (the weather's pressure tendency); the ionosphere model's relative error e (every row's
// model delay I is I (1 + e): Klobuchar errs by tens of percent over the whole sky at once, an
// error shared by the satellites that moves the height and clock together, which independent
// per-satellite biases would average away); per satellite
// a code range bias beta (first-order Gauss-Markov: broadcast orbit and clock, ionosphere and
// troposphere model errors, correlated over tens of minutes) and a carrier ambiguity A (the
// carrier's unknown offset, with a slow random walk for the ionosphere's code-carrier
// divergence).
//
// Time update: white acceleration by the dynamics model (PVT.dynamics), the two-state clock
// model from the oscillator's h-coefficients (measured by the clock module, or given), a
// random walk of the barometer bias (weather), Gauss-Markov range biases. Measurement update:
// code, carrier phase and Doppler of every satellite, and each barometer sample at its own
// time (a sparse met file simply means fewer updates and a bias uncertainty that grows in
// between). Two satellites are an update like any other: the clock and height states carry
// the paper's aiding as the prior.
//
// Integrity: the innovations are tested (chi-square of the normalised innovation vector);
// the row that explains a failure best is excluded, as RAIM does (a carrier row is a cycle
// slip: its ambiguity restarts instead). Protection levels: the covariance's (fault-free)
// and the slope of each row (the position error per unit of innovation-test noncentrality)
// times the detectable noncentrality, as the snapshot's. A fault that grows slowly enough to
// be absorbed into the states over many epochs is not bounded by this one-epoch slope.
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "aiding/allan.hpp"
#include "aiding/baro.hpp"
#include "solver/spp.hpp"

namespace apvt {

enum class Dynamics : uint8_t { Static, Pedestrian, Vehicle };
const char *dynamics_name(Dynamics d);  // "static", "pedestrian", "vehicle"

/// White-acceleration power spectral densities [m^2/s^3] of a dynamics model, horizontal and
/// vertical (Groves, Principles of GNSS, Inertial and Multisensor Integrated Navigation
/// Systems, 2nd ed., sec. 9.4.2.2: about 1 for a pedestrian, 10 for a road vehicle
/// horizontally). Vertically, on land, motion follows the ground: road grades stay below ~10 %,
/// so the vertical amplitude is a tenth of the horizontal and its PSD a hundredth. Static:
/// the antenna does not move; the filter carries the position and holds the velocity at zero,
/// and 1e-8 is the small position noise that keeps it from going deaf to a bad start.
void acceleration_psd(Dynamics d, double &horizontal_m2ps3, double &vertical_m2ps3);

struct FilterConfig {
  Dynamics dynamics = Dynamics::Vehicle;
  /// Correlation time of the per-satellite code biases: broadcast orbit and clock errors and
  /// the ionosphere model's error change over the hour a satellite needs to cross a large part
  /// of the sky; half an hour is the shorter, safer end (a bias forgotten too soon costs
  /// accuracy, one kept too long costs integrity).
  double range_bias_tau_s = 1800.0;
  /// Correlation time of the ionosphere model's common error: the model is a cosine of local
  /// time hours wide, so its error changes over hours; one hour is the shorter end.
  double iono_error_tau_s = 3600.0;
  /// Carrier ambiguity random walk [m^2/s]: the ionosphere moves code and carrier apart by
  /// twice its change, which the broadcast model follows only partly; 1e-4 is 0.6 m in an hour.
  double ambiguity_psd_m2ps = 1e-4;
  /// Carrier phase noise at zenith [m] (multipath dominated), growing as 1/sin(el).
  double phase_sigma_m = 0.01;
  /// Barometer: sensor noise [Pa] (0.1 hPa quantisation / sqrt(12) is 2.9 Pa). The weather
  /// moves the height bias with the pressure tendency, which the filter estimates (a rate
  /// state, sigma baro_rate_sigma_mps before any data) and lets wander: the tendency changes by
  /// about its own size over 3 h (WMO code 0200's period) [m^2/s^3]; a random walk of the bias
  /// itself takes what a rate does not [m^2/s]. NaN: both from the weather's measured drift,
  /// the paper's Table 3 (weather_drift_from), the curve the snapshot's altimeter uses.
  double baro_sigma_pa = 3.0;
  double baro_rate_sigma_mps = kNaN;
  double baro_bias_psd_m2ps = kNaN;
  /// Clock model: h0 (white FM) and h_2 (random-walk FM) [s]; NaN: from the measured stability,
  /// a crystal's (h0 2e-19, h_2 2e-20, a TCXO, Brown & Hwang) until measured.
  double clock_h0 = kNaN, clock_h_2 = kNaN;
  /// Without a measurement for this long the filter starts again from the next snapshot fix.
  double max_coast_s = 600.0;
  /// Standstill detection (pedestrian and vehicle dynamics): each epoch first tries the
  /// hypothesis that the receiver did not move since the last one, and keeps it only when every
  /// innovation passes the test with nothing excluded (see NavFilter::step).
  bool standstill = true;
};

/// The weather's drift of a calibrated barometric height as the filter models it: an unknown
/// tendency (sigma rate_sigma_mps) and a random walk (bias_psd_m2ps), so that the drift's
/// variance age after a calibration is rate_sigma^2 age^2 + bias_psd age. Fitted by least
/// squares to a measured curve of RMS drift against age (the paper's Table 3: 1.54 / 2.73 /
/// 3.97 / 4.97 m at 15 / 30 / 45 / 60 min gives 4.5 m/h and 1.2e-3 m^2/s).
struct WeatherDrift {
  double rate_sigma_mps = kNaN;
  double bias_psd_m2ps = kNaN;
};
WeatherDrift weather_drift_from(const std::vector<BaroSigmaPoint> &curve);

/// The oscillator's h-coefficients from its Allan deviations: a non-negative least-squares fit
/// of AVAR(tau) = 3 sigma_x^2 / tau^2 + h0 / (2 tau) + 2 ln2 h_1 + (2 pi^2 / 3) h_2 tau,
/// relative residuals. The tau^-2 term is white phase noise: the code noise of the fixes the
/// clock log comes from and the receiver clock's own epoch-to-epoch jitter, which code fixes
/// cannot tell apart. Integrity takes it all as the clock's (an upper bound): a clock jitter
/// the filter does not model would show in every carrier row at once and in the 2-satellite
/// fixes as a position error the covariance does not carry.
struct ClockH {
  double h0 = kNaN, h_1 = kNaN, h_2 = kNaN;
  double white_pm_s2 = 0;  ///< sigma_x^2: the clock's white phase noise per epoch [s^2]
  bool ok = false;
};
ClockH fit_h_coefficients(const StabilityTable &t);

/// Clock process noise over dt for the two-state model [b, d] in m^2 (c^2 times the
/// seconds^2 of S_f = h0/2, S_g = 2 pi^2 h_2, and flicker 2 ln2 h_1 dt^2 on the bias):
/// Q = [S_f dt + S_g dt^3/3 + 2 ln2 h_1 dt^2, S_g dt^2/2; S_g dt^2/2, S_g dt].
Eigen::Matrix2d clock_process_noise(const ClockH &h, double dt_s);

/// The Kalman measurement update in Joseph form (stays symmetric and positive with rounding):
/// innovations nu = z - H x with variances r_var (independent). Returns the gain.
Eigen::MatrixXd kalman_update(Eigen::VectorXd &x, Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                              const Eigen::VectorXd &nu, const Eigen::VectorXd &r_var);

class NavFilter {
 public:
  NavFilter(const FilterConfig &fc, const SppConfig &cfg);

  /// The clock's measured stability (overrides the default unless FilterConfig gives h).
  void set_clock_stability(const ClockH &h);
  /// A barometer sample (conditioned upstream); applied at its time with the next epoch.
  void add_baro(const MetSample &m);

  /// One epoch. `snapshot` is the snapshot solver's fix of the same epoch: the filter starts
  /// (and restarts) from a trusted FULL one. Returns false while not initialised (out keeps
  /// the snapshot then).
  ///
  /// Standstill: a vehicle's position across the lines of sight of two satellites is held by
  /// nothing between epochs (a 10 m^2/s^3 model lets it be ~300 m away after 30 s), so a
  /// parked or queued receiver would get the snapshot's geometry-bound fix. With
  /// FilterConfig::standstill, the epoch is first solved under the hypothesis "the receiver
  /// has not moved since the last epoch" (position carried over, velocity zero); the hypothesis
  /// stands only if the whole innovation vector (code, carrier, Doppler) passes the chi-square
  /// test without any exclusion, otherwise the epoch is solved again from the saved state
  /// with the configured dynamics. Motion shows in the Doppler and carrier rows unless it is
  /// perpendicular to every line of sight and has no vertical part for the barometer to see
  /// (with two satellites: along their cross product, if that is horizontal); no GNSS
  /// measurement can see such motion.
  bool step(const ObsEpoch &epoch, const NavContext &nav, const MetSample *met,
            const Solution &snapshot, Solution &out);

  bool initialised() const { return init_; }
  /// Innovation NIS and its dof of the last epoch (tests, logs).
  double last_nis() const { return last_nis_; }
  int last_dof() const { return last_dof_; }

 private:
  // kJ: the clock's white phase jitter of this epoch (no memory: reset at every propagation).
  enum Fixed {
    kR = 0,
    kV = 3,
    kB = 6,
    kIsb = 7,
    kD = 8,
    kHb = 9,
    kHbRate = 10,
    kJ = 11,
    kIono = 12,
    kFixed = 13
  };
  struct SatStates {
    int beta = -1, amb = -1;  // state indices (-1: none)
    double beta_var = 0;      // the bias's steady-state variance (its elevation's)
    GpsTime last_seen;
  };
  void start(const Solution &s);
  /// The epoch after the (re)start check, under dynamics_. strict: return false at once when
  /// the first innovation test fails (the standstill trial), leaving the state to be restored.
  bool update(const ObsEpoch &epoch, const NavContext &nav, const MetSample *met,
              const Solution &snapshot, Solution &out, bool strict);
  void propagate(double dt);
  int add_state(double value, double var);
  void drop_state(int index);
  /// A carrier whose continuity is lost (slip): its ambiguity starts again at value.
  void restart_ambiguity(int index, double value);
  Eigen::Vector3d position() const { return x_.segment<3>(kR); }

  FilterConfig fc_;
  SppConfig cfg_;
  WeatherDrift weather_;
  double baro_rate_psd_m2ps3_ = 0;
  /// The model of the current propagation: the configured one, or standstill for the trial.
  bool still_ = false;
  ClockH clock_h_;
  bool init_ = false;
  GpsTime t_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::map<SatId, SatStates> sats_;
  bool have_baro_ref_ = false;
  MetSample baro_ref_;  // the first sample: heights are relative to its level
  bool hb_init_ = false;
  std::vector<MetSample> baro_pending_;
  GpsTime last_update_;     // the last code update: how long the filter has coasted
  GpsTime last_clock_fix_;  // the last with four code rows: the clock seen, not predicted
  double last_nis_ = kNaN;
  int last_dof_ = 0;
};

}  // namespace apvt
