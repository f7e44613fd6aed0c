#include "experiment/solution_csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "gnss/geodesy.hpp"

namespace apvt::csv {

namespace {

const char *const kNames[kColumnCount] = {
    "week",  "tow_s", "x_m",   "y_m",   "z_m",          "lat_deg",     "lon_deg",
    "height_m", "clock_bias_m", "mode", "n_sats", "pdop", "hdop", "vdop",
    "flags", "gdop",  "tdop",  "isb_m", "chi2",         "dof",         "hpl_m",
    "vpl_m", "valid", "clock_age_s", "baro_age_s", "baro_height_m", "phase", "window",
    "sats", "vx_mps", "vy_mps", "vz_mps", "clock_drift_mps"};

std::string num(double v, int prec) {
  if (!std::isfinite(v)) return "";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// Appends v with `prec` decimals (nothing when not finite), then a comma. std::to_chars is
// specified to give printf's "%.*f" text exactly, without printf's locale and format parsing
// (a tenth of a whole-day run went to snprintf here).
// Still a twentieth of a day's run, so most numbers take an integer path that gives the same
// text: the scaled value a = |v| 10^prec is one rounding (at most 0.001 off below 1e13) from
// the exact one, so rounding a to the nearest integer is the exact decimal rounding unless a
// lies within 0.01 of a half; those, and larger values, go to to_chars.
bool append_fixed_integer(std::string &o, double v, int prec) {
  static constexpr double kScale[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  static constexpr uint64_t kScaleInt[] = {1ull,      10ull,      100ull,      1000ull,
                                           10000ull,  100000ull,  1000000ull,  10000000ull,
                                           100000000ull, 1000000000ull};
  if (prec < 0 || prec > 9) return false;
  const double a = std::fabs(v) * kScale[prec];
  if (!(a < 1e13)) return false;
  const double whole = std::floor(a);
  const double frac = a - whole;  // exact: a and its floor share the exponent range
  if (std::fabs(frac - 0.5) < 0.01) return false;
  const uint64_t q = static_cast<uint64_t>(whole) + (frac > 0.5 ? 1 : 0);
  char b[40];
  char *p = b;
  if (std::signbit(v)) *p++ = '-';  // to_chars writes -0.0000 for a negative that rounds to 0
  p = std::to_chars(p, b + sizeof b, q / kScaleInt[prec]).ptr;
  if (prec > 0) {
    *p++ = '.';
    uint64_t f = q % kScaleInt[prec];
    for (int k = prec - 1; k >= 0; --k) {
      p[k] = static_cast<char>('0' + f % 10);
      f /= 10;
    }
    p += prec;
  }
  o.append(b, p);
  return true;
}

void add_num(std::string &o, double v, int prec) {
  if (std::isfinite(v) && !append_fixed_integer(o, v, prec)) {
    char b[352];  // DBL_MAX in fixed notation has 309 digits, plus sign, point and decimals
    const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::fixed, prec);
    o.append(b, r.ptr);
  }
  o += ',';
}

void add_int(std::string &o, long v) {
  char b[24];
  const auto r = std::to_chars(b, b + sizeof b, v);
  o.append(b, r.ptr);
  o += ',';
}

void add_text(std::string &o, const char *v) {
  o += v;
  o += ',';
}

}  // namespace

const char *column_name(Column c) {
  return c >= 0 && c < kColumnCount ? kNames[c] : "";
}

std::string header() {
  std::string h;
  for (int c = 0; c < kColumnCount; ++c) h += (c ? "," : "") + std::string(kNames[c]);
  return h;
}

Record record_of(const Solution &sol, Phase phase, int window) {
  Record r;
  r.time = sol.time;
  r.mode = sol.mode;
  r.valid = sol.valid;
  r.n_sats = sol.n_sats;
  r.dop = sol.dop;
  r.flags = sol.flags;
  r.chi2 = sol.chi2;
  r.dof = sol.dof;
  r.clock_age_s = sol.clock_age_s;
  r.baro_age_s = sol.baro_age_s;
  r.baro_height_m = sol.baro_height_m;
  r.phase = phase;
  r.window = window;
  if (sol.mode != SolutionMode::None) {
    r.position_m = sol.position_m;
    const Geodetic g = enu_frame(sol.position_m).geo;  // the solve's last conversion
    r.lat_deg = g.lat_rad * kRadToDeg;
    r.lon_deg = g.lon_rad * kRadToDeg;
    r.height_m = g.height_m;
    r.clock_bias_m = sol.clock_bias_m;
    r.isb_m = sol.isb_m;
    r.hpl_m = sol.hpl_m;
    r.vpl_m = sol.vpl_m;
    r.velocity_mps = sol.velocity_mps;
    r.clock_drift_mps = sol.clock_drift_mps;
  }
  for (const SatUse &u : sol.sats)
    if (u.used) {
      if (!r.sats.empty()) r.sats += ' ';
      r.sats += sat_name(u.sat);
    }
  return r;
}

std::string format_row(const Record &r) {
  std::string o;
  o.reserve(256 + r.sats.size());
  add_int(o, r.time.week);
  if (std::isfinite(r.time.tow_s)) {
    add_num(o, r.time.tow_s, 3);
  } else {  // never in a solution; written as before ("nan")
    char b[16];
    std::snprintf(b, sizeof b, "%.3f,", r.time.tow_s);
    o += b;
  }
  add_num(o, r.position_m.x(), 4);
  add_num(o, r.position_m.y(), 4);
  add_num(o, r.position_m.z(), 4);
  add_num(o, r.lat_deg, 9);
  add_num(o, r.lon_deg, 9);
  add_num(o, r.height_m, 4);
  add_num(o, r.clock_bias_m, 4);
  add_text(o, mode_name(r.mode));
  add_int(o, r.n_sats);
  add_num(o, r.dop.pdop, 3);
  add_num(o, r.dop.hdop, 3);
  add_num(o, r.dop.vdop, 3);
  add_int(o, r.flags);
  add_num(o, r.dop.gdop, 3);
  add_num(o, r.dop.tdop, 3);
  add_num(o, r.isb_m, 4);
  add_num(o, r.chi2, 3);
  add_int(o, r.dof);
  add_num(o, r.hpl_m, 3);
  add_num(o, r.vpl_m, 3);
  add_text(o, r.valid ? "1" : "0");
  add_num(o, r.clock_age_s, 1);
  add_num(o, r.baro_age_s, 1);
  add_num(o, r.baro_height_m, 3);
  add_text(o, phase_name(r.phase));
  if (r.window >= 0)
    add_int(o, r.window);
  else
    o += ',';
  o += r.sats;
  o += ',';
  add_num(o, r.velocity_mps.x(), 4);
  add_num(o, r.velocity_mps.y(), 4);
  add_num(o, r.velocity_mps.z(), 4);
  add_num(o, r.clock_drift_mps, 4);
  o.pop_back();  // the last column has no comma after it
  return o;
}

namespace {

std::vector<std::string> split_fields(const std::string &line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  f.push_back(cur);
  return f;
}

// Empty is NaN (the writer's "absent"); anything else must be a whole number.
bool number(const std::string &s, double &v) {
  if (s.empty()) {
    v = kNaN;
    return true;
  }
  char *end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

bool read_records(std::istream &in, const std::string &name, std::vector<Record> &out,
                  std::string &err) {
  std::string line;
  if (!std::getline(in, line)) {
    err = name + ": empty file";
    return false;
  }
  const std::vector<std::string> head = split_fields(line);
  int col[kColumnCount];
  for (int c = 0; c < kColumnCount; ++c) {
    col[c] = -1;
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == kNames[c]) col[c] = static_cast<int>(i);
  }
  for (Column need : {kWeek, kTow, kX, kY, kZ, kMode})
    if (col[need] < 0) {
      err = name + ":1: header lacks column '" + kNames[need] + "' (not a solution CSV?)";
      return false;
    }
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = split_fields(line);
    const auto at = [&](Column c) -> std::string {
      return col[c] >= 0 && static_cast<size_t>(col[c]) < f.size() ? f[static_cast<size_t>(col[c])]
                                                                   : std::string();
    };
    Record r;
    double v[kColumnCount];
    const Column numeric[] = {kWeek, kTow,  kX,   kY,    kZ,    kLat,  kLon,  kHeight,
                              kClockBias,   kNSats, kPdop, kHdop, kVdop, kFlags, kGdop,
                              kTdop, kIsb,  kChi2, kDof, kHpl,  kVpl,  kValid, kClockAge,
                              kBaroAge,     kBaroHeight, kWindow, kVx, kVy, kVz, kClockDrift};
    for (Column c : numeric)
      if (!number(at(c), v[c])) {
        err = name + ":" + std::to_string(lineno) + ": bad " + kNames[c] + " '" + at(c) + "'";
        return false;
      }
    if (!std::isfinite(v[kWeek]) || !std::isfinite(v[kTow]) || !mode_from_name(at(kMode), r.mode)) {
      err = name + ":" + std::to_string(lineno) + ": bad week, tow_s or mode";
      return false;
    }
    const auto whole = [&](Column c) { return std::isfinite(v[c]) ? static_cast<long>(v[c]) : 0L; };
    r.time = GpsTime{static_cast<int>(v[kWeek]), v[kTow]};
    r.position_m = Eigen::Vector3d(v[kX], v[kY], v[kZ]);
    r.lat_deg = v[kLat];
    r.lon_deg = v[kLon];
    r.height_m = v[kHeight];
    r.clock_bias_m = v[kClockBias];
    r.isb_m = v[kIsb];
    r.n_sats = static_cast<int>(whole(kNSats));
    r.dop.pdop = v[kPdop];
    r.dop.hdop = v[kHdop];
    r.dop.vdop = v[kVdop];
    r.dop.gdop = v[kGdop];
    r.dop.tdop = v[kTdop];
    r.flags = static_cast<uint32_t>(whole(kFlags));
    r.chi2 = v[kChi2];
    r.dof = static_cast<int>(whole(kDof));
    r.hpl_m = v[kHpl];
    r.vpl_m = v[kVpl];
    r.valid = whole(kValid) == 1;
    r.clock_age_s = v[kClockAge];
    r.baro_age_s = v[kBaroAge];
    r.baro_height_m = v[kBaroHeight];
    const std::string ph = at(kPhase);
    r.phase = ph == phase_name(Phase::Open)      ? Phase::Open
              : ph == phase_name(Phase::Blocked) ? Phase::Blocked
                                                 : Phase::Outside;
    r.window = std::isfinite(v[kWindow]) ? static_cast<int>(v[kWindow]) : -1;
    r.sats = at(kSats);
    r.velocity_mps = Eigen::Vector3d(v[kVx], v[kVy], v[kVz]);
    r.clock_drift_mps = v[kClockDrift];
    out.push_back(r);
  }
  return true;
}

namespace {
const char *const kTruthNames[] = {"week",   "tow_s",  "x_m",          "y_m",
                                   "z_m",    "vx_mps", "vy_mps",       "vz_mps",
                                   "clock_bias_m", "clock_drift_mps"};
constexpr int kTruthColumns = 10;
}  // namespace

std::string truth_header() {
  std::string h;
  for (int c = 0; c < kTruthColumns; ++c) h += (c ? "," : "") + std::string(kTruthNames[c]);
  return h;
}

std::string format_truth_row(const TruthRow &r) {
  return std::to_string(r.time.week) + "," + num(r.time.tow_s, 3) + "," +
         num(r.position_m.x(), 4) + "," + num(r.position_m.y(), 4) + "," +
         num(r.position_m.z(), 4) + "," + num(r.velocity_mps.x(), 4) + "," +
         num(r.velocity_mps.y(), 4) + "," + num(r.velocity_mps.z(), 4) + "," +
         num(r.clock_bias_m, 4) + "," + num(r.clock_drift_mps, 6);
}

bool read_truth(std::istream &in, const std::string &name, std::vector<TruthRow> &out,
                std::string &err) {
  std::string line;
  if (!std::getline(in, line)) {
    err = name + ": empty file";
    return false;
  }
  const std::vector<std::string> head = split_fields(line);
  int col[kTruthColumns];
  for (int c = 0; c < kTruthColumns; ++c) {
    col[c] = -1;
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == kTruthNames[c]) col[c] = static_cast<int>(i);
    if (c < 5 && col[c] < 0) {
      err = name + ":1: header lacks column '" + kTruthNames[c] + "' (not a truth CSV?)";
      return false;
    }
  }
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = split_fields(line);
    double v[kTruthColumns];
    for (int c = 0; c < kTruthColumns; ++c) {
      const std::string s =
          col[c] >= 0 && static_cast<size_t>(col[c]) < f.size() ? f[static_cast<size_t>(col[c])] : "";
      if (!number(s, v[c]) || (c < 5 && !std::isfinite(v[c]))) {
        err = name + ":" + std::to_string(lineno) + ": bad " + kTruthNames[c] + " '" + s + "'";
        return false;
      }
    }
    TruthRow r;
    r.time = GpsTime{static_cast<int>(v[0]), v[1]};
    r.position_m = Eigen::Vector3d(v[2], v[3], v[4]);
    r.velocity_mps = Eigen::Vector3d(v[5], v[6], v[7]);
    r.clock_bias_m = v[8];
    r.clock_drift_mps = v[9];
    out.push_back(r);
  }
  if (out.empty()) {
    err = name + ": no truth rows";
    return false;
  }
  return true;
}

}  // namespace apvt::csv
