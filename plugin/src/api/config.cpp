#include "api/config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "api/guard.hpp"

namespace {

bool parse_double(const char *s, double &out) {
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || errno != 0 || !std::isfinite(v)) return false;
  while (*end == ' ' || *end == '\t') ++end;
  if (*end) return false;
  out = v;
  return true;
}

bool parse_bool(const char *s, int &out) {
  if (!std::strcmp(s, "true") || !std::strcmp(s, "1") || !std::strcmp(s, "yes")) {
    out = 1;
    return true;
  }
  if (!std::strcmp(s, "false") || !std::strcmp(s, "0") || !std::strcmp(s, "no")) {
    out = 0;
    return true;
  }
  return false;
}

bool copy_text(char *dst, size_t n, const char *src) {
  if (std::strlen(src) >= n) return false;
  std::strcpy(dst, src);
  return true;
}

std::string trim(const std::string &s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// A fixed-size text field of the public struct: it must hold its NUL (a caller's struct may
// not), else the field is refused rather than read past its end.
template <size_t N>
bool text_field(const char (&field)[N], std::string &out) {
  const void *nul = std::memchr(field, '\0', N);
  if (!nul) return false;
  out.assign(field, static_cast<const char *>(nul));
  return true;
}

const char *const kModeKeys[] = {"none", "full", "baro", "clock", "clock_baro"};

}  // namespace

namespace apvt {

std::vector<std::string> split_codes(const std::string &list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= list.size()) {
    size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    const std::string item = trim(list.substr(start, end - start));
    if (!item.empty()) out.push_back(item);
    start = end + 1;
  }
  return out;
}

