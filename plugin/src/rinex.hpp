// RINEX readers: observation 2.10/2.11 and 3.02-3.05, navigation 2/3 (GPS, BeiDou, mixed),
// meteorological 2/3. Plain or gzip-compressed files (detected by content, not name).
// A malformed record is reported in Diagnostics with file and line, skipped and counted;
// only an unreadable file or header is fatal.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gnss_types.hpp"

namespace apvt {

/// Line-oriented reader over plain or .gz files that keeps the line number for messages.
class LineReader {
 public:
  LineReader();
  ~LineReader();
  LineReader(const LineReader &) = delete;
  LineReader &operator=(const LineReader &) = delete;
  bool open(const std::string &path);
  /// Next line without the trailing newline / CR; false at end of file.
  bool next(std::string &line);
  /// Gives back the line next() just returned (a record reader that read one line too far):
  /// the following next() returns it again, and line_number() stays that line's.
  void unread(std::string line) {
    pending_ = std::move(line);
    has_pending_ = true;
  }
  long line_number() const { return line_no_; }
  const std::string &path() const { return path_; }
  /// True when reading stopped on an error (e.g. a truncated .gz) rather than at the end:
  /// next() returns false in both cases and the readers must tell the user which one it was.
  bool failed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  long line_no_ = 0;
  std::string pending_;
  bool has_pending_ = false;
};

struct ObsHeader {
  double version = 0;
  char file_system = 'G';  ///< 'G', 'C', 'M', ...
  std::string marker_name;
  Eigen::Vector3d approx_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  ///< height, east, north
  double interval_s = 0;
  std::string time_system = "GPS";
  /// Observation codes per system in file order. RINEX 2 files list one set for all systems:
  /// it is copied to every system letter that may appear. BDS band-1 codes of RINEX 3.02
  /// ("C1I") are renamed to the 3.03+ form ("C2I") so one selection serves every version.
  /// RINEX 2 codes stay as written here, but the values delivered in SatObs carry their
  /// RINEX 3 names (GPS C1 -> C1C, P1 -> C1W, P2 -> C2W, L1 -> L1C, ...).
  std::map<Sys, std::vector<std::string>> obs_types;
};

struct RinexObsState;  ///< parse state of RinexObsReader, private to rinex.cpp

/// Streaming observation reader: the day files are large, so epochs are delivered one at a
/// time. Epochs in BDT or other scales are converted to GPST.
class RinexObsReader {
 public:
  RinexObsReader();
  ~RinexObsReader();
  bool open(const std::string &path, Diagnostics &diag);
  const ObsHeader &header() const { return header_; }
  /// Next observation epoch (flags 0 and 1 only; event records are skipped, bad records are
  /// reported and skipped). False at end of file.
  bool next(ObsEpoch &epoch, Diagnostics &diag);

 private:
  bool next_v2(ObsEpoch &epoch, Diagnostics &diag);
  bool next_v3(ObsEpoch &epoch, Diagnostics &diag);
  LineReader in_;
  ObsHeader header_;
  std::unique_ptr<RinexObsState> st_;
};

/// Time tag of the last epoch of an observation file, for plans that need the data's span
/// before reading it (the scenario's windows); fallback if the file yields none.
GpsTime last_epoch_time(const std::string &path, const GpsTime &fallback);

struct NavData {
  std::vector<Ephemeris> ephemerides;  ///< GPS and BDS records (other systems counted, skipped)
  KlobucharParams gps_iono;            ///< "ION ALPHA/BETA" or "IONOSPHERIC CORR GPSA/GPSB"
  KlobucharParams bds_iono;            ///< "IONOSPHERIC CORR BDSA/BDSB"
  int leap_seconds = 0;
  long skipped_other_systems = 0;
};

/// Reads a whole navigation file and appends to nav (so several files can be merged).
bool read_rinex_nav(const std::string &path, NavData &nav, Diagnostics &diag);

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

struct MetData {
  double version = 0;
  std::vector<std::string> obs_types;                           ///< "PR", "TD", "HR", ...
  Eigen::Vector3d sensor_position_m = Eigen::Vector3d::Zero();  ///< SENSOR POS XYZ/H
  double sensor_height_m = kNaN;   ///< the H of SENSOR POS XYZ/H for PR (ellipsoidal)
  std::vector<MetSample> samples;  ///< time order as in the file
};

bool read_rinex_met(const std::string &path, MetData &met, Diagnostics &diag);

}  // namespace apvt
