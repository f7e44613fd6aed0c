// RINEX navigation files 2 and 3 (GPS, BeiDou, mixed) and the choice of ionosphere
// coefficients across several of them.
// A malformed record is reported in Diagnostics with file and line, skipped and counted;
// only an unreadable file or header is fatal. Plain or gzip-compressed files.
#pragma once

#include <string>
#include <vector>

#include "formats/line_reader.hpp"
#include "gnss/types.hpp"

namespace apvt {

struct NavData {
  std::vector<Ephemeris> ephemerides;  ///< GPS and BDS records (other systems counted, skipped)
  KlobucharParams gps_iono;            ///< "ION ALPHA/BETA" or "IONOSPHERIC CORR GPSA/GPSB"
  KlobucharParams bds_iono;            ///< "IONOSPHERIC CORR BDSA/BDSB"
  int leap_seconds = 0;
  long skipped_other_systems = 0;
};

/// Reads a whole navigation file and appends to nav (so several files can be merged).
bool read_rinex_nav(const std::string &path, NavData &nav, Diagnostics &diag);
/// The same from an opened reader (LineReader::open_text() for text in memory).
bool read_rinex_nav_lines(LineReader &in, NavData &nav, Diagnostics &diag);

/// The Klobuchar set to use when no nav file of the day has one: the broadcast of
/// 2004-01-01, which RTKLIB also ships as its default. Rough, but far better than nothing.
KlobucharParams default_klobuchar();

/// Ionosphere coefficients for observations starting at `first_epoch`, from nav files read
/// separately: each system's from the first file that covers the day (has a record within
/// 1.5 days) and carries them. A nav file without coefficients thus takes them from another
/// nav file of the same day. GPS falls back to default_klobuchar() (gps_defaulted set: warn);
/// BDS stays invalid (the solver then scales the GPS set by frequency).
struct IonoChoice {
  KlobucharParams gps, bds;
  bool gps_defaulted = false;
};
IonoChoice choose_klobuchar(const std::vector<NavData> &navs, const GpsTime &first_epoch);

}  // namespace apvt
