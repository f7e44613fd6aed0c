#include "harness.hpp"

#include <cmath>
#include <exception>

#include "apvt/ephemeris_t.hpp"
#include "apvt/pvt_t.hpp"
#include "apvt/status_t.hpp"
#include "convert.hpp"
#include "node.hpp"

namespace apvt_fuzz {

namespace {

// The epochs of the context's tail: enough to solve with the fuzzed message in the engine's
// state, few enough to keep an execution around a millisecond.
constexpr int kTailEpochs = 3;

struct CheckedOutput : apvt_bus::Output {
  bool publish(const std::string &channel, const std::vector<uint8_t> &data, int64_t) override {
    const int n = static_cast<int>(data.size());
    if (channel == "APVT_PVT") {
      apvt::pvt_t p;
      if (p.decode(data.data(), 0, n) != n)
        finding("the node published a pvt_t that does not decode to its own length");
    } else if (channel == "APVT_STATUS") {
      apvt::status_t s;
      if (s.decode(data.data(), 0, n) != n)
        finding("the node published a status_t that does not decode to its own length");
    }
    return true;
  }
};

}  // namespace

const std::vector<apvt_replay::Event> &golden_events() {
  static const std::vector<apvt_replay::Event> events = [] {
    std::vector<apvt_replay::Event> ev;
    apvt_replay::LogReader log;
    std::string err;
    const std::string path =
        std::string(APVT_FUZZ_SOURCE_DIR) + "/tests/replay/golden/usno.in.lcmlog";
    if (!log.open(path, err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      std::exit(2);
    }
    apvt_replay::Event e;
    while (log.next(e)) ev.push_back(e);
    return ev;
  }();
  return events;
}

const Context &golden_context() {
  static const Context ctx = [] {
    Context c;
    int epochs = 0;
    for (const apvt_replay::Event &e : golden_events()) {
      if (e.channel == "APVT_EPHEMERIS" || e.channel == "APVT_IONO") {
        c.setup.push_back(&e);
      } else if (e.channel == "APVT_BARO" || e.channel == "APVT_OBS") {
        if (epochs >= kTailEpochs) continue;
        c.tail.push_back(&e);
        epochs += e.channel == "APVT_OBS";
      }
    }
    return c;
  }();
  return ctx;
}

const std::vector<apvt_ephemeris> &golden_ephemerides() {
  static const std::vector<apvt_ephemeris> ephs = [] {
    std::vector<apvt_ephemeris> v;
    for (const apvt_replay::Event *e : golden_context().setup) {
      if (e->channel != "APVT_EPHEMERIS") continue;
      apvt::ephemeris_t m;
      apvt_ephemeris a;
      std::string why;
      if (m.decode(e->data.data(), 0, static_cast<int>(e->data.size())) >= 0 &&
          apvt_bus::to_api(m, a, why))
        v.push_back(a);
    }
    return v;
  }();
  return ephs;
}

void node_run(const std::string &channel, const uint8_t *data, size_t size) {
  const Context &ctx = golden_context();
  apvt_config cfg;
  apvt_config_default(&cfg);
  apvt_config_set(&cfg, "PVT.systems", "G");
  apvt_bus::BusConfig bus;
  CheckedOutput out;
  int64_t now_us = ctx.tail.empty() ? 0 : ctx.tail.front()->time_us;
  apvt_bus::Node node(cfg, bus, out, now_us);
  if (!node.ok()) finding("the node cannot create its engine with the default configuration");
  node.set_quiet(true);
  for (const apvt_replay::Event *e : ctx.setup)
    node.handle(e->channel, e->data.data(), e->data.size(), now_us);
  node.handle(channel, data, size, now_us);
  for (const apvt_replay::Event *e : ctx.tail) {
    now_us = e->time_us;
    node.tick(now_us);
    node.handle(e->channel, e->data.data(), e->data.size(), now_us);
  }
  node.flush(now_us);
  node.publish_status(true, now_us);
}

}  // namespace apvt_fuzz
