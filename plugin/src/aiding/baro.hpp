// Barometric altimeter: the hypsometric equation, a conditioner for a live pressure /
// temperature stream, and the in-flight calibration against the GNSS height of Li Bo et al.,
// "BeiDou navigation in challenge environment using an atomic clock and barometric
// altimeter", JEIT 40(9), 2018 (section 2). No weather station and no pressure model: the
// sensor is calibrated against the receiver's own GNSS height while the geometry is good
// (PDOP < 6) and then measures height changes relative to that epoch (sec. 2.2.3).
//
// Heights are ellipsoidal. Eq. 1 measures a height *difference*, so H0 taken from the GNSS
// makes the output the same kind of height as the GNSS one; the geoid never enters (the
// paper's point against sea-level referencing, sec. 2.2.3).
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "gnss/types.hpp"

namespace apvt {

/// Gas constant of dry air and standard gravity, the values of the paper's eq. 1.
constexpr double kRdDryAir_JpkgK = 287.05;
constexpr double kStandardGravity_mps2 = 9.80665;

/// Eq. 1: H = Rd/g * (T0 + T)/2 * ln(P0/P) + H0. The height at pressure p_pa and temperature
/// t_k [K] of a point, given a reference point of height h0_m where the pressure was p0_pa
/// and the temperature t0_k. The mean of the two temperatures stands for the mean
/// temperature of the air column between them. For a linear profile the exact mean is the
/// logarithmic one; the arithmetic mean exceeds it by a relative (dT/T)^2/12: 0.04 m over
/// the first kilometre of the standard atmosphere, nothing over the metres a calibrated
/// receiver moves.
double hypsometric_height_m(double p_pa, double t_k, double p0_pa, double t0_k, double h0_m);

/// The inverse of eq. 1 for p: the pressure at height h_m with temperature t_k there, given
/// the reference (p0_pa, t0_k, h0_m). Used to synthesise sensor data from a height profile.
double hypsometric_pressure_pa(double h_m, double t_k, double p0_pa, double t0_k, double h0_m);

/// Height change for a pressure drop of dp_pa at pressure p_pa and temperature t_k (eq. 1
/// with T0 = T): the quantity of the paper's Table 2 (there dp = 0.01 kPa = 10 Pa).
double pressure_step_height_m(double p_pa, double t_k, double dp_pa);

// ---------------------------------------------------------------------------------------------
// Sample conditioner

/// Why a sample was rejected. None = accepted.
enum class BaroReject : uint8_t {
  None,
  NonFinite,         ///< pressure, temperature or time not finite
  PressureRange,     ///< outside [min_pressure_pa, max_pressure_pa]
  TemperatureRange,  ///< outside [min_temperature_k, max_temperature_k]
  Duplicate,         ///< same time as the last accepted sample
  OutOfOrder,        ///< earlier than the last accepted sample
  PressureSpike,     ///< implied vertical motion faster than max_vertical_rate_mps
  TemperatureSpike,  ///< temperature step above the temperature spike limit
};
const char *baro_reject_name(BaroReject r);

struct BaroConditionerConfig {
  /// Physical range of a barometer on or near the ground: 30 kPa is about 9 km (above
  /// Everest), 110 kPa is above any sea-level record (108.4 kPa); 180-340 K is -93..+67 C,
  /// beyond the surface records.
  double min_pressure_pa = 30e3, max_pressure_pa = 110e3;
  double min_temperature_k = 180.0, max_temperature_k = 340.0;
  /// Spike test (Hampel-type): a sample is compared with the median of the last
  /// spike_window samples that passed the validity and time tests (accepted or spike-
  /// rejected, so one spike cannot move the median and a genuine persistent step becomes the
  /// median after spike_window/2 + 1 samples and is then accepted). The height that eq. 1
  /// gives between the median pressure and the sample must not exceed
  ///   spike_floor_m + max_vertical_rate_mps * (t - oldest time in the window).
  /// A rate in height rather than a step in hPa because it is what a vehicle can do, it
  /// scales with altitude (Table 2: 0.68..1.53 m per 0.01 kPa) and with the sample interval.
  /// The oldest window time makes the allowance the most lenient one consistent with the
  /// window, so fast genuine motion is not rejected. 10 m/s is beyond road vehicles (a 30 %
  /// grade at 120 km/h), the floor (3 m, ~0.35 hPa) is above 0.1 hPa quantization and
  /// MEMS noise. For 5-min met files the allowance is kilometres: only gross errors there.
  double max_vertical_rate_mps = 10.0;
  double spike_floor_m = 3.0;
  int spike_window = 5;
  /// Fewer valid samples than this in the window (start-up, after a gap longer than
  /// max_sample_age_s): no spike test, there is nothing to compare with.
  int spike_min_history = 3;
  /// Temperature spike: |T - median T| > floor + rate * dt. Temperature enters eq. 1 only as
  /// a scale (Table 2: 20 K changes the height effect by 7 %), so the limits are loose; a
  /// real sensor's time constant (tens of seconds) makes a 5 K jump in one sample a fault.
  double temperature_spike_floor_k = 5.0;
  double max_temperature_rate_kps = 0.1;
  /// A query farther than this from the nearest accepted sample is stale (no value). 0 (the
  /// default): from the sensor's own sampling, kAgeIntervals times its interval (the median
  /// interval of the last kIntervalSamples accepted samples up to the query), so one lost
  /// sample is bridged whatever the rate: 10 min for a 5-min met file, 60 min for a 30-min
  /// one, 2 s for a 1 Hz sensor. Before a second sample the interval is unknown: only a
  /// query at a sample's own time is valid then.
  double max_sample_age_s = 0.0;
  /// Accepted samples older than this before the newest are dropped (0 = keep all). Bounds
  /// memory for a live stream; replaying a whole file into it at once needs 0.
  double history_s = 3600.0;
};

/// Counters by reason; a node reports them.
struct BaroCounters {
  long accepted = 0;
  long nonfinite = 0, pressure_range = 0, temperature_range = 0;
  long duplicate = 0, out_of_order = 0;
  long pressure_spike = 0, temperature_spike = 0;
  long rejected() const {
    return nonfinite + pressure_range + temperature_range + duplicate + out_of_order +
           pressure_spike + temperature_spike;
  }
};

/// The conditioned pressure and temperature at one time.
struct BaroSample {
  GpsTime time;
  double pressure_pa = kNaN;
  double temperature_k = kNaN;
  double age_s = kNaN;  ///< distance to the nearest accepted sample (either side)
  double max_age_s = kNaN;  ///< the staleness limit that applied (see max_sample_age_s)
  bool stale = true;    ///< age_s > max_age_s, or no sample at all
  bool valid = false;   ///< a value within max_sample_age_s: use it
};

/// Validates a stream of met samples and interpolates it. A rejected sample changes nothing
/// but the counters (and the spike window), so nothing already accepted is ever lost.
class BaroConditioner {
 public:
  explicit BaroConditioner(const BaroConditionerConfig &cfg = BaroConditionerConfig());
  /// Offer one sample (humidity is ignored). Returns why it was rejected, or None.
  BaroReject push(const MetSample &s);
  /// Linear interpolation between the accepted samples bracketing t; before the first or
  /// after the last one, the nearest. Not valid (stale) if the nearest accepted sample is
  /// more than the age limit away; the value is still filled in if any sample exists.
  BaroSample at(const GpsTime &t) const;
  /// The age limit (max_sample_age_s): kAgeIntervals sampling intervals by default.
  static constexpr double kAgeIntervals = 2.0;
  static constexpr int kIntervalSamples = 9;
  const BaroCounters &counters() const { return counters_; }
  const std::deque<MetSample> &accepted() const { return accepted_; }
  const BaroConditionerConfig &config() const { return cfg_; }
  void reset();