bool engine_config_from(const apvt_config &c, EngineConfig &e, std::string &why) {
  e = EngineConfig();
  SppConfig &s = e.spp;
  std::string text;
  const auto unterminated = [&](const char *key) {
    why = std::string(key) + ": text field without its terminating NUL";
    return false;
  };
  // The int switches are 0 or 1: any other value is an uninitialised or misread field, and
  // guessing what it meant would hide the caller's bug.
  const struct {
    const char *key;
    int value;
  } switches[] = {{"PVT.systems (use_gps)", c.use_gps},
                  {"PVT.systems (use_bds)", c.use_bds},
                  {"PVT.iono_model (iono_klobuchar)", c.iono_klobuchar},
                  {"PVT.tropo_model (tropo_saastamoinen)", c.tropo_saastamoinen},
                  {"PVT.raim_fde", c.raim_fde},
                  {"PVT.aiding", c.aiding},
                  {"PVT.height_constraint (height_paper_ellipsoid)", c.height_paper_ellipsoid},
                  {"PVT.range_bias_carry", c.range_bias_carry},
                  {"PVT.clock_aiding", c.clock_aiding},
                  {"PVT.baro_aiding", c.baro_aiding},
                  {"PVT.standstill", c.standstill}};
  for (const auto &sw : switches)
    if (sw.value != 0 && sw.value != 1) {
      why = std::string(sw.key) + ": " + std::to_string(sw.value) + " is not 0 or 1";
      return false;
    }
  s.elevation_mask_rad = c.elevation_mask_deg * kDegToRad;
  s.use_gps = c.use_gps != 0;
  s.use_bds = c.use_bds != 0;
  if (!text_field(c.gps_signals, text)) return unterminated("PVT.signal_G");
  s.gps_codes = split_codes(text);
  if (!text_field(c.bds_signals, text)) return unterminated("PVT.signal_C");
  s.bds_codes = split_codes(text);
  s.iono = c.iono_klobuchar ? IonoModel::Klobuchar : IonoModel::None;
  s.tropo = c.tropo_saastamoinen ? TropoModel::Saastamoinen : TropoModel::None;
  s.sigma_a_m = c.code_sigma_a_m;
  s.sigma_b_m = c.code_sigma_b_m;
  s.max_pdop = c.max_pdop;
  s.max_vdop = c.max_vdop;
  s.max_gdop = c.max_gdop;
  s.chi2_alpha = c.chi2_alpha;
  s.doppler_sigma_mps = c.doppler_sigma_mps;
  s.missed_detection = c.missed_detection;
  s.hal_m = c.hal_m;
  s.val_m = c.val_m;
  s.raim_fde = c.raim_fde != 0;
  if (c.mode == -1) {
    s.mode = ModePolicy::Auto;
  } else if (c.mode >= APVT_MODE_FULL && c.mode <= APVT_MODE_CLOCK_BARO) {
    s.mode = static_cast<ModePolicy>(c.mode);
  } else {
    why = "PVT.mode: " + std::to_string(c.mode) + " is not -1 (auto) or an apvt_mode 1-4";
    return false;
  }
  s.height_form = c.height_paper_ellipsoid ? HeightForm::PaperEllipsoid : HeightForm::Geodetic;
  s.integrity_risk = c.integrity_risk;
  s.max_speed_mps = c.max_speed_mps;
  e.aiding = c.aiding != 0;
  if (!text_field(c.clock_predictor, text)) return unterminated("PVT.clock_predictor");
  bool known = false;
  for (ClockPredictorChoice k : {ClockPredictorChoice::Auto, ClockPredictorChoice::Endpoint,
                                 ClockPredictorChoice::Mean, ClockPredictorChoice::Linear})
    if (text == clock_predictor_name(k)) {
      e.clock_predictor = k;
      known = true;
    }
  if (!known) {
    why = "PVT.clock_predictor: '" + text + "' is not auto, endpoint, mean or linear";
    return false;
  }
  if (!text_field(c.baro_calibration, text)) return unterminated("PVT.baro_calibration");
  known = false;
  for (BaroCalibrationChoice k : {BaroCalibrationChoice::Follow, BaroCalibrationChoice::Last,
                                  BaroCalibrationChoice::Average})
    if (text == baro_calibration_name(k)) {
      e.baro_calibration = k;
      known = true;
    }
  if (!known) {
    why = "PVT.baro_calibration: '" + text + "' is not follow, last or average";
    return false;
  }
  if (!text_field(c.estimator, text)) return unterminated("PVT.estimator");
  if (text == "snapshot") {
    e.estimator = Estimator::Snapshot;
  } else if (text == "filter") {
    e.estimator = Estimator::Filter;
  } else {
    why = "PVT.estimator: '" + text + "' is not snapshot or filter";
    return false;
  }
  if (!text_field(c.dynamics, text)) return unterminated("PVT.dynamics");
  known = false;
  for (Dynamics d : {Dynamics::Static, Dynamics::Pedestrian, Dynamics::Vehicle})
    if (text == dynamics_name(d)) {
      e.filter.dynamics = d;
      known = true;
    }
  if (!known) {
    why = "PVT.dynamics: '" + text + "' is not static, pedestrian or vehicle";
    return false;
  }
  e.filter.clock_h0 = c.clock_h0;
  e.filter.clock_h_2 = c.clock_h_2;
  e.filter.standstill = c.standstill != 0;
  e.clock_window_s = c.clock_window_s;
  e.clock_max_age_s = c.clock_max_age_s;
  e.clock_max_sigma_m = c.clock_max_sigma_m;
  e.baro_window_s = c.baro_window_s;
  e.baro_max_age_s = c.baro_max_age_s;
  e.baro_max_sample_age_s = c.baro_max_sample_age_s;
  e.baro_sensor_above_antenna_m = c.baro_sensor_above_antenna_m;
  e.range_bias_carry = c.range_bias_carry != 0;
  e.carrier_smoothing_s = c.carrier_smoothing_s;
  e.baro_drift_window_s = c.baro_drift_window_s;
  e.clock_aiding = c.clock_aiding != 0;
  e.baro_aiding = c.baro_aiding != 0;
  why = e.validate();
  return why.empty();
}

