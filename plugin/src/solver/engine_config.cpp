#include "solver/engine_config.hpp"

#include <cmath>
#include <cstdio>

namespace apvt {

const char *clock_predictor_name(ClockPredictorChoice c) {
  switch (c) {
    case ClockPredictorChoice::Endpoint:
      return "endpoint";
    case ClockPredictorChoice::Mean:
      return "mean";
    case ClockPredictorChoice::Linear:
      return "linear";
    default:
      return "auto";
  }
}

const char *estimator_name(Estimator e) { return e == Estimator::Filter ? "filter" : "snapshot"; }

const char *baro_calibration_name(BaroCalibrationChoice c) {
  switch (c) {
    case BaroCalibrationChoice::Last:
      return "last";
    case BaroCalibrationChoice::Average:
      return "average";
    default:
      return "follow";
  }
}

namespace {

// "PVT.key: value v outside [lo, hi]" for the first value out of its range (NaN is out).
struct RangeCheck {
  std::string why;
  void operator()(const char *key, double v, double lo, double hi, double scale = 1.0) {
    if (!why.empty() || (v >= lo && v <= hi)) return;
    char b[160];
    std::snprintf(b, sizeof b, "%s: %g is outside %g..%g", key, v * scale, lo * scale, hi * scale);
    why = b;
  }
};

}  // namespace

std::string EngineConfig::validate() const {
  RangeCheck in;
  // A negative mask takes satellites below the horizon, where the code noise model
  // a^2 + b^2/sin(el) turns negative: no such measurement can be weighted.
  in("PVT.elevation_mask", spp.elevation_mask_rad, 0.0, 90.0 * kDegToRad, kRadToDeg);
  in("PVT.max_pdop", spp.max_pdop, 0.0, 1e6);
  in("PVT.max_vdop", spp.max_vdop, 0.0, 1e6);
  in("PVT.max_gdop", spp.max_gdop, 0.0, 1e6);
  in("PVT.code_sigma_a_m", spp.sigma_a_m, 1e-4, 1e4);
  in("PVT.code_sigma_b_m", spp.sigma_b_m, 0.0, 1e4);
  in("PVT.chi2_alpha", spp.chi2_alpha, 1e-12, 0.5);
  in("PVT.doppler_sigma_mps", spp.doppler_sigma_mps, 1e-4, 100.0);
  in("PVT.missed_detection", spp.missed_detection, 1e-12, 0.5);
  in("PVT.hal_m", spp.hal_m, 0.01, 1e9);
  in("PVT.val_m", spp.val_m, 0.01, 1e9);
  in("PVT.integrity_risk", spp.integrity_risk, 1e-15, 0.5);
  in("PVT.max_speed_mps", spp.max_speed_mps, 0.0, 1e5);
  in("PVT.clock_window_s", clock_window_s, 1.0, 86400.0);
  in("PVT.clock_max_age_s", clock_max_age_s, 1.0, 1e7);
  in("PVT.clock_max_sigma_m", clock_max_sigma_m, 0.01, 1e9);
  in("PVT.carrier_smoothing_s", carrier_smoothing_s, 0.0, 86400.0);
  in("PVT.baro_drift_window_s", baro_drift_window_s, 0.0, 86400.0);
  in("PVT.baro_window_s", baro_window_s, 1.0, 86400.0);
  in("PVT.baro_max_age_s", baro_max_age_s, 1.0, 1e7);
  in("PVT.baro_max_sample_age_s", baro_max_sample_age_s, 0.0, 1e6);  // 0: from the sampling
  in("PVT.baro_sensor_above_antenna_m", baro_sensor_above_antenna_m, -1e3, 1e3);
  if (std::isfinite(filter.clock_h0) != std::isfinite(filter.clock_h_2))
    return "PVT.clock_h0, PVT.clock_h_2: give both (a measured clock model) or neither";
  if (std::isfinite(filter.clock_h0)) {
    in("PVT.clock_h0", filter.clock_h0, 0.0, 1e-10);
    in("PVT.clock_h_2", filter.clock_h_2, 0.0, 1e-10);
  }
  if (!in.why.empty()) return in.why;
  if (!spp.use_gps && !spp.use_bds) return "PVT.systems: no system selected (G, C or both)";
  for (const auto *codes : {&spp.gps_codes, &spp.bds_codes}) {
    const char *key = codes == &spp.gps_codes ? "PVT.signal_G" : "PVT.signal_C";
    if (codes->empty()) return std::string(key) + ": no code given";
    for (const std::string &c : *codes)
      // Pseudorange codes by their RINEX 3 names ("C1C"): RINEX 2 files are renamed when read.
      if (c.size() != 3 || c[0] != 'C')
        return std::string(key) + ": '" + c + "' is not a RINEX 3 pseudorange code (\"C1C\")";
  }
  return "";
}

}  // namespace apvt
