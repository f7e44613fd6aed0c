#include "rinex.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>

namespace apvt {

// ---------------------------------------------------------------------------------------------
// Line reader

struct LineReader::Impl {
  gzFile f = nullptr;
  bool failed = false;
  char buf[4096];
  ~Impl() {
    if (f) gzclose(f);
  }
};

LineReader::LineReader() = default;
LineReader::~LineReader() = default;

bool LineReader::open(const std::string &path) {
  impl_ = std::make_unique<Impl>();
  path_ = path;
  line_no_ = 0;
  impl_->f = gzopen(path.c_str(), "rb");
  if (!impl_->f) return false;
  // The default 8 kB buffer costs measurable time on 100 MB day files.
  gzbuffer(impl_->f, 1 << 17);
  return true;
}

bool LineReader::failed() const {
  return impl_ && impl_->failed;
}

bool LineReader::next(std::string &line) {
  if (has_pending_) {
    has_pending_ = false;
    line.swap(pending_);
    return true;
  }
  line.clear();
  if (!impl_ || !impl_->f) return false;
  bool any = false;
  // gzgets stops at the buffer size, so long RINEX 3 lines arrive in pieces.
  while (gzgets(impl_->f, impl_->buf, sizeof impl_->buf)) {
    any = true;
    const size_t n = std::strlen(impl_->buf);
    line.append(impl_->buf, n);
    if (n > 0 && impl_->buf[n - 1] == '\n') break;
  }
  if (!any) {
    int err = Z_OK;
    gzerror(impl_->f, &err);
    if (err != Z_OK && err != Z_STREAM_END) impl_->failed = true;
    return false;
  }
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  ++line_no_;
  return true;
}

namespace {

/// The next line and its number (for diagnostics), through LineReader's one-line push-back.
bool next_numbered(LineReader &in, std::string &line, long &no) {
  if (!in.next(line)) return false;
  no = in.line_number();
  return true;
}

// ---------------------------------------------------------------------------------------------
// Fixed-column field parsing. Fields past the end of a line are blank: writers strip
// trailing blanks, so a short line is legal and means "missing", never "malformed".

enum class Num { Ok, Blank, Bad };

bool span_of(const std::string &s, size_t pos, size_t len, const char *&b, const char *&e) {
  if (pos >= s.size()) return false;
  b = s.data() + pos;
  e = s.data() + std::min(s.size(), pos + len);
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  return b != e;
}

/// A fixed-width numeric field (double or int), leading '+' allowed, nothing else around it.
template <typename T>
Num parse_field(const std::string &s, size_t pos, size_t len, T &v) {
  const char *b, *e;
  if (!span_of(s, pos, len, b, e)) return Num::Blank;
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return (r.ec == std::errc() && r.ptr == e && b != e) ? Num::Ok : Num::Bad;
}

Num parse_double(const std::string &s, size_t pos, size_t len, double &v) {
  return parse_field(s, pos, len, v);
}

/// Navigation values use FORTRAN 'D' exponents, which from_chars does not know.
Num parse_fortran(const std::string &s, size_t pos, size_t len, double &v) {
  const char *b, *e;
  if (!span_of(s, pos, len, b, e)) return Num::Blank;
  char buf[40];
  const size_t n = static_cast<size_t>(e - b);
  if (n >= sizeof buf) return Num::Bad;
  for (size_t i = 0; i < n; ++i) buf[i] = (b[i] == 'D' || b[i] == 'd') ? 'E' : b[i];
  const char *p = buf, *q = buf + n;
  if (*p == '+') ++p;
  const auto r = std::from_chars(p, q, v);
  return (r.ec == std::errc() && r.ptr == q && p != q) ? Num::Ok : Num::Bad;
}

Num parse_int(const std::string &s, size_t pos, size_t len, int &v) {
  return parse_field(s, pos, len, v);
}

bool blank_range(const std::string &s, size_t pos, size_t len) {
  for (size_t i = pos; i < std::min(s.size(), pos + len); ++i)
    if (s[i] != ' ') return false;
  return true;
}

std::string trimmed(const std::string &s, size_t pos, size_t len) {
  const char *b, *e;
  if (!span_of(s, pos, len, b, e)) return {};
  return std::string(b, e);
}

/// Header label (columns 61-80), trailing blanks removed.
std::string_view label_of(const std::string &s) {
  if (s.size() <= 60) return {};
  std::string_view v(s.data() + 60, s.size() - 60);
  while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
  return v;
}

/// Reads 'n' adjacent fixed-width doubles, all required (header records).
bool parse_doubles(const std::string &s, size_t pos, size_t width, int n, double *out) {
  for (int i = 0; i < n; ++i)
    if (parse_double(s, pos + width * i, width, out[i]) != Num::Ok) return false;
  return true;
}

bool valid_civil(const CivilTime &c) {
  return c.year >= 1980 && c.year < 2200 && c.month >= 1 && c.month <= 12 && c.day >= 1 &&
         c.day <= 31 && c.hour >= 0 && c.hour <= 24 && c.minute >= 0 && c.minute <= 59 &&
         c.second >= 0 && c.second < 62;
}

/// RINEX 2 two-digit years (RINEX 2.11 sec. 6.5: 80-99 -> 19xx, 00-79 -> 20xx).
int full_year(int yy) {
  return yy < 80 ? yy + 2000 : (yy < 100 ? yy + 1900 : yy);
}

/// GPS - UTC [s] at a GPS-scale date, for files whose epochs are written in UTC (RINEX "GLO").
int gps_minus_utc_s(const GpsTime &t) {
  static const struct {
    int y, m;
  } kSteps[] = {{1981, 7}, {1982, 7}, {1983, 7}, {1985, 7}, {1988, 1}, {1990, 1},
                {1991, 1}, {1992, 7}, {1993, 7}, {1994, 7}, {1996, 1}, {1997, 7},
                {1999, 1}, {2006, 1}, {2009, 1}, {2012, 7}, {2015, 7}, {2017, 1}};
  int n = 0;
  for (const auto &st : kSteps)
    if (!(t < gps_from_civil(CivilTime{st.y, st.m, 1, 0, 0, 0.0}))) ++n;
  return n;
}

constexpr size_t kNumSys = static_cast<size_t>(Sys::Unknown) + 1;
size_t sys_index(Sys s) {
  return static_cast<size_t>(s);
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

/// One observation field: F14.3 value, then LLI and SSI digits (blank = 0).
bool parse_obs_field(const std::string &l, size_t pos, ObsValue &ov) {
  const Num n = parse_double(l, pos, 14, ov.value);
  if (n == Num::Bad) return false;
  if (n == Num::Blank) ov.value = kNaN;
  ov.lli = ov.ssi = 0;
  const char lli = pos + 14 < l.size() ? l[pos + 14] : ' ';
  const char ssi = pos + 15 < l.size() ? l[pos + 15] : ' ';
  if (is_digit(lli))
    ov.lli = static_cast<uint8_t>(lli - '0');
  else if (lli != ' ')
    return false;
  if (is_digit(ssi))
    ov.ssi = static_cast<uint8_t>(ssi - '0');
  else if (ssi != ' ')
    return false;
  return true;
}

/// Satellite id "G05", "G 5", " 5" (RINEX 2: blank system = GPS).
bool parse_sat(const std::string &l, size_t pos, SatId &sat) {
  if (pos + 3 > l.size()) return false;
  const char c = l[pos];
  sat.sys = sys_from_letter(c);
  if (sat.sys == Sys::Unknown) return false;
  int prn = 0;
  if (parse_int(l, pos + 1, 2, prn) != Num::Ok || prn < 1) return false;
  sat.prn = prn;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Observation reader

struct RinexObsState {
  std::string path;
  std::string line, data;  ///< reused buffers: no allocation per epoch in the steady state
  std::vector<SatId> sats;
  double time_offset_s = 0;  ///< added to the file's calendar epochs to reach GPST
  int header_leap_s = -1;    ///< GPS-UTC from "LEAP SECONDS", -1 if absent
  bool have_first_obs = false;
  GpsTime first_obs;
  /// Codes per system, as fixed-size strings ready to copy into ObsValue.
  std::array<std::vector<std::array<char, 4>>, kNumSys> codes;
  /// "SYS / SCALE FACTOR" divisor per code, 1 when none.
  std::array<std::vector<double>, kNumSys> scale;
  std::map<Sys, std::map<std::string, double>> scale_by_code;
  // Continuation state of multi-line header records.
  Sys types_sys = Sys::Unknown;
  size_t types_expected = 0;
  bool v2_types_open = false;
  Sys scale_sys = Sys::Unknown;
  double scale_value = 1;
  size_t v2_nobs = 0;
};

namespace {

const Sys kAllSys[] = {Sys::GPS, Sys::GLO, Sys::GAL, Sys::SBS, Sys::BDS, Sys::QZS};

/// RINEX 3.02 coded BDS B1I as band 1; 3.03 moved it to band 2 (band 1 became B1C). The
/// engine selects "C2I", so old names are mapped at the edge.
void rename_bds_302(std::string &code) {
  if (code.size() == 3 && code[1] == '1' && (code[2] == 'I' || code[2] == 'Q' || code[2] == 'X'))
    code[1] = '2';
}

/// Whether a RINEX 2 line is an epoch line: the fixed blanks, the decimal point of the
/// seconds and the flag digit cannot all appear in an observation line (whose F14.3 points
/// sit at columns 11, 27, ...), so this is a safe resynchronisation test.
bool plausible_v2_epoch(const std::string &l) {
  if (l.size() < 29 || l[0] != ' ' || !is_digit(l[28]) || l[26] != ' ' || l[27] != ' ')
    return false;
  if (l[28] >= '2' && l[28] <= '5' && blank_range(l, 0, 26)) return true;  // event, no epoch
  return l[3] == ' ' && l[6] == ' ' && l[9] == ' ' && l[12] == ' ' && l[18] == '.';
}

}  // namespace

RinexObsReader::RinexObsReader() = default;
RinexObsReader::~RinexObsReader() = default;

namespace {

/// RINEX 2 observation codes named by RINEX 3 (tracking mode as RINEX 3.04 sec. 5.1 and
/// RTKLIB assume for them), so one signal selection ("C1C", "C2I") serves every version:
/// GPS C1 is C/A, P1/P2 P(Y) ("W", semi-codeless as geodetic receivers report it), C2 L2C.
std::string rinex3_code(Sys sys, const std::string &c) {
  if (c.size() != 2) return c;
  const char type = c[0] == 'P' ? 'C' : c[0], band = c[1];
  const bool p_code = c[0] == 'P';
  char attr = 'X';
  switch (sys) {
    case Sys::GPS:
    case Sys::QZS:
      if (band == '1') attr = p_code ? 'W' : 'C';
      if (band == '2') attr = (p_code || type != 'C') ? 'W' : 'X';
      break;
    case Sys::GLO:
      attr = p_code ? 'P' : 'C';
      if (type != 'C' && band == '2') attr = 'P';
      break;
    case Sys::SBS:
      attr = band == '1' ? 'C' : 'I';
      break;
    case Sys::BDS:
      // RINEX 2.12 drafts wrote B1 as band 1 or 2; both are B1I, now band 2.
      return std::string{type, band == '1' ? '2' : band, 'I'};
    default:
      break;
  }
  return std::string{type, band, attr};
}

void rebuild_codes(const ObsHeader &h, RinexObsState &st) {
  for (size_t i = 0; i < kNumSys; ++i) {
    st.codes[i].clear();
    st.scale[i].clear();
  }
  for (const auto &kv : h.obs_types) {
    const size_t i = sys_index(kv.first);
    const auto sit = st.scale_by_code.find(kv.first);
    for (const std::string &raw : kv.second) {
      const std::string c = h.version < 3 ? rinex3_code(kv.first, raw) : raw;
      std::array<char, 4> a{0, 0, 0, 0};
      std::memcpy(a.data(), c.data(), std::min<size_t>(3, c.size()));
      st.codes[i].push_back(a);
      double f = 1;
      if (sit != st.scale_by_code.end()) {
        auto one = sit->second.find(raw);
        auto all = sit->second.find("*");
        if (one != sit->second.end())
          f = one->second;
        else if (all != sit->second.end())
          f = all->second;
      }
      st.scale[i].push_back(f);
    }
  }
  if (h.version < 3) {
    auto it = h.obs_types.find(Sys::GPS);
    st.v2_nobs = it == h.obs_types.end() ? 0 : it->second.size();
  }
}

/// Shared handler of obs header records, used by open() and by event records (flags 3/4
/// may carry new header records, e.g. a changed observation list).
void obs_header_line(const std::string &l, long no, ObsHeader &h, RinexObsState &st,
                     Diagnostics &diag) {
  const std::string_view lab = label_of(l);
  auto bad = [&](const char *what) { diag.add(st.path, no, std::string("bad ") + what); };
  if (lab == "MARKER NAME") {
    h.marker_name = trimmed(l, 0, 60);
  } else if (lab == "APPROX POSITION XYZ") {
    double v[3];
    if (parse_doubles(l, 0, 14, 3, v))
      h.approx_position_m = Eigen::Vector3d(v[0], v[1], v[2]);
    else
      bad("APPROX POSITION XYZ");
  } else if (lab == "ANTENNA: DELTA H/E/N") {
    double v[3];
    if (parse_doubles(l, 0, 14, 3, v))
      h.antenna_delta_hen_m = Eigen::Vector3d(v[0], v[1], v[2]);
    else
      bad("ANTENNA: DELTA H/E/N");
  } else if (lab == "INTERVAL") {
    double v;
    if (parse_double(l, 0, 10, v) == Num::Ok)
      h.interval_s = v;
    else
      bad("INTERVAL");
  } else if (lab == "LEAP SECONDS") {
    int v;
    if (parse_int(l, 0, 6, v) == Num::Ok) {
      // RINEX 3.04+ may state the value in BDT (BDT-UTC = GPS-UTC - 14).
      st.header_leap_s = trimmed(l, 24, 3) == "BDS" ? v + 14 : v;
    } else {
      bad("LEAP SECONDS");
    }
  } else if (lab == "TIME OF FIRST OBS") {
    CivilTime c;
    if (parse_int(l, 0, 6, c.year) == Num::Ok && parse_int(l, 6, 6, c.month) == Num::Ok &&
        parse_int(l, 12, 6, c.day) == Num::Ok && parse_int(l, 18, 6, c.hour) == Num::Ok &&
        parse_int(l, 24, 6, c.minute) == Num::Ok && parse_double(l, 30, 13, c.second) == Num::Ok &&
        valid_civil(c)) {
      st.first_obs = gps_from_civil(c);
      st.have_first_obs = true;
    } else {
      bad("TIME OF FIRST OBS");
    }
    const std::string ts = trimmed(l, 48, 3);
    if (!ts.empty()) h.time_system = ts;
  } else if (lab == "# / TYPES OF OBSERV" && h.version < 3) {
    int n = 0;
    const Num nn = parse_int(l, 0, 6, n);
    if (nn == Num::Ok) {
      st.v2_types_open = true;
      st.types_expected = static_cast<size_t>(std::max(0, n));
      for (Sys s : kAllSys) h.obs_types[s].clear();
    } else if (nn == Num::Bad || !st.v2_types_open) {
      bad("# / TYPES OF OBSERV");
      return;
    }
    std::vector<std::string> &v = h.obs_types[Sys::GPS];
    for (int i = 0; i < 9 && v.size() < st.types_expected; ++i) {
      const std::string c = trimmed(l, 10 + 6 * i, 2);
      if (c.empty()) break;
      v.push_back(c);
    }
    for (Sys s : kAllSys)
      if (s != Sys::GPS) h.obs_types[s] = v;
    if (v.size() >= st.types_expected) st.v2_types_open = false;
  } else if (lab == "SYS / # / OBS TYPES") {
    if (l[0] != ' ') {
      const Sys s = sys_from_letter(l[0]);
      int n = 0;
      if (s == Sys::Unknown || parse_int(l, 3, 3, n) != Num::Ok || n < 0) {
        bad("SYS / # / OBS TYPES");
        st.types_sys = Sys::Unknown;
        return;
      }
      st.types_sys = s;
      st.types_expected = static_cast<size_t>(n);
      h.obs_types[s].clear();
    } else if (st.types_sys == Sys::Unknown) {
      bad("SYS / # / OBS TYPES continuation");
      return;
    }
    std::vector<std::string> &v = h.obs_types[st.types_sys];
    for (int i = 0; i < 13 && v.size() < st.types_expected; ++i) {
      std::string c = trimmed(l, 7 + 4 * i, 3);
      if (c.empty()) break;
      if (h.version < 3.03 && st.types_sys == Sys::BDS) rename_bds_302(c);
      v.push_back(c);
    }
  } else if (lab == "SYS / SCALE FACTOR") {
    if (l[0] != ' ') {
      const Sys s = sys_from_letter(l[0]);
      int f = 0, n = 0;
      if (s == Sys::Unknown || parse_int(l, 2, 4, f) != Num::Ok || f <= 0 ||
          parse_int(l, 8, 2, n) == Num::Bad) {
        bad("SYS / SCALE FACTOR");
        st.scale_sys = Sys::Unknown;
        return;
      }
      st.scale_sys = s;
      st.scale_value = f;
      if (n <= 0) st.scale_by_code[s]["*"] = f;  // no list: all codes of the system
    }
    if (st.scale_sys == Sys::Unknown) return;
    for (int i = 0; i < 12; ++i) {
      std::string c = trimmed(l, 11 + 4 * i, 3);
      if (c.empty()) break;
      if (h.version < 3.03 && st.scale_sys == Sys::BDS) rename_bds_302(c);
      st.scale_by_code[st.scale_sys][c] = st.scale_value;
    }
  }
}

/// Opens a RINEX file and checks its first record, the same way for every file type: the
/// type letter (column 21) is left to the caller. On success `l` holds that record.
bool open_rinex(LineReader &in, const std::string &path, std::string &l, double &version,
                Diagnostics &diag) {
  if (!in.open(path)) {
    diag.add(path, 0, "cannot open file");
    return false;
  }
  if (!in.next(l)) {
    diag.add(path, 0, in.failed() ? "cannot read file (corrupt compression?)" : "empty file");
    return false;
  }
  if (label_of(l) != "RINEX VERSION / TYPE") {
    diag.add(path, 1,
             l.rfind("CRINEX", 0) == 0 || label_of(l).find("CRINEX") != std::string_view::npos
                 ? "Hatanaka-compressed (CRINEX) file: decompress it with CRX2RNX first"
                 : "not a RINEX file (no RINEX VERSION / TYPE record)");
    return false;
  }
  if (parse_double(l, 0, 9, version) != Num::Ok || version < 2 || version >= 4) {
    diag.add(path, 1, "unsupported RINEX version '" + trimmed(l, 0, 9) + "'");
    return false;
  }
  return true;
}

}  // namespace

bool RinexObsReader::open(const std::string &path, Diagnostics &diag) {
  st_ = std::make_unique<RinexObsState>();
  header_ = ObsHeader{};
  RinexObsState &st = *st_;
  st.path = path;
  std::string &l = st.line;
  if (!open_rinex(in_, path, l, header_.version, diag)) return false;
  if (l.size() <= 20 || l[20] != 'O') {
    diag.add(path, 1, "not an observation file (type column 21 is not 'O')");
    return false;
  }
  header_.file_system = (l.size() > 40 && l[40] != ' ') ? l[40] : 'G';
  header_.time_system.clear();
  bool end = false;
  while (in_.next(l)) {
    if (label_of(l) == "END OF HEADER") {
      end = true;
      break;
    }
    obs_header_line(l, in_.line_number(), header_, st, diag);
  }
  if (!end) {
    diag.add(path, in_.line_number(), "no END OF HEADER");
    return false;
  }
  if (header_.obs_types.empty()) {
    diag.add(path, in_.line_number(), "header lists no observation types");
    return false;
  }
  if (header_.time_system.empty()) {
    // RINEX 3.04 table A2: single-system files default to their system's time.
    switch (header_.file_system) {
      case 'R':
        header_.time_system = "GLO";
        break;
      case 'E':
        header_.time_system = "GAL";
        break;
      case 'C':
        header_.time_system = "BDT";
        break;
      case 'J':
        header_.time_system = "QZS";
        break;
      case 'I':
        header_.time_system = "IRN";
        break;
      default:
        header_.time_system = "GPS";
        break;
    }
  }
  const std::string &ts = header_.time_system;
  if (ts == "GPS" || ts == "GAL" || ts == "QZS" || ts == "IRN") {
    st.time_offset_s = 0;  // aligned with GPST to the ns level, same calendar
  } else if (ts == "BDT") {
    st.time_offset_s = -kBdtMinusGpst_s;
  } else if (ts == "GLO" || ts == "UTC") {
    // RINEX "GLO" epochs are UTC; the header value wins over the built-in table.
    st.time_offset_s = st.header_leap_s >= 0
                           ? st.header_leap_s
                           : (st.have_first_obs ? gps_minus_utc_s(st.first_obs) : 0.0);
    if (st.header_leap_s < 0 && !st.have_first_obs)
      diag.add(path, in_.line_number(), "UTC-based epochs without a date for leap seconds");
  } else {
    diag.add(path, in_.line_number(), "unknown time system '" + ts + "', taken as GPS");
    st.time_offset_s = 0;
  }
  rebuild_codes(header_, st);
  return true;
}

GpsTime last_epoch_time(const std::string &path, const GpsTime &fallback) {
  GpsTime last = fallback;
  Diagnostics diag;  // the caller's own reading reports the problems
  RinexObsReader r;
  ObsEpoch e;
  if (r.open(path, diag))
    while (r.next(e, diag)) last = e.time;
  return last;
}

bool RinexObsReader::next(ObsEpoch &epoch, Diagnostics &diag) {
  if (!st_) return false;
  return header_.version < 3 ? next_v2(epoch, diag) : next_v3(epoch, diag);
}

// ----- RINEX 2 ------------------------------------------------------------------------------

bool RinexObsReader::next_v2(ObsEpoch &epoch, Diagnostics &diag) {
  RinexObsState &st = *st_;
  std::string &l = st.line;
  std::string &data = st.data;
  long no = 0;
  const size_t nobs = st.v2_nobs;
  const size_t lines_per_sat = (nobs + 4) / 5;
  // Every failure resynchronises here: an epoch line cannot be mistaken for anything else,
  // so nothing good after the damage is lost.
  auto resync = [&]() {
    long dno;
    while (next_numbered(in_, data, dno))
      if (plausible_v2_epoch(data)) {
        in_.unread(data);
        return;
      }
  };
  for (;;) {
    if (!next_numbered(in_, l, no)) {
      if (in_.failed()) diag.add(st.path, in_.line_number(), "read error (truncated file?)");
      return false;
    }
    if (blank_range(l, 0, l.size())) continue;
    int flag = -1, nsat = 0;
    if (!plausible_v2_epoch(l) || (flag = l[28] - '0') > 6 ||
        parse_int(l, 29, 3, nsat) == Num::Bad || nsat < 0) {
      diag.add(st.path, no, "malformed epoch line");
      ++diag.skipped_records;
      resync();
      continue;
    }
    if (flag >= 2 && flag <= 5) {
      // Event: the count is the number of special records (header lines) that follow.
      for (int i = 0; i < nsat; ++i) {
        long dno;
        if (!next_numbered(in_, data, dno)) break;
        if (plausible_v2_epoch(data)) {
          diag.add(st.path, dno, "event record shorter than announced");
          in_.unread(data);
          break;
        }
        obs_header_line(data, dno, header_, st, diag);
      }
      rebuild_codes(header_, st);
      continue;
    }
    CivilTime c;
    int yy = 0;
    const bool time_ok =
        parse_int(l, 1, 2, yy) == Num::Ok && parse_int(l, 4, 2, c.month) == Num::Ok &&
        parse_int(l, 7, 2, c.day) == Num::Ok && parse_int(l, 10, 2, c.hour) == Num::Ok &&
        parse_int(l, 13, 2, c.minute) == Num::Ok && parse_double(l, 15, 11, c.second) == Num::Ok;
    c.year = full_year(yy);
    if (!time_ok || !valid_civil(c)) {
      diag.add(st.path, no, "malformed epoch time");
      ++diag.skipped_records;
      resync();
      continue;
    }
    // Satellite list: 12 per line, continuation lines from column 33.
    st.sats.clear();
    bool list_ok = true;
    long list_no = no;
    const std::string *src = &l;
    for (int i = 0; i < nsat && list_ok; ++i) {
      if (i > 0 && i % 12 == 0) {
        if (!next_numbered(in_, data, list_no) || plausible_v2_epoch(data) ||
            !blank_range(data, 0, 32)) {
          if (plausible_v2_epoch(data)) in_.unread(data);
          list_ok = false;
          break;
        }
        src = &data;
      }
      SatId s;
      list_ok = parse_sat(*src, 32 + 3 * static_cast<size_t>(i % 12), s);
      if (list_ok) st.sats.push_back(s);
    }
    if (!list_ok) {
      diag.add(st.path, list_no, "malformed satellite list");
      ++diag.skipped_records;
      resync();
      continue;
    }
    if (flag == 6) {  // cycle-slip records in observation format: not observations
      for (size_t i = 0; i < static_cast<size_t>(nsat) * lines_per_sat; ++i) {
        long dno;
        if (!next_numbered(in_, data, dno)) break;
        if (plausible_v2_epoch(data)) {
          in_.unread(data);
          break;
        }
      }
      continue;
    }
    epoch.time = gps_from_civil(c) + st.time_offset_s;
    epoch.flag = flag;
    epoch.rcv_clock_offset_s = kNaN;
    double clk;
    if (parse_double(l, 68, 12, clk) == Num::Ok) epoch.rcv_clock_offset_s = clk;
    size_t n = 0;
    bool truncated = false;
    for (const SatId &sat : st.sats) {
      const size_t si = sys_index(sat.sys);
      if (epoch.sats.size() <= n) epoch.sats.emplace_back();
      SatObs &so = epoch.sats[n];
      so.sat = sat;
      so.values.resize(nobs);
      long bad_no = 0;
      for (size_t k = 0; k < lines_per_sat; ++k) {
        long dno;
        if (!next_numbered(in_, data, dno)) {
          diag.add(st.path, in_.line_number(), "file ends inside an epoch");
          truncated = true;
          break;
        }
        if (plausible_v2_epoch(data)) {
          diag.add(st.path, dno, "epoch has fewer observation lines than announced");
          in_.unread(data);
          truncated = true;
          break;
        }
        if (bad_no) continue;  // keep consuming this satellite's lines
        for (size_t j = 0; j < 5 && 5 * k + j < nobs; ++j) {
          const size_t idx = 5 * k + j;
          ObsValue &ov = so.values[idx];
          ov.code = st.codes[si][idx];
          if (!parse_obs_field(data, 16 * j, ov)) {
            bad_no = dno;
            break;
          }
          if (st.scale[si][idx] != 1) ov.value /= st.scale[si][idx];
        }
        if (!bad_no && data.size() > 80 && !blank_range(data, 80, data.size() - 80)) bad_no = dno;
      }
      if (truncated) break;
      if (bad_no) {
        diag.add(st.path, bad_no, "malformed observation of " + sat_name(sat) + ", skipped");
        ++diag.skipped_records;
        continue;
      }
      ++n;
    }
    epoch.sats.resize(n);
    return true;
  }
}

// ----- RINEX 3 ------------------------------------------------------------------------------

bool RinexObsReader::next_v3(ObsEpoch &epoch, Diagnostics &diag) {
  RinexObsState &st = *st_;
  std::string &l = st.line;
  std::string &data = st.data;
  long no = 0;
  auto to_next_epoch = [&]() {
    long dno;
    while (next_numbered(in_, data, dno))
      if (!data.empty() && data[0] == '>') {
        in_.unread(data);
        return;
      }
  };
  for (;;) {
    if (!next_numbered(in_, l, no)) {
      if (in_.failed()) diag.add(st.path, in_.line_number(), "read error (truncated file?)");
      return false;
    }
    if (l.empty() || blank_range(l, 0, l.size())) continue;
    if (l[0] != '>') {
      diag.add(st.path, no, "expected an epoch line ('>'), skipping to the next one");
      ++diag.skipped_records;
      to_next_epoch();
      continue;
    }
    int flag = -1, nsat = 0;
    if (l.size() < 35 || !is_digit(l[31]) || (flag = l[31] - '0') > 6 ||
        parse_int(l, 32, 3, nsat) != Num::Ok || nsat < 0) {
      diag.add(st.path, no, "malformed epoch line");
      ++diag.skipped_records;
      to_next_epoch();
      continue;
    }
    CivilTime c;
    const bool time_ok =
        parse_int(l, 2, 4, c.year) == Num::Ok && parse_int(l, 7, 2, c.month) == Num::Ok &&
        parse_int(l, 10, 2, c.day) == Num::Ok && parse_int(l, 13, 2, c.hour) == Num::Ok &&
        parse_int(l, 16, 2, c.minute) == Num::Ok && parse_double(l, 18, 11, c.second) == Num::Ok &&
        valid_civil(c);
    if (flag >= 2) {
      // Events (2-5) carry header records; flag 6 carries cycle-slip records. Neither are
      // observations. The count is honoured but a '>' ends the block early.
      for (int i = 0; i < nsat; ++i) {
        long dno;
        if (!next_numbered(in_, data, dno)) break;
        if (!data.empty() && data[0] == '>') {
          diag.add(st.path, dno, "event record shorter than announced");
          in_.unread(data);
          break;
        }
        if (flag <= 5) obs_header_line(data, dno, header_, st, diag);
      }
      if (flag <= 5) rebuild_codes(header_, st);
      continue;
    }
    if (!time_ok) {
      diag.add(st.path, no, "malformed epoch time");
      ++diag.skipped_records;
      to_next_epoch();
      continue;
    }
    epoch.time = gps_from_civil(c) + st.time_offset_s;
    epoch.flag = flag;
    epoch.rcv_clock_offset_s = kNaN;
    double clk;
    if (parse_double(l, 41, 15, clk) == Num::Ok) epoch.rcv_clock_offset_s = clk;
    size_t n = 0;
    for (int i = 0; i < nsat; ++i) {
      long dno;
      if (!next_numbered(in_, data, dno)) {
        diag.add(st.path, in_.line_number(), "file ends inside an epoch");
        break;
      }
      if (!data.empty() && data[0] == '>') {
        diag.add(st.path, dno, "epoch has fewer satellite lines than announced");
        in_.unread(data);
        break;
      }
      SatId sat;
      if (data[0] == ' ' || !parse_sat(data, 0, sat)) {
        diag.add(st.path, dno, "malformed satellite id '" + data.substr(0, 3) + "', skipped");
        ++diag.skipped_records;
        continue;
      }
      const size_t si = sys_index(sat.sys);
      const auto &codes = st.codes[si];
      if (codes.empty()) {
        diag.add(st.path, dno, "system of " + sat_name(sat) + " not in header, skipped");
        ++diag.skipped_records;
        continue;
      }
      if (epoch.sats.size() <= n) epoch.sats.emplace_back();
      SatObs &so = epoch.sats[n];
      so.sat = sat;
      so.values.resize(codes.size());
      bool ok = true;
      for (size_t k = 0; k < codes.size() && ok; ++k) {
        ObsValue &ov = so.values[k];
        ov.code = codes[k];
        ok = parse_obs_field(data, 3 + 16 * k, ov);
        if (ok && st.scale[si][k] != 1) ov.value /= st.scale[si][k];
      }
      const size_t end = 3 + 16 * codes.size();
      if (ok && data.size() > end && !blank_range(data, end, data.size() - end)) ok = false;
      if (!ok) {
        diag.add(st.path, dno, "malformed observation line of " + sat_name(sat) + ", skipped");
        ++diag.skipped_records;
        continue;
      }
      ++n;
    }
    epoch.sats.resize(n);
    return true;
  }
}

// ---------------------------------------------------------------------------------------------
// Navigation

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

}  // namespace

bool read_rinex_nav(const std::string &path, NavData &nav, Diagnostics &diag) {
  LineReader in;
  std::string l;
  double version = 0;
  if (!open_rinex(in, path, l, version, diag)) return false;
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

  const NavLayout lay = v3 ? NavLayout{23, 4} : NavLayout{22, 3};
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
    const bool bds = sys_c == 'C';
    int prn = 0;
    const Num pn = v3 ? parse_int(rec[0], 1, 2, prn) : parse_int(rec[0], 0, 2, prn);
    const std::string id = v3 ? rec[0].substr(0, 3) : "G" + trimmed(rec[0], 0, 2);
    if (pn != Num::Ok || prn < 1 || prn > 63) {
      diag.add(path, no, "bad satellite number '" + id + "', record skipped");
      ++diag.skipped_records;
      continue;
    }
    if (nlines < 7) {
      diag.add(path, rec_no.back(), "record " + id + " truncated, skipped");
      ++diag.skipped_records;
      continue;
    }
    CivilTime toc_c;
    bool ok;
    if (v3) {
      ok = parse_int(rec[0], 4, 4, toc_c.year) == Num::Ok &&
           parse_int(rec[0], 9, 2, toc_c.month) == Num::Ok &&
           parse_int(rec[0], 12, 2, toc_c.day) == Num::Ok &&
           parse_int(rec[0], 15, 2, toc_c.hour) == Num::Ok &&
           parse_int(rec[0], 18, 2, toc_c.minute) == Num::Ok &&
           parse_double(rec[0], 21, 2, toc_c.second) == Num::Ok;
    } else {
      int yy = 0;
      ok = parse_int(rec[0], 2, 3, yy) == Num::Ok &&
           parse_int(rec[0], 5, 3, toc_c.month) == Num::Ok &&
           parse_int(rec[0], 8, 3, toc_c.day) == Num::Ok &&
           parse_int(rec[0], 11, 3, toc_c.hour) == Num::Ok &&
           parse_int(rec[0], 14, 3, toc_c.minute) == Num::Ok &&
           parse_double(rec[0], 17, 5, toc_c.second) == Num::Ok;
      toc_c.year = full_year(yy);
    }
    if (!ok || !valid_civil(toc_c)) {
      diag.add(path, no, "bad toc in record " + id + ", skipped");
      ++diag.skipped_records;
      continue;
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
      continue;
    }
    Ephemeris e;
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
    int week = static_cast<int>(std::lround(v[5][2]));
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
    if (e.toe_sow_s < 0 || e.toe_sow_s >= kSecondsPerWeek || week < 0) {
      diag.add(path, rec_no[3], "toe or week out of range in record " + id + ", skipped");
      ++diag.skipped_records;
      continue;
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
    nav.ephemerides.push_back(e);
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

// ---------------------------------------------------------------------------------------------
// Meteorological

bool read_rinex_met(const std::string &path, MetData &met, Diagnostics &diag) {
  LineReader in;
  std::string l;
  if (!open_rinex(in, path, l, met.version, diag)) return false;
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

}  // namespace apvt
