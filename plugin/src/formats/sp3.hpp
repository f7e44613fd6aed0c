// Precise orbits and clocks (SP3-c / SP3-d, plain or gzip) and their interpolation. Used to
// check the broadcast orbits (apvt-orbit-check) and available as a reference for tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "formats/line_reader.hpp"
#include "gnss/types.hpp"

namespace apvt {

/// One interpolated precise state.
struct Sp3State {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< ECEF, centre of mass
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< ECEF, d(position)/dt
  double clock_s = kNaN;  ///< NaN where the file flags the clock as bad/absent
};

class Sp3 {
 public:
  /// Epochs used per interpolation (polynomial degree + 1); see sp3.cpp for the choice.
  static constexpr int kLagrangePoints = 10;

  /// Reads one file and merges it with what is held (consecutive days may be loaded to
  /// interpolate across midnight). Epochs in BDT or TAI are converted to GPST; files in UTC
  /// or GLONASS time are refused (the leap-second count is not known here). Bad records are
  /// reported in diag with file and line and skipped; false only if the file or its header
  /// cannot be read.
  bool read(const std::string &path, Diagnostics &diag);
  /// The same from an opened reader (LineReader::open_text() for text in memory).
  bool read(LineReader &in, Diagnostics &diag);

  /// Adds one sample (the reader uses it; tests build synthetic orbits with it). Samples may
  /// come in any order; a second sample for the same satellite and epoch is ignored.
  void add(const SatId &sat, const GpsTime &t, const Eigen::Vector3d &position_m, double clock_s);

  /// State at GPST t. False when t lies outside the satellite's data (no extrapolation),
  /// inside a gap longer than 1.5 sample intervals, or with too few samples for the
  /// interpolating polynomial.
  bool interpolate(const SatId &sat, const GpsTime &t, Sp3State &out) const;

  std::vector<SatId> satellites() const;
  /// Union of all epochs over all satellites, sorted.
  std::vector<GpsTime> epochs() const;
  /// Time system of the last file read as written in '%c' ("GPS", "BDT", ...).
  const std::string &time_system() const { return time_system_; }
  char version() const { return version_; }
  size_t sample_count(const SatId &sat) const;

 private:
  struct Sample {
    GpsTime t;
    Eigen::Vector3d p;
    double clk;
  };
  std::map<SatId, std::vector<Sample>> by_sat_;  ///< sorted by time (kept so by add())
  std::string time_system_ = "GPS";
  char version_ = 0;
};

}  // namespace apvt
