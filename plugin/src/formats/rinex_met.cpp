#include "formats/rinex_met.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "formats/rinex_fields.hpp"

namespace apvt {

using namespace rinex;

bool read_rinex_met(const std::string &path, MetData &met, Diagnostics &diag) {
  LineReader in;
  if (!in.open(path)) {
    diag.add(path, 0, "cannot open file");
    return false;
  }
  return read_rinex_met_lines(in, met, diag);
}

bool read_rinex_met_lines(LineReader &in, MetData &met, Diagnostics &diag) {
  const std::string &path = in.path();
  std::string l;
  if (!start_rinex(in, l, met.version, diag)) return false;
  if (l.size() <= 20 || l[20] != 'M') {
    diag.add(path, 1, "not a meteorological file");
    return false;
  }
  met.obs_types.clear();
  size_t expected = 0;
  bool end = false;
  while (in.next(l)) {
    const std::string_view lab = label_of(l);
    if (lab == "END OF HEADER") {
      end = true;
      break;
    }
    if (lab == "# / TYPES OF OBSERV") {
      int n = 0;
      const Num r = parse_int(l, 0, 6, n);
      if (r == Num::Ok) {
        expected = static_cast<size_t>(std::max(0, n));
        met.obs_types.clear();
      } else if (r == Num::Bad) {
        diag.add(path, in.line_number(), "bad # / TYPES OF OBSERV");
        continue;
      }
      for (int i = 0; i < 9 && met.obs_types.size() < expected; ++i) {
        const std::string c = trimmed(l, 10 + 6 * static_cast<size_t>(i), 2);
        if (c.empty()) break;
        met.obs_types.push_back(c);
      }
    } else if (lab.find("SENSOR POS XYZ/H") != std::string_view::npos) {
      // Some RINEX 2.0 writers (USNO) put the type into the label too: "PR SENSOR POS...";
      // the type at columns 58-59 is the one the format defines.
      if (trimmed(l, 57, 2) != "PR") continue;
      double v[4];
      if (parse_doubles(l, 0, 14, 4, v)) {
        met.sensor_position_m = Eigen::Vector3d(v[0], v[1], v[2]);
        met.sensor_height_m = v[3];
      } else {
        diag.add(path, in.line_number(), "bad SENSOR POS XYZ/H");
      }
    }
  }
  if (!end) {
    diag.add(path, in.line_number(), "no END OF HEADER");
    return false;
  }
  const size_t nt = met.obs_types.size();
  if (nt == 0) {
    diag.add(path, in.line_number(), "header lists no observation types");
    return false;
  }
  int ipr = -1, itd = -1, ihr = -1;
  for (size_t i = 0; i < nt; ++i) {
    if (met.obs_types[i] == "PR") ipr = static_cast<int>(i);
    if (met.obs_types[i] == "TD") itd = static_cast<int>(i);
    if (met.obs_types[i] == "HR") ihr = static_cast<int>(i);
  }
  const bool v3 = met.version >= 3;
  const size_t first_col = v3 ? 20 : 18;
  std::vector<double> vals(nt);
  std::string c;
  bool have_c = false;
  long cno = 0;
  for (;;) {
    long no;
    if (have_c) {
      l.swap(c);
      no = cno;
      have_c = false;
    } else {
      if (!in.next(l)) break;
      no = in.line_number();
    }
    if (blank_range(l, 0, l.size())) continue;
    if (blank_range(l, 0, 4)) {
      diag.add(path, no, "continuation line without a record, skipped");
      continue;
    }
    CivilTime t;
    bool ok;
    if (v3) {
      ok = parse_int(l, 1, 4, t.year) == Num::Ok && parse_int(l, 6, 2, t.month) == Num::Ok &&
           parse_int(l, 9, 2, t.day) == Num::Ok && parse_int(l, 12, 2, t.hour) == Num::Ok &&
           parse_int(l, 15, 2, t.minute) == Num::Ok && parse_double(l, 18, 2, t.second) == Num::Ok;
    } else {
      int yy = 0;
      ok = parse_int(l, 0, 3, yy) == Num::Ok && parse_int(l, 3, 3, t.month) == Num::Ok &&
           parse_int(l, 6, 3, t.day) == Num::Ok && parse_int(l, 9, 3, t.hour) == Num::Ok &&
           parse_int(l, 12, 3, t.minute) == Num::Ok && parse_double(l, 15, 3, t.second) == Num::Ok;
      t.year = full_year(yy);
    }
    ok = ok && valid_civil(t);
    long bad_no = no;
    // 8 values on the first line, 10 per continuation line (4X,10F7.1).
    const std::string *src = &l;
    for (size_t i = 0; i < nt && ok; ++i) {
      size_t col;
      if (i < 8) {
        col = first_col + 7 * i;
      } else {
        if ((i - 8) % 10 == 0) {
          if (!in.next(c)) {
            ok = false;
            bad_no = in.line_number();
            break;
          }
          cno = in.line_number();
          if (!blank_range(c, 0, 4)) {  // a new record: this one is short
            have_c = true;
            ok = false;
            bad_no = cno;
            break;
          }
          src = &c;
        }
        col = 4 + 7 * ((i - 8) % 10);
        bad_no = cno;
      }
      const Num r = parse_double(*src, col, 7, vals[i]);
      if (r == Num::Bad) ok = false;
      if (r == Num::Blank || (r == Num::Ok && vals[i] <= -999.0)) vals[i] = kNaN;
    }
    if (!ok) {
      diag.add(path, bad_no, "malformed meteorological record, skipped");
      ++diag.skipped_records;
      continue;
    }
    MetSample s;
    s.time = gps_from_civil(t);
    if (ipr >= 0) s.pressure_pa = vals[static_cast<size_t>(ipr)] * 100.0;
    if (itd >= 0) s.temperature_k = vals[static_cast<size_t>(itd)] + 273.15;
    if (ihr >= 0) s.humidity_pct = vals[static_cast<size_t>(ihr)];
    met.samples.push_back(s);
  }
  if (in.failed()) {
    diag.add(path, in.line_number(), "read error (truncated or corrupt file)");
    return false;
  }
  return true;
}

void transplant_to_day(std::vector<MetSample> &samples, const GpsTime &day) {
  if (samples.empty()) return;
  std::stable_sort(samples.begin(), samples.end(),
                   [](const MetSample &a, const MetSample &b) { return a.time < b.time; });
  // One whole-day shift for the series (as apvt-solve --baro-time-of-day): times of day and
  // the order of the days stay as recorded, so the diurnal pressure tide keeps its phase and a
  // multi-day series does not fold onto one day.
  auto day_start = [](const GpsTime &t) {
    const GpsTime n = t + 0.0;
    return GpsTime{n.week, n.tow_s - std::fmod(n.tow_s, kSecondsPerDay)};
  };
  double days = std::round((day_start(day) - day_start(samples.front().time)) / kSecondsPerDay);
  // A series that runs through midnight may cover the first epoch from the evening before
  // (samples 23:50-00:10, a run from 00:02): shifted one day less it does, and is taken so.
  const GpsTime first = samples.front().time + (days - 1) * kSecondsPerDay;
  const GpsTime last = samples.back().time + (days - 1) * kSecondsPerDay;
  if (!(day < first) && !(last < day)) days -= 1;
  for (MetSample &m : samples) m.time = m.time + days * kSecondsPerDay;
}

}  // namespace apvt
