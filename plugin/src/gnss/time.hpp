// GNSS time scales. Everything inside the engine runs on GPS time (GPST) held as
// week + seconds of week; BeiDou time (BDT) and civil dates are converted at the edges.
#pragma once

#include <cstdint>
#include <string>

#include "gnss/constants.hpp"

namespace apvt {

/// GPS time as week number (no rollover, counted from 1980-01-06) and seconds of week.
/// Week + tow rather than one double so that differences stay exact to < 1 ns over decades.
struct GpsTime {
  int week = 0;
  double tow_s = 0.0;

  /// Seconds from b to *this.
  double operator-(const GpsTime &b) const {
    return (week - b.week) * kSecondsPerWeek + (tow_s - b.tow_s);
  }
  /// Week carried; an offset that is NaN or beyond a million weeks gives NaN seconds.
  /// Inline for the usual sum that stays within the week (light times, clock offsets,
  /// epoch steps: several per satellite and epoch); the carry is out of line.
  GpsTime operator+(double dt_s) const {
    const double t = tow_s + dt_s;
    if (t > 0.0 && t < kSecondsPerWeek) return GpsTime{week, t};  // 0 (and -0) carried
    return carried(dt_s);
  }
  GpsTime operator-(double dt_s) const { return *this + (-dt_s); }
  bool operator<(const GpsTime &b) const { return (*this - b) < 0.0; }
  bool operator==(const GpsTime &b) const { return week == b.week && tow_s == b.tow_s; }

 private:
  GpsTime carried(double dt_s) const;
};

/// Civil calendar date/time in the same time scale (no leap seconds applied: RINEX epochs are
/// written in the system's own time scale, so this is a pure calendar conversion).
struct CivilTime {
  int year = 1980, month = 1, day = 6, hour = 0, minute = 0;
  double second = 0.0;
};

GpsTime gps_from_civil(const CivilTime &c);
CivilTime civil_from_gps(const GpsTime &t);

/// BDT epoch (BDT week, seconds of BDT week) to GPST.
GpsTime gps_from_bdt(int bdt_week, double bdt_sow_s);

/// Resolve a broadcast seconds-of-week value (toe, toc) against a nearby reference time so
/// that week rollovers between the reference and the value are handled: the returned time is
/// the one within half a week of ref.
GpsTime nearest_week(double sow_s, const GpsTime &ref);

/// GPS - UTC [s] (the leap seconds inserted since 1980) at a GPS time, from the IERS table up
/// to the last leap second (2017-01-01; none announced since). The count steps when UTC
/// reaches the new day (UTC 2017-01-01 00:00:00 = GPST 00:00:18), not at the GPS calendar's
/// midnight; during an inserted second (UTC 23:59:60) it is still the old count.
int gps_minus_utc_s(const GpsTime &t);
/// The same for a date written in UTC (RINEX "GLO" epochs, host clocks); second 60 of the
/// last day before a step is the inserted second and has the old count.
int gps_minus_utc_from_utc_s(const CivilTime &utc);
/// UTC calendar date of a GPS time, the inserted leap second written as second 60.x.
CivilTime utc_from_gps(const GpsTime &t);

/// "YYYY/MM/DD hh:mm:ss.sss", the form RTKLIB writes in .pos files.
std::string format_civil(const GpsTime &t, int decimals = 3);

}  // namespace apvt
