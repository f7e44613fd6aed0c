// Configuration shared by the node and the publishers. The channel names and the node's own
// settings (Node.* keys) live in the same GNSS-SDR-style INI file as the engine's PVT.* keys,
// so that one file describes a whole set-up and the publishers select exactly the systems
// and signals the node solves with. The library's apvt_config_load() rejects keys it does
// not know, so the file is read here and split: PVT.* lines go to apvt_config_set(), Node.*
// lines are handled here, anything else is an error naming file and line.
#pragma once

#include <istream>
#include <string>

#include "apvt/apvt.h"

namespace apvt_bus {

struct Channels {
  std::string ephemeris = "APVT_EPHEMERIS";
  std::string iono = "APVT_IONO";
  std::string obs = "APVT_OBS";
  std::string baro = "APVT_BARO";
  std::string pvt = "APVT_PVT";
  std::string status = "APVT_STATUS";
  /// The experiment's phase per epoch (scenario_t): written by the publishers, read by the
  /// replay's reports, not by the node.
  std::string scenario = "APVT_SCENARIO";
  /// The simulator's truth (position, velocity, clock per epoch): read by reports only.
  std::string truth = "APVT_TRUTH";
  /// A receiver's own fix, relayed for comparison (receiver_pvt_t), and a receiver bridge's
  /// health (bridge_status_t): written by apvt-gnss-sdr-bridge, not read by the node.
  std::string receiver_pvt = "APVT_RECEIVER_PVT";
  std::string bridge_status = "APVT_BRIDGE_STATUS";
};

struct BusConfig {
  Channels channels;
  double status_period_s = 1.0;  ///< Node.status_period_s, the node's clock
  /// Node.sensor_wait_s: how long an epoch may wait for the barometer stream to reach its
  /// time. A sample travels from a sensor process to the node in milliseconds, but under
  /// load a scheduler can hold a process for tens of milliseconds; a quarter of a second
  /// covers that and stays well inside the 1 s of a 1 Hz receiver's output.
  double sensor_wait_s = 0.25;
};

/// Sets one Node.* key from its text value. False with a message on an unknown key or a bad
/// value.
bool set_bus_key(BusConfig &bus, const std::string &key, const std::string &value,
                 std::string &err);

/// Reads an INI file (same lexical rules as apvt_config_load: '#'/';' comments, [sections]
/// ignored, "Role.key=value"). False with "file:line: problem" on the first bad line.
bool load_config(const std::string &path, apvt_config &cfg, BusConfig &bus, std::string &err);
/// The same on a stream (the file's content, named `path` in messages).
bool load_config(std::istream &in, const std::string &path, apvt_config &cfg, BusConfig &bus,
                 std::string &err);

}  // namespace apvt_bus
