#include "formats/rinex_obs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "formats/rinex_fields.hpp"

namespace apvt {

using namespace rinex;

struct RinexObsState {
  std::string path;
  std::string line, data;  ///< reused buffers: no allocation per epoch in the steady state
  std::vector<SatId> sats;
  double time_offset_s = 0;  ///< added to the file's calendar epochs to reach GPST
  int header_leap_s = -1;    ///< GPS-UTC from "LEAP SECONDS", -1 if absent
  bool have_first_obs = false;
  GpsTime first_obs;
  CivilTime first_obs_civil;
  /// UTC-based epochs ("GLO", "UTC"): the offset also grows by the leap seconds inserted
  /// after utc_leap_ref_s, the table's count where time_offset_s applies (-1: not yet known).
  bool utc_epochs = false;
  int utc_leap_ref_s = -1;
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

/// Seconds from the file's calendar epoch c to GPST.
double epoch_offset_s(RinexObsState &st, const CivilTime &c) {
  if (!st.utc_epochs) return st.time_offset_s;
  const int leap_s = gps_minus_utc_from_utc_s(c);
  if (st.utc_leap_ref_s < 0) st.utc_leap_ref_s = leap_s;  // no TIME OF FIRST OBS: this epoch
  return st.time_offset_s + (leap_s - st.utc_leap_ref_s);
}

}  // namespace

RinexObsReader::RinexObsReader() {
  keep_.fill(true);
}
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
      st.first_obs_civil = c;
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
  } else if (lab == "SYS / # / OBS TYPES" && h.version < 3) {
    // A RINEX 3 record: taken in a version 2 file, it gave some systems fewer codes than the
    // version 2 epochs carry values (read past the end of the code table, fuzz_rinex_obs).
    diag.add(st.path, no, "SYS / # / OBS TYPES in a RINEX 2 file, ignored");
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

}  // namespace

bool RinexObsReader::open(const std::string &path, Diagnostics &diag) {
  st_.reset();
  if (!in_.open(path)) {
    diag.add(path, 0, "cannot open file");
    return false;
  }
  return start(diag);
}

bool RinexObsReader::open_text(const std::string &name, std::string text, Diagnostics &diag) {
  st_.reset();
  in_.open_text(name, std::move(text));
  return start(diag);
}

bool RinexObsReader::start(Diagnostics &diag) {
  st_ = std::make_unique<RinexObsState>();
  header_ = ObsHeader{};
  RinexObsState &st = *st_;
  const std::string &path = in_.path();
  st.path = path;
  std::string &l = st.line;
  if (!start_rinex(in_, l, header_.version, diag)) return false;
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
    // RINEX "GLO" epochs are UTC. The header value (the count at the first epoch) wins over
    // the built-in table; a leap second inserted later in the file is the table's.
    st.utc_epochs = true;
    st.time_offset_s = st.header_leap_s >= 0 ? st.header_leap_s : 0.0;
    st.utc_leap_ref_s = st.header_leap_s < 0 ? 0
                        : st.have_first_obs  ? gps_minus_utc_from_utc_s(st.first_obs_civil)
                                             : -1;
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
    epoch.time = gps_from_civil(c) + epoch_offset_s(st, c);
    epoch.flag = flag;
    epoch.rcv_clock_offset_s = kNaN;
    double clk;
    if (parse_double(l, 68, 12, clk) == Num::Ok) epoch.rcv_clock_offset_s = clk;
    size_t n = 0;
    bool truncated = false;
    for (const SatId &sat : st.sats) {
      const size_t si = sys_index(sat.sys);
      // A system the version 2 types record did not cover (RINEX 2 has no IRNSS) has no code
      // for its values: its lines are consumed and it is reported, never read past the table
      // (fuzz_rinex_obs).
      const bool coded = st.codes[si].size() >= nobs;
      const bool keep = keep_[si] && coded;
      if (keep && epoch.sats.size() <= n) epoch.sats.emplace_back();
      // A satellite not kept still has its lines consumed (and the epoch's end checked).
      SatObs scratch;
      SatObs &so = keep ? epoch.sats[n] : scratch;
      if (keep) {
        so.sat = sat;
        so.values.resize(nobs);
      }
      long bad_no = 0, first_no = 0;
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
        if (k == 0) first_no = dno;
        if (bad_no || !keep) continue;  // keep consuming this satellite's lines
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
      if (keep_[si] && !coded)
        diag.add(st.path, first_no,
                 "satellite " + sat_name(sat) + " of a system without observation types, skipped");
      if (!keep) continue;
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
    epoch.time = gps_from_civil(c) + epoch_offset_s(st, c);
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
      if (!keep_[si]) continue;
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

}  // namespace apvt
