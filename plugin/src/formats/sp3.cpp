// SP3 reader and interpolator.
//
// References:
//   [SP3c] S. Hilla, The Extended Standard Product 3 Orbit Format (SP3-c), NGS, 2010.
//   [SP3d] S. Hilla, The Extended Standard Product 3 Orbit Format (SP3-d), IGS/NGS, 2016.
#include "formats/sp3.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formats/line_reader.hpp"  // plain or gzip

namespace apvt {

namespace {

constexpr double kSameEpoch_s = 1e-6;
/// [SP3c] "Bad or absent clock values are to be set to 999999.999999"; anything from
/// 999999 up is treated as the flag because some writers round it.
constexpr double kBadClock_us = 999999.0;
/// TAI - GPST, fixed since 1980 (GPS ICD 3.3.4).
constexpr double kTaiMinusGpst_s = 19.0;

bool parse_double(const std::string &line, size_t pos, size_t len, double &out) {
  if (pos >= line.size()) return false;
  const std::string f = line.substr(pos, len);
  const char *b = f.c_str();
  char *e = nullptr;
  out = std::strtod(b, &e);
  if (e == b) return false;
  while (*e == ' ') ++e;
  return *e == '\0' && std::isfinite(out);
}

/// Satellite id of an SP3 record; [SP3c] 2.2: a blank system letter means GPS (SP3-a).
bool parse_sat(const std::string &s, SatId &out) {
  if (s.size() < 3) return false;
  const Sys sys = sys_from_letter(s[0]);
  if (sys == Sys::Unknown) return false;
  char *e = nullptr;
  const std::string num = s.substr(1, 2);
  const long prn = std::strtol(num.c_str(), &e, 10);
  if (e == num.c_str() || prn <= 0) return false;
  out = SatId{sys, static_cast<int>(prn)};
  return true;
}

/// Offset to add to an epoch in the file's time system to get GPST; false if unsupported.
/// QZSST is aligned to GPST by definition; Galileo System Time differs from GPST by the
/// GGTO, tens of nanoseconds at most, irrelevant for orbits (and noted in diag for clocks).
bool gpst_offset(const std::string &ts, double &offset_s) {
  if (ts == "GPS" || ts == "QZS" || ts == "GAL") {
    offset_s = 0;
  } else if (ts == "BDT") {
    offset_s = -kBdtMinusGpst_s;
  } else if (ts == "TAI") {
    offset_s = -kTaiMinusGpst_s;
  } else {
    return false;
  }
  return true;
}

/// Lagrange basis weights and their time derivatives at x = 0 for nodes x[j] (seconds from
/// the evaluation epoch). The derivative is that of the same polynomial, so the velocity is
/// consistent with the interpolated positions (it is the limit of their finite difference).
void lagrange_weights(const double *x, int n, double *w, double *dw) {
  for (int j = 0; j < n; ++j) {
    double l = 1.0;
    for (int m = 0; m < n; ++m)
      if (m != j) l *= (0.0 - x[m]) / (x[j] - x[m]);
    w[j] = l;
    double d = 0.0;
    for (int i = 0; i < n; ++i) {
      if (i == j) continue;
      double p = 1.0 / (x[j] - x[i]);
      for (int m = 0; m < n; ++m)
        if (m != i && m != j) p *= (0.0 - x[m]) / (x[j] - x[m]);
      d += p;
    }
    dw[j] = d;
  }
}

}  // namespace

bool Sp3::read(const std::string &path, Diagnostics &diag) {
  LineReader in;
  if (!in.open(path)) {
    diag.add(path, 0, "cannot open SP3 file");
    return false;
  }
  return read(in, diag);
}

bool Sp3::read(LineReader &in, Diagnostics &diag) {
  const std::string &path = in.path();
  std::string line;
  if (!in.next(line) || line.size() < 3 || line[0] != '#' ||
      std::string("abcd").find(line[1]) == std::string::npos) {
    diag.add(path, in.line_number(), "not an SP3 file: first line must be '#a'..'#d'");
    return false;
  }
  version_ = line[1];
  long declared_epochs = -1;
  if (line.size() >= 39) declared_epochs = std::strtol(line.substr(32, 7).c_str(), nullptr, 10);

  bool header = true, seen_pc = false;
  std::string time_system = "GPS";
  double to_gpst_s = 0;
  GpsTime epoch;
  bool have_epoch = false;
  long n_epochs = 0;
  while (in.next(line)) {
    const long ln = in.line_number();
    if (line.empty()) continue;
    if (header) {
      if (line[0] != '*') {
        // [SP3c] line 13: "%c" file type (cols 4-5) and time system (cols 10-12). SP3-a/b
        // files have "ccc" there, meaning GPS time.
        if (line.compare(0, 2, "%c") == 0 && !seen_pc) {
          seen_pc = true;
          std::string ts = line.size() >= 12 ? line.substr(9, 3) : "";
          if (ts == "ccc" || ts == "   " || ts.empty()) ts = "GPS";
          if (!gpst_offset(ts, to_gpst_s)) {
            diag.add(path, ln,
                     "SP3 time system '" + ts + "' not supported (GPS, QZS, GAL, BDT, TAI)");
            return false;
          }
          if (ts == "GAL")
            diag.add(path, ln, "SP3 in Galileo System Time: epochs taken as GPST (GGTO ignored)");
          time_system = ts;
        }
        continue;  // '##', '+', '++', '%f', '%i', '/*' carry nothing the interpolator needs
      }
      header = false;
    }
    if (line[0] == '*') {
      int y, mo, d, h, mi;
      double s;
      // The year bounded as in the RINEX readers: a week number must fit an int.
      if (std::sscanf(line.c_str() + 1, "%d %d %d %d %d %lf", &y, &mo, &d, &h, &mi, &s) != 6 ||
          y < 1980 || y >= 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 24 ||
          mi < 0 || mi > 59 || s < 0 || s > 61) {
        diag.add(path, ln, "bad SP3 epoch line");
        ++diag.skipped_records;
        have_epoch = false;
        continue;
      }
      epoch = gps_from_civil(CivilTime{y, mo, d, h, mi, s}) + to_gpst_s;
      have_epoch = true;
      ++n_epochs;
    } else if (line[0] == 'P') {
      if (!have_epoch) {
        diag.add(path, ln, "SP3 position record without a valid epoch");
        ++diag.skipped_records;
        continue;
      }
      SatId sat;
      Eigen::Vector3d p;
      if (line.size() < 46 || !parse_sat(line.substr(1, 3), sat) ||
          !parse_double(line, 4, 14, p.x()) || !parse_double(line, 18, 14, p.y()) ||
          !parse_double(line, 32, 14, p.z())) {
        diag.add(path, ln, "bad SP3 position record");
        ++diag.skipped_records;
        continue;
      }
      // [SP3c] "Bad or absent positional values are to be set to 0.000000": not an error.
      if (p.x() == 0 && p.y() == 0 && p.z() == 0) continue;
      double clk_us = kNaN;
      if (!parse_double(line, 46, 14, clk_us) || clk_us >= kBadClock_us) clk_us = kNaN;
      add(sat, epoch, p * 1e3, clk_us * 1e-6);
    } else if (line.compare(0, 3, "EOF") == 0) {
      break;
    } else if (line[0] == 'V' || line.compare(0, 2, "EP") == 0 || line.compare(0, 2, "EV") == 0) {
      continue;  // velocities and correlations: the interpolator derives its own velocity
    } else {
      diag.add(path, ln, "unexpected SP3 line");
      ++diag.skipped_records;
    }
  }
  if (declared_epochs >= 0 && declared_epochs != n_epochs)
    diag.add(path, in.line_number(),
             "SP3 header declares " + std::to_string(declared_epochs) + " epochs, file has " +
                 std::to_string(n_epochs));
  time_system_ = time_system;
  return true;
}

void Sp3::add(const SatId &sat, const GpsTime &t, const Eigen::Vector3d &position_m,
              double clock_s) {
  std::vector<Sample> &v = by_sat_[sat];
  auto later = [](const Sample &s, const GpsTime &x) { return s.t - x < -kSameEpoch_s; };
  // Files come in time order: appending is the common case and keeps add() O(1).
  auto it = (v.empty() || v.back().t - t < -kSameEpoch_s)
                ? v.end()
                : std::lower_bound(v.begin(), v.end(), t, later);
  if (it != v.end() && std::fabs(it->t - t) <= kSameEpoch_s) return;  // duplicate epoch
  v.insert(it, Sample{t, position_m, clock_s});
}

// Interpolation: a Lagrange polynomial through kLagrangePoints = 10 consecutive samples,
// five either side of t where the data allow (shifted, never extrapolated, at the ends).
// Degree 9 over 2.25 h of 15-minute samples (about a fifth of a GPS revolution) is the
// usual IGS practice: lower degrees leave decimetres at 15 min spacing, higher ones gain
// nothing and ring at the window edges. Error budget, measured: on the real GRG product
// decimated to 30 min, 0.16 m RMS at the dropped epochs (test_orbit_realdata), which scales
// by 2^-10 to ~0.2 mm at 15 min; on a synthetic circular GPS orbit (test_sp3) < 1 mm with a
// centred window and ~1 cm in the first and last sample intervals of a file, where the
// window cannot be centred (load the neighbouring days to avoid that). Clocks are
// interpolated linearly between the two bracketing samples: clock noise is not smooth, so a
// high-degree polynomial would only amplify it.
bool Sp3::interpolate(const SatId &sat, const GpsTime &t, Sp3State &out) const {
  const auto found = by_sat_.find(sat);
  if (found == by_sat_.end()) return false;
  const std::vector<Sample> &v = found->second;
  const int n = static_cast<int>(v.size());
  constexpr int kN = kLagrangePoints;
  if (n < kN) return false;
  if (t - v.front().t < -kSameEpoch_s || t - v.back().t > kSameEpoch_s) return false;

  // k: first sample after t, so t lies in [v[k-1], v[k]].
  int k = static_cast<int>(
      std::upper_bound(v.begin(), v.end(), t,
                       [](const GpsTime &x, const Sample &s) { return x - s.t < 0; }) -
      v.begin());
  k = std::max(1, std::min(k, n - 1));
  const int start = std::max(0, std::min(k - kN / 2, n - kN));

  double x[kN], w[kN], dw[kN];
  double h_min = 1e300;
  for (int j = 0; j < kN; ++j) {
    x[j] = v[start + j].t - t;
    if (j > 0) h_min = std::min(h_min, x[j] - x[j - 1]);
  }
  // A gap around t, or more than two missing samples inside the window, would turn the
  // interpolation into an extrapolation over the gap.
  const double bracket = v[k].t - v[k - 1].t;
  if (bracket > 1.5 * h_min || x[kN - 1] - x[0] > (kN + 1) * h_min) return false;

  lagrange_weights(x, kN, w, dw);
  out.position_m.setZero();
  out.velocity_mps.setZero();
  for (int j = 0; j < kN; ++j) {
    out.position_m += w[j] * v[start + j].p;
    out.velocity_mps += dw[j] * v[start + j].p;
  }

  const Sample &a = v[k - 1], &b = v[k];
  const double fa = t - a.t;
  if (std::fabs(fa) <= kSameEpoch_s) {
    out.clock_s = a.clk;
  } else if (std::fabs(b.t - t) <= kSameEpoch_s) {
    out.clock_s = b.clk;
  } else {
    out.clock_s = a.clk + (b.clk - a.clk) * fa / bracket;  // NaN propagates
  }
  return true;
}

std::vector<SatId> Sp3::satellites() const {
  std::vector<SatId> s;
  for (const auto &kv : by_sat_) s.push_back(kv.first);
  return s;
}

std::vector<GpsTime> Sp3::epochs() const {
  std::vector<GpsTime> all;
  for (const auto &kv : by_sat_)
    for (const Sample &s : kv.second) all.push_back(s.t);
  std::sort(all.begin(), all.end());
  std::vector<GpsTime> out;
  for (const GpsTime &t : all)
    if (out.empty() || t - out.back() > kSameEpoch_s) out.push_back(t);
  return out;
}

size_t Sp3::sample_count(const SatId &sat) const {
  const auto it = by_sat_.find(sat);
  return it == by_sat_.end() ? 0 : it->second.size();
}

}  // namespace apvt
