// Single-epoch weighted least-squares code positioning (SPP): position, receiver clock and,
// with two systems, the inter-system bias; DOPs; chi-square residual test with single-fault
// exclusion. The model choices follow RTKLIB's pntpos where that is right, so the two can be
// compared like for like, and depart from it where it is wrong (BDS group delays for every
// B1I tracking mode).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gnss/ephemeris.hpp"
#include "gnss/signals.hpp"
#include "gnss/types.hpp"

namespace apvt {

enum class SolutionMode : uint8_t { None = 0, Full = 1, Baro = 2, Clock = 3, ClockBaro = 4 };
const char *mode_name(SolutionMode m);  // "FULL", ..., "NONE"
/// The mode of a mode_name(); false for any other text.
bool mode_from_name(const std::string &name, SolutionMode &m);

/// Integrity flag bits carried by every solution (documented in apvt.h, same values).
enum Flag : uint32_t {
  kFlagPdopHigh = 1u << 0,
  kFlagVdopHigh = 1u << 1,
  kFlagClockPredicted = 1u << 2,
  kFlagClockStale = 1u << 3,
  kFlagBaroAided = 1u << 4,
  kFlagBaroStale = 1u << 5,
  kFlagNoRaim = 1u << 6,
  kFlagSatExcluded = 1u << 7,
  kFlagResidualFailed = 1u << 8,
  kFlagMirrorPossible = 1u << 9,
  kFlagTooFewSats = 1u << 10,
  kFlagNotConverged = 1u << 11,
  kFlagPlAboveAlert = 1u << 12,  ///< HPL above SppConfig::hal_m or VPL above val_m
  kFlagStandstill = 1u << 13,    ///< filter: solved as not having moved since the last epoch
};

enum class IonoModel : uint8_t { None, Klobuchar };
/// Which solution the solver may produce: Auto picks the best each epoch (see solve_spp).
enum class ModePolicy : uint8_t { Auto, Full, Baro, Clock, ClockBaro };
/// Height constraint: the exact geodetic height (GeographicLib), or the paper's form, the
/// ellipsoid with semi-axes a+h, b+h (Li et al. eq. 7, gradient eq. 10).
enum class HeightForm : uint8_t { Geodetic, PaperEllipsoid };
enum class TropoModel : uint8_t { None, Saastamoinen };

/// Solver settings; the signal selection (systems, code priority) is its base.
struct SppConfig : SignalSelection {
  double elevation_mask_rad = 10.0 * M_PI / 180.0;
  IonoModel iono = IonoModel::Klobuchar;
  TropoModel tropo = TropoModel::Saastamoinen;
  /// Elevation-dependent code noise sigma^2 = a^2 + b^2 / sin(el) [m], RTKLIB's defaults.
  double sigma_a_m = 0.3;
  double sigma_b_m = 0.3;
  double sigma_bias_m = 0.3;      ///< unmodelled code bias per satellite (RTKLIB's ERR_CBIAS)
  double iono_error_ratio = 0.5;  ///< Klobuchar 1-sigma as a fraction of the correction
  double tropo_error_zenith_m = 0.3;
  double max_pdop = 6.0;     ///< above: kFlagPdopHigh (the paper's service threshold)
  double max_vdop = 6.0;     ///< above: kFlagVdopHigh
  double max_gdop = 30.0;    ///< FULL above it: no solution (aided fixes are flagged instead)
  double chi2_alpha = 1e-3;  ///< residual test false-alarm probability
  /// Doppler (range-rate) 1-sigma at 45 dB-Hz [m/s], growing as 1/sqrt(C/N0) below: the
  /// instantaneous Doppler of a carrier loop (0.1-0.5 Hz of FLL/PLL jitter, 2-10 cm/s at L1),
  /// taken at its worse end.
  double doppler_sigma_mps = 0.1;
  bool raim_fde = true;      ///< try single-satellite exclusion when the test fails
  ModePolicy mode = ModePolicy::Auto;
  HeightForm height_form = HeightForm::Geodetic;
  /// Probability that the true error exceeds a protection level without an alarm.
  double integrity_risk = 1e-7;
  /// Probability that a single fault large enough to matter passes the residual test: the
  /// slope term of the protection levels bounds the error such a fault causes (RAIM's
  /// 1e-3, RTCA DO-229).
  double missed_detection = 1e-3;
  /// Alert limits: a fix whose protection level exceeds them is not valid. ICAO's APV-I
  /// (40 m horizontal, 50 m vertical), the loosest published limits with vertical guidance.
  double hal_m = 40.0;
  double val_m = 50.0;
  /// Speed bound used to decide whether a 2-satellite mirror solution is plausible: a
  /// point the receiver cannot have reached since its last fix is not.
  double max_speed_mps = 100.0;
  int max_iterations = 10;
  double convergence_m = 1e-4;
  /// Satellites whose broadcast accuracy (URA) is worse than this are not used: index 15
  /// ("no prediction") and the like (RTKLIB applies the same 300 m limit).
  double max_sat_sigma_m = 300.0;
};

/// Aiding available at one epoch, from the clock predictor and the barometric altimeter.
struct AidingInput {
  bool clock_available = false;
  double clock_m[2] = {kNaN, kNaN};  ///< predicted receiver clock x c per system (GPS, BDS)
  double clock_sigma_m = kNaN;
  double clock_age_s = kNaN;
  bool clock_stale = false;
  bool height_available = false;
  double height_m = kNaN;  ///< antenna ellipsoidal height from the barometer
  double height_sigma_m = kNaN;
  double height_age_s = kNaN;
  bool height_stale = false;
  /// Per-satellite range corrections [m] subtracted from the pseudoranges in aided modes:
  /// each satellite's post-fit residual in the trusted fixes the clock and height were
  /// calibrated from. It carries the slowly varying part of its error (orbit, clock,
  /// ionosphere model) across the blockage, so that a 2-satellite fix continues the full fix
  /// it was calibrated against instead of inheriting those errors through PDOP.
  std::vector<std::pair<SatId, double>> range_bias_m;
  /// Last trusted position and how far the receiver may have moved since [m]; used to tell
  /// the true 2-satellite solution from its mirror.
  bool have_prior = false;
  Eigen::Vector3d prior_m = Eigen::Vector3d::Zero();
  double prior_radius_m = kNaN;
};

struct Dops {
  double gdop = kNaN, pdop = kNaN, hdop = kNaN, vdop = kNaN, tdop = kNaN;
};

struct Solution {
  GpsTime time;
  SolutionMode mode = SolutionMode::None;
  bool valid = false;
  /// Passes every check but the alert limits: a fix the aiding may calibrate from (the
  /// alert limits are the user's service requirement, not a measure of the fix's quality).
  bool trusted = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Constant(kNaN);
  double clock_bias_m = kNaN;   ///< receiver clock x c, against the first used system's time
  double clock_sigma_m = kNaN;  ///< its formal 1-sigma
  double isb_m = 0;             ///< BDS minus GPS receiver clock x c when both are used
  int n_sats = 0;
  Dops dop;
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Constant(kNaN);  ///< ECEF position
  double chi2 = kNaN;
  int dof = 0;
  uint32_t flags = 0;
  int iterations = 0;
  double hpl_m = kNaN;        ///< horizontal protection level at SppConfig::integrity_risk
  double vpl_m = kNaN;        ///< vertical protection level
  double clock_age_s = kNaN;  ///< age of the clock prediction used (aided modes)
  double baro_age_s = kNaN;   ///< age of the barometer calibration used
  double baro_height_m = kNaN;
  /// Velocity and clock drift from Doppler (solver/velocity.hpp); NaN when not determined.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Constant(kNaN);  ///< ECEF
  Eigen::Matrix3d velocity_covariance_m2ps2 = Eigen::Matrix3d::Constant(kNaN);
  double clock_drift_mps = kNaN;  ///< c x receiver clock drift
  double clock_drift_sigma_mps = kNaN;
  /// The other intersection of two ranges and the height surface (CLOCK_BARO, CLOCK with 3).
  Eigen::Vector3d mirror_m = Eigen::Vector3d::Constant(kNaN);
  std::vector<SatUse> sats;
};

/// DOPs of the geometry a mode solves (Li et al. eq. 2-5): line-of-sight unit vectors in
/// ENU with their system slot (0 GPS, 1 BDS); one clock column per system unless the clock
/// is known (predicted); the height constraint adds the local up row (unit, so in metres
/// like the ranges). NaN DOPs when the geometry is singular.
Dops geometry_dops(const std::vector<Eigen::Vector3d> &los_enu, const std::vector<int> &slot,
                   bool clock_known, bool height_row);

/// Upper chi-square quantile: P(X > q) = alpha for X ~ chi2(dof).
double chi2_quantile_upper(int dof, double alpha);

/// The inputs that outlive one epoch: ephemerides and ionosphere parameters.
struct NavContext {
  EphemerisStore ephemerides;
  KlobucharParams gps_iono;
  KlobucharParams bds_iono;  ///< when invalid, GPS coefficients scaled by frequency are used
};

/// Solves one epoch. `seed` is the previous position (or zero); the solver starts there.
/// Surface meteorology for the troposphere model is optional (nullptr: standard atmosphere).
/// Mode choice (Auto): FULL when it converges with PDOP <= max_pdop (self-contained, and the
/// only fix the aiding may be calibrated from); otherwise, of the aided modes the aiding and
/// the satellite count allow, the one with the smallest formal position sigma; failing all,
/// FULL with its flags. Forced modes solve that mode only.
Solution solve_spp(const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
                   const Eigen::Vector3d &seed, const MetSample *met = nullptr,
                   const AidingInput *aid = nullptr);
/// The same into sol, whose per-satellite buffer is kept for the next epoch's report (an
/// engine solves at its epoch rate for months; no allocation once it has seen its largest).
void solve_spp_into(const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
                    const Eigen::Vector3d &seed, const MetSample *met, const AidingInput *aid,
                    Solution &sol);

/// Tests only: linearise the model again at every step, where the solver would carry the
/// rows along a step inside the pointing's reuse radius (to compare both on one thread).
extern thread_local bool always_relinearise;

/// One satellite's code measurement linearised at a position, with the snapshot's own model,
/// for estimators that keep state across epochs (solver/filter).
struct RangeRow {
  size_t use_index = 0;  ///< into Solution::sats
  int slot = 0;          ///< receiver clock: 0 GPS, 1 BDS
  double freq_hz = 0;
  Eigen::Vector3d los = Eigen::Vector3d::Zero();  ///< unit vector, receiver to satellite
  double pseudorange_m = kNaN;
  /// Predicted pseudorange without the receiver clock: range (Earth rotation included) less
  /// the satellite clock plus the ionosphere and troposphere models.
  double model_m = kNaN;
  double noise_var_m2 = kNaN;  ///< receiver noise and multipath, white from epoch to epoch
  double bias_var_m2 = kNaN;   ///< slowly varying: broadcast orbit and clock, model errors
};

/// The code rows of an epoch at x (elevation mask applied); sol.sats gets the per-satellite
/// report (az, el, models, why rejected) as solve_spp would write it.
std::vector<RangeRow> range_rows(const ObsEpoch &epoch, const NavContext &nav,
                                 const SppConfig &cfg, const Eigen::Vector3d &x,
                                 const MetSample *met, Solution &sol);

/// Height and its gradient (ECEF, metres per metre) under the chosen constraint form.
void height_and_gradient(const Eigen::Vector3d &x, HeightForm form, double &h,
                         Eigen::Vector3d &grad);

/// Inverse of the standard normal upper tail: P(Z > k) = p.
double normal_upper_quantile(double p);

/// The noncentrality a single fault must give a chi-square(dof) test statistic to be detected
/// at threshold x with probability 1 - p_md.
double detectable_lambda(int dof, double x, double p_md);

/// Height implied by the paper's ellipsoid constraint (eq. 7): the h for which x lies on the
/// ellipsoid with semi-axes a+h, b+h. Differs from the geodetic height by centimetres near
/// the surface; exposed for tests and the comparison of both forms.
double paper_ellipsoid_height_m(const Eigen::Vector3d &x_m);

}  // namespace apvt
