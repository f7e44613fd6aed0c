// Writes the LCM and engine seed corpora of the fuzz targets (tests/fuzz/corpus/lcm_*,
// corpus/solve) from the committed golden inputs (tests/replay/golden/*.in.lcmlog), so that
// the committed seeds can be made again: make_corpus SOURCE_DIR OUT_DIR.
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "apvt/baro_t.hpp"
#include "apvt/obs_epoch_t.hpp"
#include "convert.hpp"
#include "log.hpp"

namespace {

std::vector<apvt_replay::Event> read_log(const std::string &path) {
  apvt_replay::LogReader log;
  std::string err;
  if (!log.open(path, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    std::exit(1);
  }
  std::vector<apvt_replay::Event> ev;
  apvt_replay::Event e;
  while (log.next(e)) ev.push_back(e);
  return ev;
}

void write(const std::string &path, const std::vector<uint8_t> &bytes) {
  std::FILE *f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f)) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

template <class T>
void append(std::vector<uint8_t> &out, const T &v) {
  const auto *p = reinterpret_cast<const uint8_t *>(&v);
  out.insert(out.end(), p, p + sizeof v);
}

// One epoch record of fuzz_solve.cpp's layout from an obs_epoch_t message.
bool append_epoch(std::vector<uint8_t> &out, const apvt_replay::Event &e) {
  apvt::obs_epoch_t m;
  apvt_obs_epoch a;
  std::string why;
  if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) < 0 ||
      !apvt_bus::to_api(m, a, why))
    return false;
  out.push_back(0);
  append(out, a.week);
  append(out, a.tow_s);
  append(out, a.n_obs);
  for (uint32_t i = 0; i < a.n_obs; ++i) append(out, a.obs[i]);
  return true;
}

// A barometer record of fuzz_solve.cpp's layout from a baro_t message.
bool append_baro(std::vector<uint8_t> &out, const apvt_replay::Event &e) {
  apvt::baro_t m;
  if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) < 0) return false;
  out.push_back(1);
  append(out, m.gps_week);
  append(out, m.gps_tow_s);
  append(out, m.pressure_pa);
  append(out, m.temperature_k);
  return true;
}

// A message the node refuses (does not decode, or fails the checks of convert.hpp).
bool damaged(const apvt_replay::Event &e) {
  const int n = static_cast<int>(e.data.size());
  std::string why;
  if (e.channel == "APVT_OBS") {
    apvt::obs_epoch_t m;
    apvt_obs_epoch a;
    return m.decode(e.data.data(), 0, n) != n || !apvt_bus::to_api(m, a, why);
  }
  if (e.channel == "APVT_BARO") {
    apvt::baro_t m;
    return m.decode(e.data.data(), 0, n) != n || !apvt_bus::check_baro(m, why);
  }
  return false;  // its ephemerides and iono are usno's
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_corpus SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  const std::string golden = std::string(argv[1]) + "/tests/replay/golden/";
  const std::string out = argv[2];
  std::map<std::string, int> count;
  auto seed = [&](const std::string &target, const std::string &name,
                  const std::vector<uint8_t> &bytes) {
    write(out + "/" + target + "/" + name, bytes);
    ++count[target];
  };
  for (const char *log : {"usno", "esbc_bds", "gnss_sdr", "bad_messages"}) {
    const std::vector<apvt_replay::Event> ev = read_log(golden + log + ".in.lcmlog");
    std::map<std::string, int> taken;
    const int per_channel = std::string(log) == "bad_messages" ? 20 : 3;
    for (const apvt_replay::Event &e : ev) {
      std::string target;
      if (e.channel == "APVT_EPHEMERIS") target = "lcm_ephemeris";
      else if (e.channel == "APVT_IONO") target = "lcm_iono";
      else if (e.channel == "APVT_OBS") target = "lcm_obs";
      else if (e.channel == "APVT_BARO") target = "lcm_baro";
      else continue;
      // bad_messages: only its damaged messages (the others are usno's first ones).
      if (std::string(log) == "bad_messages" && !damaged(e)) continue;
      if (taken[target]++ >= per_channel) continue;
      seed(target, std::string(log) + "_" + std::to_string(e.number), e.data);
    }
    // Engine seeds: runs of real epochs with the barometer samples between them.
    if (std::string(log) != "usno") continue;
    for (int conf : {0, 1, 2, 4, 8}) {
      std::vector<uint8_t> bytes{static_cast<uint8_t>(conf)};
      int epochs = 0;
      for (const apvt_replay::Event &e : ev) {
        if (e.channel == "APVT_BARO" && conf != 2) append_baro(bytes, e);
        if (e.channel == "APVT_OBS" && append_epoch(bytes, e) && ++epochs == 6) break;
      }
      seed("solve", "usno_start_conf" + std::to_string(conf), bytes);
    }
    // The last epochs (two satellites: aided modes), after a start.
    std::vector<uint8_t> bytes{0};
    int obs = 0;
    for (const apvt_replay::Event &e : ev)
      if (e.channel == "APVT_OBS" && (++obs <= 3 || obs > 176)) append_epoch(bytes, e);
    seed("solve", "usno_start_and_end", bytes);
  }
  for (const auto &c : count) std::printf("%s: %d seeds\n", c.first.c_str(), c.second);
  return 0;
}
