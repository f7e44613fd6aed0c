#include "nmea.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "apvt/apvt.h"
#include "gnss/time.hpp"

namespace apvt_nmea {

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kKnotsPerMps = 3600.0 / 1852.0;

bool aided(const apvt::pvt_t &p) {
  return p.mode > APVT_MODE_FULL;
}
bool has_fix(const apvt::pvt_t &p) {
  return p.mode != APVT_MODE_NONE && std::isfinite(p.lat_deg) && std::isfinite(p.lon_deg);
}

std::string fmt(const char *f, double v) {
  if (!std::isfinite(v)) return "";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ddmm.mmmmmmm with the hemisphere: 7 decimals of minutes are 0.2 mm.
std::string angle(double deg, int deg_digits, char pos, char neg) {
  if (!std::isfinite(deg)) return ",";
  const char h = deg < 0 ? neg : pos;
  deg = std::fabs(deg);
  int d = static_cast<int>(deg);
  double m = (deg - d) * 60.0;
  if (m >= 59.99999995) {  // would print as 60.0000000
    m = 0;
    ++d;
  }
  char b[40];
  std::snprintf(b, sizeof b, "%0*d%010.7f,%c", deg_digits, d, m, h);
  return b;
}

struct Utc {
  std::string time, date;  // hhmmss.ss, ddmmyy
  int year = 0;
};

Utc utc_of(const apvt::pvt_t &p) {
  // Centiseconds first, on the GPS time line (an integer number of seconds from UTC), so that
  // 59.996 s is never written as 60.00 and the inserted second 23:59:60 still can be.
  const apvt::GpsTime gps{p.gps_week, std::round(p.gps_tow_s * 100.0) / 100.0};
  const apvt::CivilTime c = apvt::utc_from_gps(gps);
  const long long cs = std::llround(c.second * 100.0);
  char tb[48], db[16];
  std::snprintf(tb, sizeof tb, "%02d%02d%02lld.%02lld", c.hour, c.minute, cs / 100, cs % 100);
  std::snprintf(db, sizeof db, "%02d%02d%02d", c.day, c.month, c.year % 100);
  return {tb, db, c.year};
}

// Talkers and NMEA 4.10 system ids of apvt_system values.
const char *talker_of(int system) {
  switch (system) {
    case APVT_SYS_GPS:
      return "GP";
    case APVT_SYS_BDS:
      return "GB";
    case APVT_SYS_GAL:
      return "GA";
    case APVT_SYS_GLO:
      return "GL";
    case APVT_SYS_QZS:
      return "GQ";
    default:
      return "GN";
  }
}
int system_id(int system) {
  switch (system) {
    case APVT_SYS_GPS:
      return 1;
    case APVT_SYS_GLO:
      return 2;
    case APVT_SYS_GAL:
      return 3;
    case APVT_SYS_BDS:
      return 4;
    case APVT_SYS_QZS:
      return 5;
    default:
      return 0;
  }
}

// The talker of the whole solution: GN once more than one system is used.
std::string solution_talker(const apvt::pvt_t &p) {
  int sys = -1;
  for (const apvt::sat_id_t &s : p.sats) {
    if (sys >= 0 && s.system != sys) return "GN";
    sys = s.system;
  }
  return sys < 0 ? "GP" : talker_of(sys);
}

// Position covariance rotated from ECEF to east, north, up.
void enu_covariance(const apvt::pvt_t &p, double c[3][3]) {
  const double la = p.lat_deg * kDeg, lo = p.lon_deg * kDeg;
  const double R[3][3] = {
      {-std::sin(lo), std::cos(lo), 0},
      {-std::sin(la) * std::cos(lo), -std::sin(la) * std::sin(lo), std::cos(la)},
      {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) s += R[i][k] * p.covariance_ecef_m2[3 * k + l] * R[j][l];
      c[i][j] = s;
    }
}

std::string gga(const apvt::pvt_t &p, const Utc &u) {
  const bool fix = has_fix(p);
  std::string b = solution_talker(p) + "GGA," + u.time + "," +
                  (fix ? angle(p.lat_deg, 2, 'N', 'S') : ",") + "," +
                  (fix ? angle(p.lon_deg, 3, 'E', 'W') : ",") + "," +
                  std::to_string(gga_quality(p)) + ",";
  char n[8];
  std::snprintf(n, sizeof n, "%02d", std::min<int>(p.n_sats, 99));
  b += std::string(n) + "," + fmt("%.1f", p.hdop) + "," + (fix ? fmt("%.3f", p.height_m) : "") +
       ",M," + (fix ? "0.000" : "") + ",M,,";
  return sentence(b);
}

std::string rmc(const apvt::pvt_t &p, const Utc &u) {
  const bool fix = has_fix(p);
  std::string speed, course;
  if (fix && std::isfinite(p.velocity_ecef_mps[0])) {
    const double la = p.lat_deg * kDeg, lo = p.lon_deg * kDeg;
    const double *v = p.velocity_ecef_mps;
    const double e = -std::sin(lo) * v[0] + std::cos(lo) * v[1];
    const double nn = -std::sin(la) * std::cos(lo) * v[0] - std::sin(la) * std::sin(lo) * v[1] +
                      std::cos(la) * v[2];
    speed = fmt("%.3f", std::hypot(e, nn) * kKnotsPerMps);
    double c = std::atan2(e, nn) / kDeg;
    if (c < 0) c += 360;
    course = fmt("%.2f", c);
  }
  const char status = fix && p.valid ? 'A' : 'V';
  const char nav = !fix ? 'V' : p.valid ? 'S' : 'U';
  std::string b = solution_talker(p) + "RMC," + u.time + "," + status + "," +
                  (fix ? angle(p.lat_deg, 2, 'N', 'S') : ",") + "," +
                  (fix ? angle(p.lon_deg, 3, 'E', 'W') : ",") + "," + speed + "," + course + "," +
                  u.date + ",,," + rmc_mode(p) + "," + nav;
  return sentence(b);
}

std::vector<std::string> gsa(const apvt::pvt_t &p) {
  std::map<int, std::vector<int>> by_system;
  for (const apvt::sat_id_t &s : p.sats) by_system[s.system].push_back(s.prn);
  if (by_system.empty()) by_system[APVT_SYS_GPS];
  const std::string talker = by_system.size() > 1 ? "GN" : talker_of(by_system.begin()->first);
  std::vector<std::string> out;
  for (const auto &sys : by_system) {
    // Twelve satellites per sentence; a system with more continues in the next one.
    for (size_t first = 0; first == 0 || first < sys.second.size(); first += 12) {
      std::string b = talker + "GSA,A," + std::to_string(gsa_fix_type(p));
      for (size_t i = first; i < first + 12; ++i) {
        b += ",";
        if (i < sys.second.size()) {
          char n[8];
          std::snprintf(n, sizeof n, "%02d", sys.second[i]);
          b += n;
        }
      }
      b += "," + fmt("%.1f", p.pdop) + "," + fmt("%.1f", p.hdop) + "," + fmt("%.1f", p.vdop) + "," +
           std::to_string(system_id(sys.first));
      out.push_back(sentence(b));
    }
  }
  return out;
}

std::string gst(const apvt::pvt_t &p, const Utc &u) {
  std::string rms, smaj, smin, orient, sn, se, su;
  double sum = 0;
  int n = 0;
  for (const apvt::sat_view_t &v : p.view)
    if (v.used && std::isfinite(v.residual_m)) {
      sum += v.residual_m * v.residual_m;
      ++n;
    }
  if (n > 0) rms = fmt("%.3f", std::sqrt(sum / n));
  bool cov_ok = has_fix(p);
  for (double c : p.covariance_ecef_m2) cov_ok = cov_ok && std::isfinite(c);
  if (cov_ok) {
    double c[3][3];
    enu_covariance(p, c);
    // Error ellipse of the horizontal covariance: eigenvalues, and the major axis' bearing
    // from north.
    const double ee = c[0][0], nn = c[1][1], en = c[0][1];
    const double mean = 0.5 * (ee + nn), d = std::hypot(0.5 * (ee - nn), en);
    smaj = fmt("%.3f", std::sqrt(std::max(0.0, mean + d)));
    smin = fmt("%.3f", std::sqrt(std::max(0.0, mean - d)));
    double o = 0.5 * std::atan2(2 * en, nn - ee) / kDeg;
    if (o < 0) o += 180;
    orient = fmt("%.1f", o);
    sn = fmt("%.3f", std::sqrt(std::max(0.0, nn)));
    se = fmt("%.3f", std::sqrt(std::max(0.0, ee)));
    su = fmt("%.3f", std::sqrt(std::max(0.0, c[2][2])));
  }
  return sentence(solution_talker(p) + "GST," + u.time + "," + rms + "," + smaj + "," + smin + "," +
                  orient + "," + sn + "," + se + "," + su);
}

// Time and date alone. RMC has them too, but a consumer drops RMC's time with its status V
// (gpsd 3.22 reports no time at all while every fix is one not to trust): the receiver's time
// is known whether or not its position is.
std::string zda(const apvt::pvt_t &p, const Utc &u) {
  return sentence(solution_talker(p) + "ZDA," + u.time + "," + u.date.substr(0, 2) + "," +
                  u.date.substr(2, 2) + "," + std::to_string(u.year) + ",00,00");
}

std::vector<std::string> gsv(const apvt::pvt_t &p) {
  std::map<int, std::vector<const apvt::sat_view_t *>> by_system;
  for (const apvt::sat_view_t &v : p.view) by_system[v.system].push_back(&v);
  std::vector<std::string> out;
  for (const auto &sys : by_system) {
    const std::vector<const apvt::sat_view_t *> &sats = sys.second;
    const size_t total = (sats.size() + 3) / 4;
    for (size_t k = 0; k < total; ++k) {
      std::string b = std::string(talker_of(sys.first)) + "GSV," + std::to_string(total) + "," +
                      std::to_string(k + 1) + "," + std::to_string(sats.size());
      for (size_t i = 4 * k; i < std::min(sats.size(), 4 * k + 4); ++i) {
        const apvt::sat_view_t &v = *sats[i];
        char n[8];
        std::snprintf(n, sizeof n, "%02d", v.prn);
        double az = std::round(v.azimuth_deg);
        if (az >= 360) az -= 360;
        b += std::string(",") + n + "," + fmt("%02.0f", v.elevation_deg) + "," + fmt("%03.0f", az) +
             "," + fmt("%02.0f", v.cn0_dbhz);
      }
      b += ",1";  // NMEA 4.10 signal id: GPS L1 C/A, BeiDou B1I
      out.push_back(sentence(b));
    }
  }
  return out;
}

}  // namespace

std::string sentence(const std::string &body) {
  unsigned char x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X\r\n", x);
  return "$" + body + cs;
}

int gga_quality(const apvt::pvt_t &p) {
  if (!has_fix(p) || !p.valid) return 0;
  return aided(p) ? 6 : 1;
}

int gsa_fix_type(const apvt::pvt_t &p) {
  if (!has_fix(p) || !p.valid) return 1;
  return p.mode == APVT_MODE_BARO || p.mode == APVT_MODE_CLOCK_BARO ? 2 : 3;
}

char rmc_mode(const apvt::pvt_t &p) {
  if (!has_fix(p)) return 'N';
  return aided(p) ? 'E' : 'A';
}

std::vector<std::string> sentences(const apvt::pvt_t &p) {
  const Utc u = utc_of(p);
  std::vector<std::string> out = {gga(p, u), rmc(p, u)};
  for (std::string &s : gsa(p)) out.push_back(std::move(s));
  out.push_back(gst(p, u));
  out.push_back(zda(p, u));
  for (std::string &s : gsv(p)) out.push_back(std::move(s));
  return out;
}

}  // namespace apvt_nmea
