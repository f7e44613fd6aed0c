#include "gnss/types.hpp"

#include <cstdio>
#include <cstring>

namespace apvt {

Sys sys_from_letter(char c) {
  switch (c) {
    case 'G':
    case ' ':
      return Sys::GPS;  // RINEX 2 allows a blank system for GPS
    case 'C':
      return Sys::BDS;
    case 'E':
      return Sys::GAL;
    case 'R':
      return Sys::GLO;
    case 'J':
      return Sys::QZS;
    case 'S':
      return Sys::SBS;
    case 'I':
      return Sys::IRN;
    default:
      return Sys::Unknown;
  }
}

char sys_letter(Sys s) {
  static const char kLetters[] = "GCERJSI?";
  return kLetters[static_cast<int>(s)];
}

std::string sat_name(const SatId &s) {
  if (s.prn >= 0 && s.prn <= 99)  // every real PRN: without snprintf, called per used satellite
    return {sys_letter(s.sys), static_cast<char>('0' + s.prn / 10),
            static_cast<char>('0' + s.prn % 10)};
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02d", sys_letter(s.sys), s.prn);
  return buf;
}

double SatObs::get(const char *code) const {
  for (const ObsValue &v : values)
    if (has_code(v, code)) return v.value;
  return kNaN;
}

const SatObs *SatObsCursor::find(const SatId &sat) {
  const std::vector<SatObs> &v = epoch_.sats;
  size_t k = next_;
  while (k < v.size() && !(v[k].sat == sat)) ++k;
  if (k == v.size())
    for (k = 0; k < v.size() && !(v[k].sat == sat);) ++k;
  if (k == v.size()) return nullptr;
  next_ = k + 1;
  return &v[k];
}

}  // namespace apvt
