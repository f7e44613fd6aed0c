// RINEX meteorological files 2 and 3 (pressure, temperature, humidity), and the transplant
// of a series from another day by time of day.
// A malformed record is reported in Diagnostics with file and line, skipped and counted;
// only an unreadable file or header is fatal. Plain or gzip-compressed files.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "formats/line_reader.hpp"
#include "gnss/types.hpp"

namespace apvt {

struct MetData {
  double version = 0;
  std::vector<std::string> obs_types;                           ///< "PR", "TD", "HR", ...
  Eigen::Vector3d sensor_position_m = Eigen::Vector3d::Zero();  ///< SENSOR POS XYZ/H
  double sensor_height_m = kNaN;   ///< the H of SENSOR POS XYZ/H for PR (ellipsoidal)
  std::vector<MetSample> samples;  ///< time order as in the file
};

bool read_rinex_met(const std::string &path, MetData &met, Diagnostics &diag);
/// The same from an opened reader (LineReader::open_text() for text in memory).
bool read_rinex_met_lines(LineReader &in, MetData &met, Diagnostics &diag);

/// Sorts the series and shifts it by whole days so that its first day falls on the date of
/// `day` (the first observation epoch), keeping the times of day: to drive a barometer from a
/// real series recorded at another place and date (a transplanted pressure series). A series
/// through midnight that, shifted one day less, covers `day` is shifted so (samples from
/// 23:50 to 00:10 for a run from 00:02 start on the evening before).
void transplant_to_day(std::vector<MetSample> &samples, const GpsTime &day);

}  // namespace apvt
