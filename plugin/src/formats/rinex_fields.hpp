// Fixed-column field parsing shared by the RINEX readers (observation, navigation,
// meteorological): private to formats/, not part of any reader's interface.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "formats/line_reader.hpp"
#include "gnss/types.hpp"

namespace apvt::rinex {

/// The next line and its number (for diagnostics), through LineReader's one-line push-back.
inline bool next_numbered(LineReader &in, std::string &line, long &no) {
  if (!in.next(line)) return false;
  no = in.line_number();
  return true;
}

// ---------------------------------------------------------------------------------------------
// Fixed-column field parsing. Fields past the end of a line are blank: writers strip
// trailing blanks, so a short line is legal and means "missing", never "malformed".

enum class Num { Ok, Blank, Bad };

inline bool span_of(const std::string &s, size_t pos, size_t len, const char *&b, const char *&e) {
  if (pos >= s.size()) return false;
  b = s.data() + pos;
  e = s.data() + std::min(s.size(), pos + len);
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  return b != e;
}

/// A fixed-width numeric field (double or int), leading '+' allowed, nothing else around it.
template <typename T>
inline Num parse_field(const std::string &s, size_t pos, size_t len, T &v) {
  const char *b, *e;
  if (!span_of(s, pos, len, b, e)) return Num::Blank;
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return (r.ec == std::errc() && r.ptr == e && b != e) ? Num::Ok : Num::Bad;
}

inline Num parse_double(const std::string &s, size_t pos, size_t len, double &v) {
  return parse_field(s, pos, len, v);
}

/// Navigation values use FORTRAN 'D' exponents, which from_chars does not know.
inline Num parse_fortran(const std::string &s, size_t pos, size_t len, double &v) {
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

inline Num parse_int(const std::string &s, size_t pos, size_t len, int &v) {
  return parse_field(s, pos, len, v);
}

inline bool blank_range(const std::string &s, size_t pos, size_t len) {
  for (size_t i = pos; i < std::min(s.size(), pos + len); ++i)
    if (s[i] != ' ') return false;
  return true;
}

inline std::string trimmed(const std::string &s, size_t pos, size_t len) {
  const char *b, *e;
  if (!span_of(s, pos, len, b, e)) return {};
  return std::string(b, e);
}

/// Header label (columns 61-80), trailing blanks removed.
inline std::string_view label_of(const std::string &s) {
  if (s.size() <= 60) return {};
  std::string_view v(s.data() + 60, s.size() - 60);
  while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
  return v;
}

/// Reads 'n' adjacent fixed-width doubles, all required (header records).
inline bool parse_doubles(const std::string &s, size_t pos, size_t width, int n, double *out) {
  for (int i = 0; i < n; ++i)
    if (parse_double(s, pos + width * i, width, out[i]) != Num::Ok) return false;
  return true;
}

inline bool valid_civil(const CivilTime &c) {
  return c.year >= 1980 && c.year < 2200 && c.month >= 1 && c.month <= 12 && c.day >= 1 &&
         c.day <= 31 && c.hour >= 0 && c.hour <= 24 && c.minute >= 0 && c.minute <= 59 &&
         c.second >= 0 && c.second < 62;
}

/// RINEX 2 two-digit years (RINEX 2.11 sec. 6.5: 80-99 -> 19xx, 00-79 -> 20xx).
inline int full_year(int yy) {
  return yy < 80 ? yy + 2000 : (yy < 100 ? yy + 1900 : yy);
}

constexpr size_t kNumSys = static_cast<size_t>(Sys::Unknown) + 1;
inline size_t sys_index(Sys s) {
  return static_cast<size_t>(s);
}

inline bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

/// Eight characters of an F14.3 integer part (columns 3-10 of the field) as blanks, an
/// optional '-' and digits, read eight at a time: in a little-endian word the first character
/// is the lowest byte, so the leading blanks are the trailing zero bytes of word ^ "        ".
/// The blanks (and the sign) become '0', every byte must then be a digit, and the digits are
/// combined pairwise in the word (10 a + b in each 16-bit lane, then 100 A + B in each 32-bit
/// lane, then 10^4 hi + lo). False where the characters are anything else (the caller then
/// reads them one by one). This is the hot loop of a whole-day run: obs files are nothing
/// but such fields.
inline bool integer_of_8(const char *p, int64_t &n, bool &negative) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  constexpr uint64_t kBlanks = 0x2020202020202020ull, kZeros = 0x3030303030303030ull;
  constexpr uint64_t kHigh = 0xF0F0F0F0F0F0F0F0ull;
  uint64_t w;
  std::memcpy(&w, p, 8);
  const uint64_t not_blank = w ^ kBlanks;
  if (not_blank == 0) return false;  // no digit
  const int lead = __builtin_ctzll(not_blank) / 8;
  const uint64_t lead_mask = lead ? ~0ull >> (64 - 8 * lead) : 0;
  w = (w & ~lead_mask) | (kZeros & lead_mask);
  negative = ((w >> (8 * lead)) & 0xFF) == '-';
  if (negative) {
    if (lead == 7) return false;  // a sign and no digit
    w = (w & ~(0xFFull << (8 * lead))) | (0x30ull << (8 * lead));
  }
  // Every byte '0'..'9': high nibble 3, and adding 6 keeps it 3.
  if ((w & kHigh) != kZeros || ((w + 0x0606060606060606ull) & kHigh) != kZeros) return false;
  uint64_t d = w - kZeros;
  d = (d * 10 + (d >> 8)) & 0x00FF00FF00FF00FFull;
  d = (d * 100 + (d >> 16)) & 0x0000FFFF0000FFFFull;
  n = static_cast<int64_t>((d & 0xFFFFFFFFull) * 10000 + (d >> 32));
  return true;
#else
  (void)p;
  (void)n;
  (void)negative;
  return false;
#endif
}

/// An F14.3 field as writers lay it out (blanks, optional '-', digits, the point in column 11,
/// three decimals) read by hand: the integer of its digits over 1000 is one correctly rounded
/// division of two exact doubles (at most 13 digits), so the same double from_chars gives.
/// Anything else goes through parse_double.
inline Num parse_f14_3(const std::string &s, size_t pos, double &v) {
  if (pos + 14 > s.size()) return parse_double(s, pos, 14, v);
  const char *p = s.data() + pos;
  if (p[10] != '.' || !is_digit(p[11]) || !is_digit(p[12]) || !is_digit(p[13]))
    return parse_double(s, pos, 14, v);
  int64_t n = 0;
  bool negative = false;
  // Up to eight integer digits (all pseudoranges, most phases) take the word path; a ninth
  // character (a sign or a digit: phases of -1e7 cycles and beyond) in front of eight digits
  // too.
  bool fast = false;
  if (p[0] == ' ') {
    if (p[1] == ' ') {
      fast = integer_of_8(p + 2, n, negative);
    } else if ((p[1] == '-' || is_digit(p[1])) && is_digit(p[2])) {
      int64_t n8;
      bool negative8;
      if (integer_of_8(p + 2, n8, negative8)) {  // p[2] a digit: eight digits, no sign
        fast = true;
        negative = p[1] == '-';
        n = negative ? n8 : (p[1] - '0') * 100000000ll + n8;
      }
    }
  }
  if (!fast) {
    int i = 0;
    while (i < 10 && p[i] == ' ') ++i;
    negative = i < 10 && p[i] == '-';
    if (negative) ++i;
    if (i == 10) return parse_double(s, pos, 14, v);  // no integer digit: ".125", "-.125"
    n = 0;
    for (; i < 10; ++i) {
      if (!is_digit(p[i])) return parse_double(s, pos, 14, v);
      n = n * 10 + (p[i] - '0');
    }
  }
  n = n * 1000 + (p[11] - '0') * 100 + (p[12] - '0') * 10 + (p[13] - '0');
  v = static_cast<double>(n) / 1000.0;
  if (negative) v = -v;  // "-0.000" is -0, as from_chars reads it
  return Num::Ok;
}

/// One observation field: F14.3 value, then LLI and SSI digits (blank = 0).
inline bool parse_obs_field(const std::string &l, size_t pos, ObsValue &ov) {
  const Num n = parse_f14_3(l, pos, ov.value);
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
inline bool parse_sat(const std::string &l, size_t pos, SatId &sat) {
  if (pos + 3 > l.size()) return false;
  const char c = l[pos];
  sat.sys = sys_from_letter(c);
  if (sat.sys == Sys::Unknown) return false;
  int prn = 0;
  if (parse_int(l, pos + 1, 2, prn) != Num::Ok || prn < 1) return false;
  sat.prn = prn;
  return true;
}


/// Checks the first record of an opened reader (a file or open_text()), the same way for
/// every file type: the type letter (column 21) is left to the caller. On success `l` holds
/// that record.
inline bool start_rinex(LineReader &in, std::string &l, double &version, Diagnostics &diag) {
  const std::string &path = in.path();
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

/// Opens a RINEX file, then start_rinex().
inline bool open_rinex(LineReader &in, const std::string &path, std::string &l, double &version,
                       Diagnostics &diag) {
  if (!in.open(path)) {
    diag.add(path, 0, "cannot open file");
    return false;
  }
  return start_rinex(in, l, version, diag);
}

}  // namespace apvt::rinex
