#include "gnss/time.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace apvt {

namespace {

// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's algorithm).
constexpr long days_from_civil(long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long>(doe) - 719468;
}

void civil_from_days(long z, int &y, int &m, int &d) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long yy = static_cast<long>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yy + (m <= 2));
}

// constexpr: other translation units may build GpsTime constants during static initialisation.
constexpr long kGpsEpochDays = days_from_civil(1980, 1, 6);

}  // namespace

GpsTime GpsTime::carried(double dt_s) const {
  GpsTime r{week, tow_s + dt_s};
  const double w = std::floor(r.tow_s / kSecondsPerWeek);
  // An offset of no time (NaN) or of millennia has no week to give: the seconds become NaN,
  // which every ordering and range check refuses, instead of an int conversion that is
  // undefined behaviour.
  if (!(std::fabs(w) < 1e6)) {
    r.tow_s = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  r.week += static_cast<int>(w);
  r.tow_s -= w * kSecondsPerWeek;
  return r;
}

GpsTime gps_from_civil(const CivilTime &c) {
  const long days = days_from_civil(c.year, c.month, c.day) - kGpsEpochDays;
  GpsTime t{static_cast<int>(days / 7), 0.0};
  if (days < 0 && days % 7) t.week -= 1;
  const long dow = days - static_cast<long>(t.week) * 7;
  t.tow_s = dow * 86400.0 + c.hour * 3600.0 + c.minute * 60.0 + c.second;
  return t + 0.0;  // normalise seconds >= 60 etc.
}

CivilTime civil_from_gps(const GpsTime &t) {
  const GpsTime n = t + 0.0;
  const long day_in_week = static_cast<long>(std::floor(n.tow_s / 86400.0));
  double sod = n.tow_s - day_in_week * 86400.0;
  CivilTime c;
  civil_from_days(kGpsEpochDays + static_cast<long>(n.week) * 7 + day_in_week, c.year, c.month,
                  c.day);
  c.hour = static_cast<int>(sod / 3600.0);
  sod -= c.hour * 3600.0;
  c.minute = static_cast<int>(sod / 60.0);
  c.second = sod - c.minute * 60.0;
  return c;
}

GpsTime gps_from_bdt(int bdt_week, double bdt_sow_s) {
  return GpsTime{bdt_week + kBdtWeekOffset, bdt_sow_s} + (-kBdtMinusGpst_s);
}

GpsTime nearest_week(double sow_s, const GpsTime &ref) {
  GpsTime t{ref.week, sow_s};
  const double d = t - ref;
  if (d > 0.5 * kSecondsPerWeek) t.week -= 1;
  if (d < -0.5 * kSecondsPerWeek) t.week += 1;
  return t;
}

namespace {

// IERS Bulletin C: the months at whose start (UTC 00:00:00) a leap second had been inserted.
const struct LeapStep {
  int y, m;
} kLeapSteps[] = {{1981, 7}, {1982, 7}, {1983, 7}, {1985, 7}, {1988, 1}, {1990, 1},
                  {1991, 1}, {1992, 7}, {1993, 7}, {1994, 7}, {1996, 1}, {1997, 7},
                  {1999, 1}, {2006, 1}, {2009, 1}, {2012, 7}, {2015, 7}, {2017, 1}};

}  // namespace

int gps_minus_utc_s(const GpsTime &t) {
  int n = 0;
  for (const LeapStep &st : kLeapSteps) {
    // UTC y-m-01 00:00:00 is n + 1 seconds later on the GPS calendar.
    if (t < gps_from_civil(CivilTime{st.y, st.m, 1, 0, 0, 0.0}) + (n + 1.0)) break;
    ++n;
  }
  return n;
}

int gps_minus_utc_from_utc_s(const CivilTime &utc) {
  int n = 0;
  for (const LeapStep &st : kLeapSteps)
    if (utc.year > st.y || (utc.year == st.y && utc.month >= st.m)) ++n;
  return n;
}

CivilTime utc_from_gps(const GpsTime &t) {
  const int n = gps_minus_utc_s(t);
  if (gps_minus_utc_s(t + 1.0) == n) return civil_from_gps(t - n);
  // Inside the inserted second: UTC is 23:59:59.x plus one.
  CivilTime c = civil_from_gps(t - (n + 1.0));
  c.second += 1.0;
  return c;
}

std::string format_civil(const GpsTime &t, int decimals) {
  // Round first so that 59.9996 s does not print as "60.000".
  const double scale = std::pow(10.0, decimals);
  const GpsTime r{t.week, std::round(t.tow_s * scale) / scale};
  const CivilTime c = civil_from_gps(r);
  char buf[64];
  // Width 2 for the integer part, plus the point and the decimals when there are any.
  std::snprintf(buf, sizeof buf, "%04d/%02d/%02d %02d:%02d:%0*.*f", c.year, c.month, c.day, c.hour,
                c.minute, decimals > 0 ? decimals + 3 : 2, decimals, c.second);
  return buf;
}

}  // namespace apvt
