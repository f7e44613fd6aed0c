// The engine's configuration: one typed struct with its defaults and one validate(). The C
// API's apvt_config and the INI keys are mapped onto it at the edge (api/config), so the
// engine never parses text and never sees an unchecked value.
#pragma once

#include <cstdint>
#include <string>

#include "solver/filter.hpp"
#include "solver/spp.hpp"

namespace apvt {

/// PVT.clock_predictor. Auto: the noise identification chooses (Barnes B1, see aiding/allan).
enum class ClockPredictorChoice : uint8_t { Auto, Endpoint, Mean, Linear };
/// PVT.baro_calibration. Follow: last-epoch with the endpoint clock, window average with the
/// averaging predictors, so that clock and height always share their calibration epochs.
enum class BaroCalibrationChoice : uint8_t { Follow, Last, Average };

/// PVT.estimator: the snapshot (each epoch alone, the paper's aided fixes) or the filter.
enum class Estimator : uint8_t { Snapshot, Filter };
const char *estimator_name(Estimator e);  // "snapshot", "filter"

const char *clock_predictor_name(ClockPredictorChoice c);  // "auto", "endpoint", ...
const char *baro_calibration_name(BaroCalibrationChoice c);  // "follow", "last", "average"

struct EngineConfig {
  SppConfig spp;  ///< snapshot solver: signals, models, thresholds, mode policy
  Estimator estimator = Estimator::Snapshot;
  FilterConfig filter;  ///< PVT.dynamics, PVT.clock_h0, PVT.clock_h_2 (filter only)
  bool aiding = true;
  ClockPredictorChoice clock_predictor = ClockPredictorChoice::Auto;
  double clock_window_s = 120.0;   ///< history of the mean / linear predictors
  double clock_max_age_s = 3600.0;  ///< older predictions are stale
  /// Less certain predictions (1 sigma [m]) are stale too. The aided fix treats the predicted
  /// clock like one more range, and its aided DOP like a geometry fact: that holds while the
  /// prediction is no worse than a single-frequency pseudorange (URA 2 m, model residuals of a
  /// metre or two), hence 3 m. An atomic standard stays below it for hours; a crystal leaves
  /// it within seconds to minutes, and its aided fixes are then flagged, not trusted.
  double clock_max_sigma_m = 30.0;
  BaroCalibrationChoice baro_calibration = BaroCalibrationChoice::Follow;
  double baro_window_s = 120.0;  ///< averaging window (average only)
  double baro_max_age_s = 3600.0;  ///< older calibrations are stale
  double baro_max_sample_age_s = 0.0;  ///< staler: no barometer; 0 = 2 sensor intervals
  double baro_sensor_above_antenna_m = 0.0;
  /// Carry each satellite's residual from the calibration fixes into aided fixes.
  bool range_bias_carry = true;
  double carrier_smoothing_s = 600.0;  ///< Hatch filter length; 0 = off
  double baro_drift_window_s = 3600.0;  ///< weather drift fit history; 0 = off
  /// Which aids the aided fixes may use (both need `aiding`): the clock prediction, the
  /// barometric height. One alone gives the CLOCK or BARO mode of the paper.
  bool clock_aiding = true;
  bool baro_aiding = true;

  /// Empty when every value is usable; otherwise what is wrong with the first one that is
  /// not, named by its INI key ("PVT.elevation_mask: ..."). Ranges are checked here only.
  std::string validate() const;
};

}  // namespace apvt
