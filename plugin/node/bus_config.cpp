#include "bus_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace apvt_bus {

namespace {

std::string trim(const std::string &s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// LCM channel names are at most 63 characters, and subscriptions take them as regular
// expressions: a '.' or '*' in a name would silently subscribe to other channels too.
bool valid_channel(const std::string &c) {
  if (c.empty() || c.size() > 63) return false;
  for (char ch : c)
    if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
          ch == '_' || ch == '-' || ch == '/'))
      return false;
  return true;
}

}  // namespace

bool set_bus_key(BusConfig &bus, const std::string &key, const std::string &value,
                 std::string &err) {
  struct {
    const char *key;
    std::string *field;
  } const channel_keys[] = {
      {"Node.channel_ephemeris", &bus.channels.ephemeris},
      {"Node.channel_iono", &bus.channels.iono},
      {"Node.channel_obs", &bus.channels.obs},
      {"Node.channel_baro", &bus.channels.baro},
      {"Node.channel_pvt", &bus.channels.pvt},
      {"Node.channel_status", &bus.channels.status},
      {"Node.channel_scenario", &bus.channels.scenario},
      {"Node.channel_truth", &bus.channels.truth},
      {"Node.channel_receiver_pvt", &bus.channels.receiver_pvt},
      {"Node.channel_bridge_status", &bus.channels.bridge_status},
  };
  for (const auto &c : channel_keys) {
    if (key != c.key) continue;
    if (!valid_channel(value)) {
      err =
          "bad channel name '" + value + "' for " + key + " (1-63 characters of A-Z a-z 0-9 _ - /)";
      return false;
    }
    *c.field = value;
    return true;
  }
  const struct {
    const char *key;
    double *field;
    double lo, hi;
  } seconds_keys[] = {
      {"Node.status_period_s", &bus.status_period_s, 0.01, 3600},
      {"Node.sensor_wait_s", &bus.sensor_wait_s, 0, 10},
  };
  for (const auto &k : seconds_keys) {
    if (key != k.key) continue;
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end || errno || !std::isfinite(v) || v < k.lo || v > k.hi) {
      char range[64];
      std::snprintf(range, sizeof range, " (%g to %g seconds)", k.lo, k.hi);
      err = "bad value '" + value + "' for " + key + range;
      return false;
    }
    *k.field = v;
    return true;
  }
  err = "unknown key '" + key +
        "' (Node keys: channel_ephemeris, channel_iono, channel_obs, channel_baro, "
        "channel_pvt, channel_status, channel_scenario, channel_truth, channel_receiver_pvt, "
        "channel_bridge_status, status_period_s, sensor_wait_s)";
  return false;
}

bool load_config(const std::string &path, apvt_config &cfg, BusConfig &bus, std::string &err) {
  std::ifstream in(path);
  if (!in) {
    err = path + ":0: cannot open configuration file";
    return false;
  }
  return load_config(in, path, cfg, bus, err);
}

bool load_config(std::istream &in, const std::string &path, apvt_config &cfg, BusConfig &bus,
                 std::string &err) {
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';' || t[0] == '[') continue;
    const auto fail = [&](const std::string &msg) {
      err = path + ":" + std::to_string(n) + ": " + msg;
      return false;
    };
    const size_t eq = t.find('=');
    if (eq == std::string::npos) return fail("expected key=value");
    const std::string key = trim(t.substr(0, eq));
    std::string value = trim(t.substr(eq + 1));
    const size_t hash = value.find_first_of("#;");
    if (hash != std::string::npos) value = trim(value.substr(0, hash));
    if (key.rfind("PVT.", 0) == 0) {
      if (apvt_config_set(&cfg, key.c_str(), value.c_str()) != APVT_OK)
        return fail("bad key or value '" + key + "=" + value + "'");
    } else if (key.rfind("Node.", 0) == 0) {
      std::string why;
      if (!set_bus_key(bus, key, value, why)) return fail(why);
    } else {
      return fail("unknown key '" + key + "' (this file takes PVT.* and Node.* keys)");
    }
  }
  return true;
}

}  // namespace apvt_bus
