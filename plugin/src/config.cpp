#include "config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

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

}  // namespace

extern "C" {

apvt_status apvt_config_default(apvt_config *c) {
  if (!c) return APVT_ERR_ARGUMENT;
  std::memset(c, 0, sizeof *c);
  c->elevation_mask_deg = 10.0;
  c->use_gps = 1;
  c->use_bds = 1;
  std::strcpy(c->gps_signals, "C1C,C1W");
  std::strcpy(c->bds_signals, "C2I,C2Q,C2X");
  c->iono_klobuchar = 1;
  c->tropo_saastamoinen = 1;
  c->code_sigma_a_m = 0.3;
  c->code_sigma_b_m = 0.3;
  c->max_pdop = 6.0;
  c->max_vdop = 6.0;
  c->max_gdop = 30.0;
  c->chi2_alpha = 1e-3;
  c->raim_fde = 1;
  c->aiding = 1;
  c->mode = -1;
  c->height_paper_ellipsoid = 0;
  c->integrity_risk = 1e-7;
  c->max_speed_mps = 100.0;
  std::strcpy(c->clock_predictor, "auto");
  c->clock_window_s = 120.0;
  c->clock_max_age_s = 3600.0;
  std::strcpy(c->baro_calibration, "follow");
  c->baro_window_s = 120.0;
  c->baro_max_age_s = 3600.0;
  c->baro_max_sample_age_s = 600.0;
  c->baro_sensor_above_antenna_m = 0.0;
  c->range_bias_carry = 1;
  c->carrier_smoothing_s = 600.0;
  c->baro_drift_window_s = 3600.0;
  return APVT_OK;
}

apvt_status apvt_config_set(apvt_config *c, const char *key, const char *value) {
  if (!c || !key || !value) return APVT_ERR_ARGUMENT;
  const std::string k = key;
  double d = 0;
  auto num = [&](double &field, double lo, double hi) {
    if (!parse_double(value, d) || d < lo || d > hi) return APVT_ERR_CONFIG;
    field = d;
    return APVT_OK;
  };
  if (k == "PVT.implementation")
    return !std::strcmp(value, "Aided_PVT") || !std::strcmp(value, "RTKLIB_PVT") ? APVT_OK
                                                                                 : APVT_ERR_CONFIG;
  if (k == "PVT.elevation_mask") return num(c->elevation_mask_deg, -90.0, 90.0);
  if (k == "PVT.max_pdop") return num(c->max_pdop, 0.0, 1e6);
  if (k == "PVT.max_vdop") return num(c->max_vdop, 0.0, 1e6);
  if (k == "PVT.max_gdop") return num(c->max_gdop, 0.0, 1e6);
  if (k == "PVT.code_sigma_a_m") return num(c->code_sigma_a_m, 1e-4, 1e4);
  if (k == "PVT.code_sigma_b_m") return num(c->code_sigma_b_m, 0.0, 1e4);
  if (k == "PVT.chi2_alpha") return num(c->chi2_alpha, 1e-12, 0.5);
  if (k == "PVT.raim_fde") return parse_bool(value, c->raim_fde) ? APVT_OK : APVT_ERR_CONFIG;
  if (k == "PVT.range_bias_carry")
    return parse_bool(value, c->range_bias_carry) ? APVT_OK : APVT_ERR_CONFIG;
  if (k == "PVT.aiding") return parse_bool(value, c->aiding) ? APVT_OK : APVT_ERR_CONFIG;
  if (k == "PVT.integrity_risk") return num(c->integrity_risk, 1e-15, 0.5);
  if (k == "PVT.max_speed_mps") return num(c->max_speed_mps, 0.0, 1e5);
  if (k == "PVT.clock_window_s") return num(c->clock_window_s, 1.0, 86400.0);
  if (k == "PVT.clock_max_age_s") return num(c->clock_max_age_s, 1.0, 1e7);
  if (k == "PVT.carrier_smoothing_s") return num(c->carrier_smoothing_s, 0.0, 86400.0);
  if (k == "PVT.baro_drift_window_s") return num(c->baro_drift_window_s, 0.0, 86400.0);
  if (k == "PVT.baro_window_s") return num(c->baro_window_s, 1.0, 86400.0);
  if (k == "PVT.baro_max_age_s") return num(c->baro_max_age_s, 1.0, 1e7);
  if (k == "PVT.baro_max_sample_age_s") return num(c->baro_max_sample_age_s, 0.01, 1e6);
  if (k == "PVT.baro_sensor_above_antenna_m") return num(c->baro_sensor_above_antenna_m, -1e3, 1e3);
  auto one_of = [&](char *dst, size_t n, std::initializer_list<const char *> allowed) {
    for (const char *a : allowed)
      if (!std::strcmp(value, a)) return copy_text(dst, n, value) ? APVT_OK : APVT_ERR_CONFIG;
    return APVT_ERR_CONFIG;
  };
  if (k == "PVT.clock_predictor")
    return one_of(c->clock_predictor, sizeof c->clock_predictor,
                  {"auto", "endpoint", "mean", "linear"});
  if (k == "PVT.baro_calibration")
    return one_of(c->baro_calibration, sizeof c->baro_calibration, {"follow", "last", "average"});
  if (k == "PVT.mode") {
    static const char *const kModes[] = {"none", "full", "baro", "clock", "clock_baro"};
    if (!std::strcmp(value, "auto")) {
      c->mode = -1;
      return APVT_OK;
    }
    for (int m = 1; m < 5; ++m)
      if (!std::strcmp(value, kModes[m])) {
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
    if (!g && !b) return APVT_ERR_CONFIG;
    c->use_gps = g;
    c->use_bds = b;
    return APVT_OK;
  }
  if (k == "PVT.signal_G" || k == "PVT.signal_C") {
    const auto codes = apvt::split_codes(value);
    if (codes.empty()) return APVT_ERR_CONFIG;
    for (const std::string &s : codes)
      // Pseudorange codes by their RINEX 3 names ("C1C"): RINEX 2 files are renamed when read.
      if (s.size() != 3 || s[0] != 'C') return APVT_ERR_CONFIG;
    char *dst = k.back() == 'G' ? c->gps_signals : c->bds_signals;
    return copy_text(dst, sizeof c->gps_signals, value) ? APVT_OK : APVT_ERR_CONFIG;
  }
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

apvt_status apvt_config_load(apvt_config *c, const char *path, char *err, size_t err_len) {
  if (!c || !path) return APVT_ERR_ARGUMENT;
  auto fail = [&](apvt_status s, long line, const std::string &msg) {
    if (err && err_len) std::snprintf(err, err_len, "%s:%ld: %s", path, line, msg.c_str());
    return s;
  };
  std::ifstream in(path);
  if (!in) return fail(APVT_ERR_FILE, 0, "cannot open configuration file");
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
    const apvt_status s = apvt_config_set(c, key.c_str(), value.c_str());
    if (s != APVT_OK) return fail(s, n, "bad key or value '" + key + "=" + value + "'");
  }
  return APVT_OK;
}

}  // extern "C"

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

SppConfig spp_config_from(const apvt_config &c) {
  SppConfig s;
  s.elevation_mask_rad = c.elevation_mask_deg * M_PI / 180.0;
  s.use_gps = c.use_gps != 0;
  s.use_bds = c.use_bds != 0;
  s.gps_codes = split_codes(c.gps_signals);
  s.bds_codes = split_codes(c.bds_signals);
  s.iono = c.iono_klobuchar ? IonoModel::Klobuchar : IonoModel::None;
  s.tropo = c.tropo_saastamoinen ? TropoModel::Saastamoinen : TropoModel::None;
  s.sigma_a_m = c.code_sigma_a_m;
  s.sigma_b_m = c.code_sigma_b_m;
  s.max_pdop = c.max_pdop;
  s.max_vdop = c.max_vdop;
  s.max_gdop = c.max_gdop;
  s.chi2_alpha = c.chi2_alpha;
  s.raim_fde = c.raim_fde != 0;
  s.mode = c.mode < 1 ? ModePolicy::Auto : static_cast<ModePolicy>(c.mode);
  s.height_form = c.height_paper_ellipsoid ? HeightForm::PaperEllipsoid : HeightForm::Geodetic;
  s.integrity_risk = c.integrity_risk;
  s.max_speed_mps = c.max_speed_mps;
  return s;
}

}  // namespace apvt
