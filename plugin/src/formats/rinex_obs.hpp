// RINEX observation files 2.10/2.11 and 3.02-3.05, read as a stream of epochs.
// A malformed record is reported in Diagnostics with file and line, skipped and counted;
// only an unreadable file or header is fatal. Plain or gzip-compressed files.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "formats/line_reader.hpp"
#include "gnss/types.hpp"

namespace apvt {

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
  /// The same for a file's content in memory, named `name` in messages.
  bool open_text(const std::string &name, std::string text, Diagnostics &diag);
  const ObsHeader &header() const { return header_; }
  /// Delivers only satellites of `systems` from now on (default: every system). The lines
  /// of the others are passed over unparsed, and so unchecked: a solution that uses GPS alone
  /// need not pay for reading (or hear about) a mixed file's other systems.
  void keep_systems(const std::vector<Sys> &systems) {
    keep_.fill(false);
    for (Sys s : systems) keep_[static_cast<size_t>(s)] = true;
  }
  /// Next observation epoch (flags 0 and 1 only; event records are skipped, bad records are
  /// reported and skipped). False at end of file.
  bool next(ObsEpoch &epoch, Diagnostics &diag);

 private:
  bool start(Diagnostics &diag);
  bool next_v2(ObsEpoch &epoch, Diagnostics &diag);
  bool next_v3(ObsEpoch &epoch, Diagnostics &diag);
  LineReader in_;
  ObsHeader header_;
  std::unique_ptr<RinexObsState> st_;
  std::array<bool, static_cast<size_t>(Sys::Unknown) + 1> keep_;
};

/// Time tag of the last epoch of an observation file, for plans that need the data's span
/// before reading it (the scenario's windows); fallback if the file yields none.
GpsTime last_epoch_time(const std::string &path, const GpsTime &fallback);

}  // namespace apvt