apvt_config api_config_from(const EngineConfig &e) {
  apvt_config c;
  std::memset(&c, 0, sizeof c);
  const SppConfig &s = e.spp;
  c.elevation_mask_deg = s.elevation_mask_rad * kRadToDeg;
  c.use_gps = s.use_gps;
  c.use_bds = s.use_bds;
  const auto join = [](const std::vector<std::string> &codes, char *dst, size_t n) {
    std::string t;
    for (const std::string &x : codes) t += (t.empty() ? "" : ",") + x;
    std::snprintf(dst, n, "%s", t.c_str());
  };
  join(s.gps_codes, c.gps_signals, sizeof c.gps_signals);
  join(s.bds_codes, c.bds_signals, sizeof c.bds_signals);
  c.iono_klobuchar = s.iono == IonoModel::Klobuchar;
  c.tropo_saastamoinen = s.tropo == TropoModel::Saastamoinen;
  c.code_sigma_a_m = s.sigma_a_m;
  c.code_sigma_b_m = s.sigma_b_m;
  c.max_pdop = s.max_pdop;
  c.max_vdop = s.max_vdop;
  c.max_gdop = s.max_gdop;
  c.chi2_alpha = s.chi2_alpha;
  c.doppler_sigma_mps = s.doppler_sigma_mps;
  c.missed_detection = s.missed_detection;
  c.hal_m = s.hal_m;
  c.val_m = s.val_m;
  c.raim_fde = s.raim_fde;
  c.aiding = e.aiding;
  c.mode = s.mode == ModePolicy::Auto ? -1 : static_cast<int>(s.mode);
  c.height_paper_ellipsoid = s.height_form == HeightForm::PaperEllipsoid;
  c.integrity_risk = s.integrity_risk;
  c.max_speed_mps = s.max_speed_mps;
  std::snprintf(c.clock_predictor, sizeof c.clock_predictor, "%s",
                clock_predictor_name(e.clock_predictor));
  std::snprintf(c.estimator, sizeof c.estimator, "%s", estimator_name(e.estimator));
  std::snprintf(c.dynamics, sizeof c.dynamics, "%s", dynamics_name(e.filter.dynamics));
  c.clock_h0 = e.filter.clock_h0;
  c.clock_h_2 = e.filter.clock_h_2;
  c.standstill = e.filter.standstill ? 1 : 0;
  c.clock_window_s = e.clock_window_s;
  c.clock_max_age_s = e.clock_max_age_s;
  c.clock_max_sigma_m = e.clock_max_sigma_m;
  std::snprintf(c.baro_calibration, sizeof c.baro_calibration, "%s",
                baro_calibration_name(e.baro_calibration));
  c.baro_window_s = e.baro_window_s;
  c.baro_max_age_s = e.baro_max_age_s;
  c.baro_max_sample_age_s = e.baro_max_sample_age_s;
  c.baro_sensor_above_antenna_m = e.baro_sensor_above_antenna_m;
  c.range_bias_carry = e.range_bias_carry;
  c.carrier_smoothing_s = e.carrier_smoothing_s;
  c.baro_drift_window_s = e.baro_drift_window_s;
  c.clock_aiding = e.clock_aiding;
  c.baro_aiding = e.baro_aiding;
  return c;
}

}  // namespace apvt