 private:
  BaroReject check(const MetSample &s) const;
  /// The age limit for the accepted samples before end (kNaN while it cannot be known).
  double max_age_before(std::deque<MetSample>::const_iterator end) const;
  double tail_max_age_s_ = kNaN;  ///< max_age_before(accepted_.end()), kept by push()
  BaroConditionerConfig cfg_;
  BaroCounters counters_;
  std::deque<MetSample> accepted_;
  std::deque<MetSample> recent_;  ///< last spike_window valid samples (for the median)
};

// ---------------------------------------------------------------------------------------------
// Altimeter calibrated against GNSS

enum class BaroCalibration : uint8_t {
  /// The paper's (sec. 2.2.3): H0 = GNSS height, P0/T0 = sensor, at the last epoch with
  /// PDOP < max_pdop; every good epoch re-calibrates, so in open sky the latest good epoch
  /// is the anchor and after entering the obstruction the last one before it.
  LastGoodEpoch,
  /// Mean of H0 over the good epochs of the last calibration_window_s, all carried to the
  /// latest good epoch's P0/T0 with eq. 1 (see BaroAltimeter::calibration_epoch).
  WindowAverage,
};

/// One point of the uncertainty-versus-calibration-age curve.
struct BaroSigmaPoint {
  double age_s;
  double sigma_m;
};

/// The paper's Table 3: RMS height error 1.54, 2.73, 3.97, 4.97 m at 15, 30, 45, 60 min
/// after calibration (two years of Xi'an data; the weather moving P0 and T0).
std::vector<BaroSigmaPoint> paper_table3_sigma();

struct BaroConfig {
  BaroConditionerConfig conditioner;
  BaroCalibration policy = BaroCalibration::LastGoodEpoch;
  /// "PDOP < 6", the paper's availability threshold (sec. 2.2.3, after Kaplan).
  double max_pdop = 6.0;
  /// WindowAverage: good epochs with t_latest - t_i < calibration_window_s are averaged.
  double calibration_window_s = 300.0;
  /// WindowAverage: GNSS height errors are correlated in time (multipath, troposphere,
  /// orbits) so n epochs are not n independent measurements. The sigma of the averaged H0
  /// uses n_eff = min(n, 1 + span / gnss_height_correlation_s); 0 = independent (n_eff = n).
  double gnss_height_correlation_s = 60.0;
  /// Height of the pressure sensor above the antenna reference point (USNO: 'PR sensor'
  /// minus 'GPS ARP' = 0.724 m, from its met file header). In calibration the sensor's H0
  /// is the GNSS antenna height plus this; the antenna height is eq. 1 at the sensor minus
  /// this. In the self-calibrated scheme the offset cancels exactly (it is added and taken
  /// off again); it matters for H0 as an absolute sensor height (compared with a met file's
  /// SENSOR POS H, or handed to another sensor).
  double sensor_above_antenna_m = 0.0;
  /// Older calibrations are flagged stale (the height is still given). Table 3 ends at 1 h.
  double max_calibration_age_s = 3600.0;
  /// Sigma from calibration age: piecewise linear through (0, 0) and these points (sorted
  /// by age on construction), beyond the last point linear with the last segment's slope.
  std::vector<BaroSigmaPoint> age_sigma = paper_table3_sigma();
  /// Weather drift: while the receiver stands still (carrier phase says so, see calibrate)
  /// every change of the barometric height is weather. Over the good epochs of the last
  /// drift_window_s, those still stretches are fitted with one common slope (each its own
  /// offset), and the slope is taken off the height after calibration. Weather moves the
  /// pressure by ~1 hPa (8 m) in hours, mostly as a trend that persists for hours, which the
  /// paper's constant-P0 model leaves in the aided height. 0 = off (the paper's model).
  double drift_window_s = 0.0;
  /// A trend from less still time than this is not trusted (0.1 hPa steps every few minutes).
  double drift_min_span_s = 1800.0;
  /// How long a tendency is assumed to go on: the correction after calibration age a is
  /// slope x tau x (1 - exp(-a / tau)), a damped trend (0 = linear, undamped). Pressure
  /// tendencies turn within hours; an undamped line extrapolated from one hour overshoots
  /// when they do (USNO 02:30: -0.4 hPa/h that stopped).
  double drift_persistence_s = 3600.0;
  /// The slope must exceed this many standard errors of the fit (from its residuals,
  /// taken as independent) to be used: short or noisy still stretches give none.
  double drift_min_significance = 3.0;
  /// Larger slopes are not weather (3 hPa/h is a storm): no drift correction then.
  double max_drift_mps = 25.0 / 3600.0;
};

/// The calibration in use: the epoch the aided solver also calibrates the receiver clock
/// from. The point: the clock and the height must come from the same epochs, their
/// errors are correlated (a vertical error and a clock error look alike to high satellites,
/// paper sec. 3.1) and cancel in the aided fix only if both were taken from the same fix.
struct BaroCalibrationEpoch {
  bool valid = false;
  GpsTime time;               ///< the anchor epoch (latest good epoch)
  GpsTime first_time;         ///< oldest epoch in the average (== time for LastGoodEpoch)
  int n_epochs = 0;           ///< epochs averaged (1 for LastGoodEpoch)
  double h0_sensor_m = kNaN;  ///< H0 of eq. 1: the sensor's ellipsoidal height
  double p0_pa = kNaN;        ///< P0 of eq. 1: the sensor at the anchor epoch
  double t0_k = kNaN;         ///< T0 of eq. 1
  double sigma_m = kNaN;      ///< sigma of H0 from the GNSS height sigma(s)
  double drift_mps = 0.0;     ///< weather drift of the barometric height (0: none/unknown)
};

/// The vertical rate the pressure shows: d h / d t = -(Rd T / g P) d P / d t, the hypsometric
/// equation differentiated, with the pressure slope fitted by least squares over the accepted
/// samples of (t - window, t], the window at least window_s and long enough for the last three
/// samples (a station's met file samples every few minutes); its sigma from the fit's scatter.
/// Invalid (NaN) with fewer than 3 samples or a span under 2 s. The weather's own tendency (tens of Pa per hour, a few
/// mm/s) is left in: it is below the sigma of any window a vehicle can use.
struct BaroRate {
  double rate_mps = kNaN;
  double sigma_mps = kNaN;
};
BaroRate baro_vertical_rate(const std::deque<MetSample> &samples, const GpsTime &t,
                            double window_s);
/// The window for it: 5 s of samples (a 1 Hz sensor's 2 Pa noise gives ~0.05 m/s there,
/// while a car's climb changes over tens of s).
constexpr double kBaroRateWindow_s = 5.0;

struct BaroHeight {
  double height_m = kNaN;  ///< antenna reference point, ellipsoidal
  /// rss(GNSS sigma at calibration, calibration age curve, hold): the hold term is the
  /// vertical motion the sample cannot have seen since it was taken, at the rate the
  /// barometer itself measures (|rate| and its sigma, baro_vertical_rate) times sample_age_s;
  /// 0 before three samples give a rate (the snapshot then assumes the height stays between
  /// samples, as it does for a static receiver).
  double sigma_m = kNaN;
  double calibration_age_s = kNaN;
  double sample_age_s = kNaN;  ///< distance to the nearest accepted met sample
  BaroRate vertical_rate;      ///< baro_vertical_rate at t (kBaroRateWindow_s), when calibrated
  bool calibrated = false;     ///< a calibration exists
  bool stale = false;          ///< calibration_age_s > max_calibration_age_s (value given)
  bool valid = false;          ///< calibrated and a fresh (non-stale) sample: usable
};

class BaroAltimeter {
 public:
  explicit BaroAltimeter(const BaroConfig &cfg = BaroConfig());
  /// Offer one met sample to the conditioner.
  BaroReject push(const MetSample &s) { return cond_.push(s); }
  /// Called every epoch with a full GNSS fix: gnss_height_m is the antenna's ellipsoidal
  /// height, pdop its PDOP. Calibrates when pdop < max_pdop (NaN never does), the height and
  /// sigma are finite and the conditioned sample at t is valid. Returns whether it did.
  /// stationary: the receiver did not move since the previous call, as measured independently
  /// of the barometer (carrier phase); only used when drift_window_s > 0.
  bool calibrate(const GpsTime &t, double gnss_height_m, double gnss_height_sigma_m, double pdop,
                 bool stationary = false);
  /// Antenna ellipsoidal height at t from the conditioned sample at t and the calibration.
  BaroHeight height(const GpsTime &t) const;
  /// The calibration in use (valid = false before the first one).
  ///
  /// WindowAverage: with a common reference P_ref/T_ref (the latest good epoch's sensor
  /// reading), h_rel_i = eq. 1(P_i, T_i; P_ref, T_ref, 0) is the barometric height of epoch i
  /// relative to the reference level and H_i - h_rel_i is epoch i's GNSS height carried
  /// to that level by eq. 1: an estimate of H0 for P0 = P_ref, T0 = T_ref. Their mean is
  /// therefore the mean of H0 taken with one consistent P0/T0, which averaging raw H0 values
  /// (each with its own P0/T0) would not be. The receiver's own motion inside the window is
  /// in h_rel_i and drops out; what averages down is the GNSS height noise (to sigma/sqrt(n)
  /// for independent errors). With one epoch it is LastGoodEpoch exactly. The price: an
  /// epoch t_i older than the anchor brings the weather's pressure drift since t_i (Table 3:
  /// ~0.5 m in 5 min), which the reported sigma does not include: keep the window short.
  /// The aided solver's clock, calibrated at the anchor epoch alone, then shares only that
  /// epoch's error with the height, not the average's.
  BaroCalibrationEpoch calibration_epoch() const;
  /// The age part of the sigma (without the GNSS part).
  double age_sigma_m(double age_s) const;
  const BaroConditioner &conditioner() const { return cond_; }
  const BaroConfig &config() const { return cfg_; }
  void reset();

 private:
  struct Entry {
    GpsTime t;
    double h_sensor_m, sigma_m, p_pa, t_k;
  };
  BaroConfig cfg_;
  BaroConditioner cond_;
  std::deque<Entry> window_;  ///< good epochs in use (one for LastGoodEpoch)
  struct DriftPoint {
    GpsTime t;
    double p_pa, t_k;  ///< the conditioned sample
    long still;        ///< which still stretch the point belongs to
  };
  std::deque<DriftPoint> drift_;
  long still_ = 0;
  GpsTime still_since_;  ///< first epoch of the current still stretch
  double drift_slope() const;
  /// The drift correction at a calibration age.
  double drift_m(double slope_mps, double age_s) const;
  mutable BaroCalibrationEpoch cal_;
  mutable bool dirty_ = false;
  mutable double drift_mps_ = 0.0;  ///< drift_slope() of drift_ as it is
  mutable bool drift_dirty_ = true;
};

}  // namespace apvt
