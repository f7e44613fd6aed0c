#include "formats/rinex_nav.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "formats/rinex_fields.hpp"

namespace apvt {

using namespace rinex;

namespace {

struct NavLayout {
  size_t first_col0;  ///< column of the first value on the record's first line
  size_t cont_col0;   ///< column of the first value on continuation lines
};

bool is_record_start(const std::string &l, bool v3) {
  if (v3) return !l.empty() && l[0] != ' ';
  return l.size() >= 2 && (l[0] != ' ' || l[1] != ' ');
}

/// Sanity check on the length of a record that is skipped by scanning to the next record
/// start. GLONASS grew a fourth orbit line in RINEX 3.05, so both lengths are accepted.
bool plausible_line_count(char sys, int n) {
  switch (sys) {
    case 'R':
      return n == 3 || n == 4;
    case 'S':
      return n == 3;
    case 'E':
    case 'J':
    case 'I':
    case 'G':
    case 'C':
      return n == 7;
    default:
      return true;
  }
}

bool parse_iono(const std::string &l, size_t col0, std::array<double, 4> &v) {
  for (int i = 0; i < 4; ++i)
    if (parse_fortran(l, col0 + 12 * static_cast<size_t>(i), 12, v[static_cast<size_t>(i)]) !=
        Num::Ok)
      return false;
  return true;
}

/// Moves the native week so that (week, sow) lies within half a week of ref (GPST). Needed
/// because some RINEX 2 writers give the 10-bit broadcast week, and some receivers write the
/// week of transmission rather than of toe across a week boundary.
void resolve_week(int &week, double sow, bool bds, const GpsTime &ref) {
  auto to_gps = [&](int w) { return bds ? gps_from_bdt(w, sow) : GpsTime{w, sow}; };
  const double d = to_gps(week) - ref;
  if (std::fabs(d) > 0.5 * kSecondsPerWeek)
    week -= static_cast<int>(std::lround(d / kSecondsPerWeek));
}

/// The header records after the first one: the Klobuchar sets (a set is taken when both its
/// alpha and beta parse; the first of repeated sets wins) and the leap seconds. False without
/// END OF HEADER.
bool read_nav_header(LineReader &in, const std::string &path, NavData &nav, Diagnostics &diag) {
  std::string l;
  KlobucharParams gps = nav.gps_iono, bds = nav.bds_iono;
  bool ga = false, gb = false, ba = false, bb = false;
  KlobucharParams g_new, b_new;
  bool end = false;
  while (in.next(l)) {
    const std::string_view lab = label_of(l);
    if (lab == "END OF HEADER") {
      end = true;
      break;
    }
    if (lab == "ION ALPHA" || lab == "ION BETA") {
      const bool a = lab == "ION ALPHA";
      if (parse_iono(l, 2, a ? g_new.alpha : g_new.beta))
        (a ? ga : gb) = true;
      else
        diag.add(path, in.line_number(), "bad " + std::string(lab));
    } else if (lab == "IONOSPHERIC CORR") {
      const std::string kind = l.substr(0, 4);
      std::array<double, 4> v;
      const bool wanted = kind == "GPSA" || kind == "GPSB" || kind == "BDSA" || kind == "BDSB";
      if (!wanted) continue;  // Galileo NeQuick, QZSS, IRNSS: not used by the engine
      if (!parse_iono(l, 5, v)) {
        diag.add(path, in.line_number(), "bad IONOSPHERIC CORR " + kind);
        continue;
      }
      // Files may repeat a set (3.04+ adds time marks); the first one is used.
      if (kind == "GPSA" && !ga) g_new.alpha = v, ga = true;
      if (kind == "GPSB" && !gb) g_new.beta = v, gb = true;
      if (kind == "BDSA" && !ba) b_new.alpha = v, ba = true;
      if (kind == "BDSB" && !bb) b_new.beta = v, bb = true;
    } else if (lab == "LEAP SECONDS") {
      int v;
      if (parse_int(l, 0, 6, v) == Num::Ok)
        nav.leap_seconds = v;
      else
        diag.add(path, in.line_number(), "bad LEAP SECONDS");
    }
  }
  if (!end) {
    diag.add(path, in.line_number(), "no END OF HEADER");
    return false;
  }
  if (ga && gb) {
    gps = g_new;
    gps.valid = true;
  }
  if (ba && bb) {
    bds = b_new;
    bds.valid = true;
  }
  nav.gps_iono = gps;
  nav.bds_iono = bds;
  return true;
}

/// The record's first line: toc as a calendar date in the system's own time scale.
bool parse_toc(const std::string &l, bool v3, CivilTime &toc) {
  if (v3)
    return parse_int(l, 4, 4, toc.year) == Num::Ok && parse_int(l, 9, 2, toc.month) == Num::Ok &&
           parse_int(l, 12, 2, toc.day) == Num::Ok && parse_int(l, 15, 2, toc.hour) == Num::Ok &&
           parse_int(l, 18, 2, toc.minute) == Num::Ok &&
           parse_double(l, 21, 2, toc.second) == Num::Ok;
  int yy = 0;
  const bool ok = parse_int(l, 2, 3, yy) == Num::Ok && parse_int(l, 5, 3, toc.month) == Num::Ok &&
                  parse_int(l, 8, 3, toc.day) == Num::Ok &&
                  parse_int(l, 11, 3, toc.hour) == Num::Ok &&
                  parse_int(l, 14, 3, toc.minute) == Num::Ok &&
                  parse_double(l, 17, 5, toc.second) == Num::Ok;
  toc.year = full_year(yy);
  return ok;
}

/// The broadcast orbit fields v[line][field] (line 0: af0, af1, af2) into e, in the RINEX
/// order; the native week goes to week, to be resolved against toc.
void fill_ephemeris(const double (&v)[8][4], bool bds, int prn, const CivilTime &toc_c,
                    Ephemeris &e, int &week) {
  e.sat = SatId{bds ? Sys::BDS : Sys::GPS, prn};
  // BDS toc is a BDT calendar date; BDT and GPST share the calendar arithmetic (BDT week 0
  // starts on GPS week 1356), so only the 14 s offset remains.
  e.toc = gps_from_civil(toc_c) + (bds ? -kBdtMinusGpst_s : 0.0);
  e.af0_s = v[0][0];
  e.af1_sps = v[0][1];
  e.af2_sps2 = v[0][2];
  e.iode = static_cast<int>(std::lround(v[1][0]));
  e.crs_m = v[1][1];
  e.delta_n_radps = v[1][2];
  e.m0_rad = v[1][3];
  e.cuc_rad = v[2][0];
  e.e = v[2][1];
  e.cus_rad = v[2][2];
  e.sqrt_a_sqrtm = v[2][3];
  e.toe_sow_s = v[3][0];
  e.cic_rad = v[3][1];
  e.omega0_rad = v[3][2];
  e.cis_rad = v[3][3];
  e.i0_rad = v[4][0];
  e.crc_m = v[4][1];
  e.omega_rad = v[4][2];
  e.omega_dot_radps = v[4][3];
  e.idot_radps = v[5][0];
  week = static_cast<int>(std::lround(v[5][2]));
  e.ura_m = v[6][0];
  e.health = static_cast<int>(std::lround(v[6][1]));
  e.tgd_s[0] = v[6][2];
  if (bds) {
    e.tgd_s[1] = std::isnan(v[6][3]) ? 0.0 : v[6][3];
    e.iodc = std::isnan(v[7][1]) ? 0 : static_cast<int>(std::lround(v[7][1]));  // AODC
    e.fit_interval_h = 1;
  } else {
    e.iodc = std::isnan(v[6][3]) ? 0 : static_cast<int>(std::lround(v[6][3]));
    const double fit = v[7][1];
    e.fit_interval_h = (std::isnan(fit) || fit <= 0) ? 4.0 : fit;
  }
}

/// One GPS or BDS record (its lines and their line numbers) as an Ephemeris. False, with the
/// problem reported and the record counted as skipped, when a required field is bad.
bool decode_record(const std::vector<std::string> &rec, const std::vector<long> &rec_no,
                   bool v3, char sys_c, const std::string &path, Ephemeris &e,
                   Diagnostics &diag) {
  const NavLayout lay = v3 ? NavLayout{23, 4} : NavLayout{22, 3};
  const long no = rec_no[0];
  const int nlines = static_cast<int>(rec.size()) - 1;
  const bool bds = sys_c == 'C';
  int prn = 0;
  const Num pn = v3 ? parse_int(rec[0], 1, 2, prn) : parse_int(rec[0], 0, 2, prn);
  const std::string id = v3 ? rec[0].substr(0, 3) : "G" + trimmed(rec[0], 0, 2);
  if (pn != Num::Ok || prn < 1 || prn > 63) {
    diag.add(path, no, "bad satellite number '" + id + "', record skipped");
    ++diag.skipped_records;
    return false;
  }
  if (nlines < 7) {
    diag.add(path, rec_no.back(), "record " + id + " truncated, skipped");
    ++diag.skipped_records;
    return false;
  }
  CivilTime toc_c;
  bool ok = parse_toc(rec[0], v3, toc_c);
  if (!ok || !valid_civil(toc_c)) {
    diag.add(path, no, "bad toc in record " + id + ", skipped");
    ++diag.skipped_records;
    return false;
  }
  // v[line][field]; line 0 holds af0, af1, af2 in fields 0-2.
  double v[8][4] = {};
  // Fields that may be blank: L2 codes / L2P flag (spares for BDS), IODC / TGD2, and the
  // whole last line (transmission time, fit interval / AODC).
  auto optional = [](int li, int fi) {
    return (li == 5 && (fi == 1 || fi == 3)) || (li == 6 && fi == 3) || li == 7;
  };
  ok = true;
  long bad_no = no;
  int bad_li = 0, bad_fi = 0;
  Num bad_kind = Num::Ok;
  for (int li = 0; li < 8 && ok; ++li) {
    const int nf = li == 0 ? 3 : 4;
    for (int fi = 0; fi < nf && ok; ++fi) {
      const size_t col = (li == 0 ? lay.first_col0 : lay.cont_col0) + 19 * fi;
      const Num r = parse_fortran(rec[li], col, 19, v[li][fi]);
      if (r == Num::Ok) continue;
      if (r == Num::Blank && optional(li, fi)) {
        v[li][fi] = kNaN;
        continue;
      }
      ok = false;
      bad_no = rec_no[li];
      bad_li = li;
      bad_fi = fi;
      bad_kind = r;
    }
  }
  if (!ok) {
    diag.add(
        path, bad_no,
        std::string(bad_kind == Num::Blank ? "missing" : "bad") + " value in field " +
            std::to_string(bad_fi + 1) +
            (bad_li == 0 ? " of the first line" : " of orbit line " + std::to_string(bad_li)) +
            " of record " + id + ", skipped");
    ++diag.skipped_records;
    return false;
  }
  int week = 0;
  fill_ephemeris(v, bds, prn, toc_c, e, week);
  if (e.toe_sow_s < 0 || e.toe_sow_s >= kSecondsPerWeek || week < 0) {
    diag.add(path, rec_no[3], "toe or week out of range in record " + id + ", skipped");
    ++diag.skipped_records;
    return false;
  }
  resolve_week(week, e.toe_sow_s, bds, e.toc);
  e.week = week;
  e.toe = bds ? gps_from_bdt(week, e.toe_sow_s) : GpsTime{week, e.toe_sow_s};
  const double ttr = v[7][0];
  if (std::isnan(ttr) || std::fabs(ttr) >= 9.0e8) {  // .9999E+09: unknown
    e.ttr = GpsTime{e.toe.week, kNaN};
  } else {
    // RINEX allows a negative value, meaning seconds before the start of the record's week
    // ("adjusted by -604800 to refer to the reported week"); operator+ normalises it.
    GpsTime t = (bds ? gps_from_bdt(week, 0.0) : GpsTime{week, 0.0}) + ttr;
    if (std::fabs(t - e.toe) > 0.5 * kSecondsPerWeek)
      t = t + (-std::round((t - e.toe) / kSecondsPerWeek) * kSecondsPerWeek);
    e.ttr = t;
  }
  return true;
}

}  // namespace

bool read_rinex_nav(const std::string &path, NavData &nav, Diagnostics &diag) {
  LineReader in;
  if (!in.open(path)) {
    diag.add(path, 0, "cannot open file");
    return false;
  }
  return read_rinex_nav_lines(in, nav, diag);
}

bool read_rinex_nav_lines(LineReader &in, NavData &nav, Diagnostics &diag) {
  const std::string &path = in.path();
  std::string l;
  double version = 0;
  if (!start_rinex(in, l, version, diag)) return false;
  const bool v3 = version >= 3;
  const char type = l.size() > 20 ? l[20] : ' ';
  char file_sys = 'G';
  if (v3) {
    if (type != 'N') {
      diag.add(path, 1, "not a navigation file");
      return false;
    }
    file_sys = l.size() > 40 ? l[40] : 'M';
  } else if (type == 'N') {
    file_sys = 'G';
  } else if (type == 'G') {
    file_sys = 'R';
  } else if (type == 'H') {
    file_sys = 'S';
  } else {
    diag.add(path, 1, "not a navigation file");
    return false;
  }

  if (!read_nav_header(in, path, nav, diag)) return false;
  std::vector<std::string> rec;
  std::vector<long> rec_no;
  bool stray_reported = false;
  for (;;) {
    long no;
    if (!next_numbered(in, l, no)) break;
    if (!is_record_start(l, v3)) {
      // Blank lines are harmless; other continuation lines here are left over from a broken
      // record (reported once per run of stray lines).
      if (!blank_range(l, 0, l.size()) && !stray_reported) {
        diag.add(path, no, "line outside any record, skipped");
        stray_reported = true;
      }
      continue;
    }
    stray_reported = false;
    rec.assign(1, l);
    rec_no.assign(1, no);
    // GPS/BDS records have a fixed length; others run to the next record start.
    const bool full_length = v3 ? (l[0] == 'G' || l[0] == 'C') : file_sys == 'G';
    std::string c;
    long cno;
    while (next_numbered(in, c, cno)) {
      if (is_record_start(c, v3)) {
        in.unread(std::move(c));
        break;
      }
      rec.push_back(c);
      rec_no.push_back(cno);
      if (full_length && rec.size() == 8) break;  // anything further is reported as stray
    }
    const char sys_c = v3 ? rec[0][0] : file_sys;
    const int nlines = static_cast<int>(rec.size()) - 1;
    if (sys_c != 'G' && sys_c != 'C') {
      if (!plausible_line_count(sys_c, nlines))
        diag.add(path, no,
                 "record of unexpected length (" + std::to_string(nlines) +
                     " continuation lines) for system " + std::string(1, sys_c));
      ++nav.skipped_other_systems;
      continue;
    }
    Ephemeris e;
    if (decode_record(rec, rec_no, v3, sys_c, path, e, diag)) nav.ephemerides.push_back(e);
  }
  if (in.failed()) {
    diag.add(path, in.line_number(), "read error (truncated or corrupt file)");
    return false;
  }
  return true;
}

KlobucharParams default_klobuchar() {
  KlobucharParams p;
  p.alpha = {0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06};
  p.beta = {0.1167e+06, -0.2294e+06, -0.1311e+06, 0.1049e+07};
  p.valid = true;
  return p;
}

IonoChoice choose_klobuchar(const std::vector<NavData> &navs, const GpsTime &first_epoch) {
  IonoChoice c;
  for (const NavData &n : navs) {
    const bool same_day = std::any_of(
        n.ephemerides.begin(), n.ephemerides.end(),
        [&](const Ephemeris &e) { return std::fabs(e.toe - first_epoch) < 1.5 * 86400.0; });
    if (!same_day) continue;
    if (!c.gps.valid && n.gps_iono.valid) c.gps = n.gps_iono;
    if (!c.bds.valid && n.bds_iono.valid) c.bds = n.bds_iono;
  }
  if (!c.gps.valid) {
    c.gps = default_klobuchar();
    c.gps_defaulted = true;
  }
  return c;
}
}  // namespace apvt