extern "C" {

apvt_status apvt_config_default(apvt_config *c) {
  return apvt::guarded("apvt_config_default", [&]() -> apvt_status {
    if (!c) return APVT_ERR_ARGUMENT;
    *c = apvt::api_config_from(apvt::EngineConfig());
    return APVT_OK;
  });
}

// Text to the public struct's field; the whole result is then checked by the engine's one
// validate() (through engine_config_from) before anything is changed.
static apvt_status set_field(apvt_config *c, const std::string &k, const char *value) {
  double d = 0;
  auto num = [&](double &field) {
    if (!parse_double(value, d)) return APVT_ERR_CONFIG;
    field = d;
    return APVT_OK;
  };
  auto flag = [&](int &field) { return parse_bool(value, field) ? APVT_OK : APVT_ERR_CONFIG; };
  auto text = [&](char *dst, size_t n) {
    return copy_text(dst, n, value) ? APVT_OK : APVT_ERR_CONFIG;
  };
  if (k == "PVT.implementation")
    return !std::strcmp(value, "Aided_PVT") || !std::strcmp(value, "RTKLIB_PVT") ? APVT_OK
                                                                                 : APVT_ERR_CONFIG;
  if (k == "PVT.elevation_mask") return num(c->elevation_mask_deg);
  if (k == "PVT.max_pdop") return num(c->max_pdop);
  if (k == "PVT.max_vdop") return num(c->max_vdop);
  if (k == "PVT.max_gdop") return num(c->max_gdop);
  if (k == "PVT.code_sigma_a_m") return num(c->code_sigma_a_m);
  if (k == "PVT.code_sigma_b_m") return num(c->code_sigma_b_m);
  if (k == "PVT.chi2_alpha") return num(c->chi2_alpha);
  if (k == "PVT.doppler_sigma_mps") return num(c->doppler_sigma_mps);
  if (k == "PVT.missed_detection") return num(c->missed_detection);
  if (k == "PVT.hal_m") return num(c->hal_m);
  if (k == "PVT.val_m") return num(c->val_m);
  if (k == "PVT.estimator") return text(c->estimator, sizeof c->estimator);
  if (k == "PVT.dynamics") return text(c->dynamics, sizeof c->dynamics);
  if (k == "PVT.clock_h0") return num(c->clock_h0);
  if (k == "PVT.clock_h_2") return num(c->clock_h_2);
  if (k == "PVT.standstill") return flag(c->standstill);
  if (k == "PVT.raim_fde") return flag(c->raim_fde);
  if (k == "PVT.range_bias_carry") return flag(c->range_bias_carry);
  if (k == "PVT.aiding") return flag(c->aiding);
  if (k == "PVT.clock_aiding") return flag(c->clock_aiding);
  if (k == "PVT.baro_aiding") return flag(c->baro_aiding);
  if (k == "PVT.integrity_risk") return num(c->integrity_risk);
  if (k == "PVT.max_speed_mps") return num(c->max_speed_mps);
  if (k == "PVT.clock_window_s") return num(c->clock_window_s);
  if (k == "PVT.clock_max_age_s") return num(c->clock_max_age_s);
  if (k == "PVT.clock_max_sigma_m") return num(c->clock_max_sigma_m);
  if (k == "PVT.carrier_smoothing_s") return num(c->carrier_smoothing_s);
  if (k == "PVT.baro_drift_window_s") return num(c->baro_drift_window_s);
  if (k == "PVT.baro_window_s") return num(c->baro_window_s);
  if (k == "PVT.baro_max_age_s") return num(c->baro_max_age_s);
  if (k == "PVT.baro_max_sample_age_s") return num(c->baro_max_sample_age_s);
  if (k == "PVT.baro_sensor_above_antenna_m") return num(c->baro_sensor_above_antenna_m);
  if (k == "PVT.clock_predictor") return text(c->clock_predictor, sizeof c->clock_predictor);
  if (k == "PVT.baro_calibration") return text(c->baro_calibration, sizeof c->baro_calibration);
  if (k == "PVT.mode") {
    if (!std::strcmp(value, "auto")) {
      c->mode = -1;
      return APVT_OK;
    }
    for (int m = APVT_MODE_FULL; m <= APVT_MODE_CLOCK_BARO; ++m)
      if (!std::strcmp(value, kModeKeys[m])) {
        c->mode = m;
        return APVT_OK;
      }
    return APVT_ERR_CONFIG;
  }
  if (k == "PVT.height_constraint") {
    if (!std::strcmp(value, "geodetic"))
      c->height_paper_ellipsoid = 0;
    else if (!std::strcmp(value, "ellipsoid"))
      c->height_paper_ellipsoid = 1;
    else
      return APVT_ERR_CONFIG;
    return APVT_OK;
  }
  if (k == "PVT.systems") {
    int g = 0, b = 0;
    for (const std::string &s : apvt::split_codes(value)) {
      if (s == "G")
        g = 1;
      else if (s == "C")
        b = 1;
      else
        return APVT_ERR_CONFIG;
    }
    c->use_gps = g;
    c->use_bds = b;
    return APVT_OK;
  }
  if (k == "PVT.signal_G") return text(c->gps_signals, sizeof c->gps_signals);
  if (k == "PVT.signal_C") return text(c->bds_signals, sizeof c->bds_signals);
  if (k == "PVT.iono_model") {
    if (!std::strcmp(value, "klobuchar"))
      c->iono_klobuchar = 1;
    else if (!std::strcmp(value, "none"))
      c->iono_klobuchar = 0;
    else
      return APVT_ERR_CONFIG;
    return APVT_OK;
  }
  if (k == "PVT.tropo_model") {
    if (!std::strcmp(value, "saastamoinen"))
      c->tropo_saastamoinen = 1;
    else if (!std::strcmp(value, "none"))
      c->tropo_saastamoinen = 0;
    else
      return APVT_ERR_CONFIG;
    return APVT_OK;
  }
  return APVT_ERR_CONFIG;
}

apvt_status apvt_config_check(const apvt_config *c, char *err, size_t err_len) {
  return apvt::guarded("apvt_config_check", [&]() -> apvt_status {
    if (err && err_len) err[0] = '\0';
    if (!c) return APVT_ERR_ARGUMENT;
    apvt::EngineConfig checked;
    std::string why;
    if (apvt::engine_config_from(*c, checked, why)) return APVT_OK;
    if (err && err_len) std::snprintf(err, err_len, "%s", why.c_str());
    return APVT_ERR_CONFIG;
  });
}

apvt_status apvt_config_set(apvt_config *c, const char *key, const char *value) {
  return apvt::guarded("apvt_config_set", [&]() -> apvt_status {
    if (!c || !key || !value) return APVT_ERR_ARGUMENT;
    apvt_config next = *c;
    const apvt_status st = set_field(&next, key, value);
    if (st != APVT_OK) return st;
    apvt::EngineConfig checked;
    std::string why;
    if (!apvt::engine_config_from(next, checked, why)) return APVT_ERR_CONFIG;
    *c = next;
    return APVT_OK;
  });
}

apvt_status apvt_config_load(apvt_config *c, const char *path, char *err, size_t err_len) {
  return apvt::guarded("apvt_config_load", [&]() -> apvt_status {
    if (!c || !path) return APVT_ERR_ARGUMENT;
    std::string why;
    std::ifstream in(path);
    apvt_status s = APVT_ERR_FILE;
    if (in)
      s = apvt::load_config_stream(*c, in, path, why);
    else
      why = std::string(path) + ":0: cannot open configuration file";
    if (s != APVT_OK && err && err_len) std::snprintf(err, err_len, "%s", why.c_str());
    return s;
  });
}

}  // extern "C"

apvt_status apvt::load_config_stream(apvt_config &config, std::istream &in,
                                     const std::string &name, std::string &err) {
  apvt_config *c = &config;
  auto fail = [&](apvt_status s, long line, const std::string &msg) {
    err = name + ":" + std::to_string(line) + ": " + msg;
    return s;
  };
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';' || t[0] == '[') continue;
    const size_t eq = t.find('=');
    if (eq == std::string::npos) return fail(APVT_ERR_CONFIG, n, "expected key=value");
    const std::string key = trim(t.substr(0, eq));
    std::string value = trim(t.substr(eq + 1));
    const size_t hash = value.find_first_of("#;");
    if (hash != std::string::npos) value = trim(value.substr(0, hash));
    apvt_config next = *c;
    apvt_status s = set_field(&next, key, value.c_str());
    if (s != APVT_OK) return fail(s, n, "bad key or value '" + key + "=" + value + "'");
    apvt::EngineConfig checked;
    std::string why;
    if (!apvt::engine_config_from(next, checked, why))
      return fail(APVT_ERR_CONFIG, n, "bad value '" + key + "=" + value + "': " + why);
    *c = next;
  }
  return APVT_OK;
}
