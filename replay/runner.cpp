#include "runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <thread>

#include "apvt/obs_epoch_t.hpp"
#include "node.hpp"

namespace apvt_replay {

namespace {

using Clock = std::chrono::steady_clock;

std::string at(const Event &e) {
  return "event " + std::to_string(e.number) + " (" + e.channel + ")";
}

bool is_one_of(const std::string &c, const std::vector<std::string> &list) {
  return std::find(list.begin(), list.end(), c) != list.end();
}

// What the node sends goes to the output log and, decoded, to the solutions.
class ReplayOutput : public apvt_bus::Output {
 public:
  ReplayOutput(LogWriter *out, const apvt_bus::Channels &ch, std::vector<apvt::pvt_t> &pvts)
      : out_(out), ch_(ch), pvts_(pvts) {}
  bool publish(const std::string &channel, const std::vector<uint8_t> &data,
               int64_t time_us) override {
    if (channel == ch_.pvt) {
      apvt::pvt_t p;
      if (p.decode(data.data(), 0, static_cast<int>(data.size())) >= 0) pvts_.push_back(p);
    }
    return !out_ || out_->write(channel, data, time_us);
  }

 private:
  LogWriter *out_;
  const apvt_bus::Channels &ch_;
  std::vector<apvt::pvt_t> &pvts_;
};

}  // namespace

std::vector<std::string> metadata_channels(const apvt_bus::Channels &ch) {
  return {ch.scenario, ch.truth, ch.receiver_pvt, ch.bridge_status};
}

bool replay_in_process(const std::string &log_path, const apvt_config &cfg,
                       const apvt_bus::BusConfig &bus, LogWriter *out, ReplaySummary &sum,
                       std::string &err, bool progress) {
  LogReader log;
  if (!log.open(log_path, err)) return false;
  const apvt_bus::Channels &ch = bus.channels;
  std::vector<apvt::pvt_t> pvts;
  ReplayOutput output(out, ch, pvts);
  std::unique_ptr<apvt_bus::Node> node;
  const std::vector<std::string> meta = metadata_channels(ch);
  const std::vector<std::string> recorded = {ch.pvt, ch.status};
  PhaseMap phases;
  int64_t last_us = 0;
  bool have_last = false;
  const Clock::time_point t0 = Clock::now();
  Clock::time_point next_progress = t0 + std::chrono::seconds(1);
  Event e;
  while (log.next(e)) {
    ++sum.events;
    if (progress && Clock::now() >= next_progress) {
      next_progress += std::chrono::seconds(1);
      std::fprintf(stderr, "apvt-replay: %3.0f %% of %s (%ld events, %zu epochs)\n",
                   100.0 * static_cast<double>(log.position()) / static_cast<double>(log.size()),
                   log_path.c_str(), sum.events, pvts.size());
    }
    if (!node) {
      // The node's clock starts at the log's first event, so its status times are the log's.
      node = std::make_unique<apvt_bus::Node>(cfg, bus, output, e.time_us);
      if (!node->ok()) {
        err = node->error();
        return false;
      }
      node->set_quiet(true);
    }
    if (have_last && e.time_us < last_us) {
      ++sum.skipped;
      char b[64];
      std::snprintf(b, sizeof b, "%.6f s", (last_us - e.time_us) * 1e-6);
      sum.problems.push_back(at(e) + ": time goes back by " + b + ", skipped");
      continue;
    }
    have_last = true;
    last_us = e.time_us;
    if (is_one_of(e.channel, recorded) || e.channel == "LCM_SELF_TEST") {
      ++sum.recorded;
      node->tick(e.time_us);
      continue;
    }
    if (is_one_of(e.channel, meta)) {
      if (e.channel == ch.scenario) {
        apvt::scenario_t s;
        if (s.decode(e.data.data(), 0, static_cast<int>(e.data.size())) >= 0) add_phase(phases, s);
      }
      if (out) out->write(e.channel, e.data, e.time_us);
      ++sum.copied;
      node->tick(e.time_us);
      continue;
    }
    const int64_t rejected_before = node->stats(e.channel).rejected;
    if (out) out->write(e.channel, e.data, e.time_us);
    if (!node->handle(e.channel, e.data.data(), e.data.size(), e.time_us)) {
      ++sum.skipped;
      sum.problems.push_back(at(e) + ": unknown channel, skipped");
      continue;
    }
    ++sum.fed;
    if (node->stats(e.channel).rejected > rejected_before) {
      ++sum.skipped;
      sum.problems.push_back(at(e) + ": refused by the node: " + node->last_error());
    }
    node->tick(e.time_us);
  }
  for (const std::string &p : log.problems()) {
    sum.problems.push_back(p);
    ++sum.skipped;
  }
  if (node) {
    node->flush(last_us);
    node->publish_status(true, last_us);
  }
  for (const apvt::pvt_t &p : pvts) sum.solutions.push_back(record_of(p, phases));
  return true;
}

namespace {

// Collects the node's answers: which obs sequence numbers were answered, and when.
struct Answers {
  std::map<int64_t, Clock::time_point> received;
  std::vector<apvt::pvt_t> pvts;
  LogWriter *out = nullptr;
  // Static with the answers as context: LCM's member-function subscribe is miscompiled by
  // GCC 12 under -fsanitize=vptr (see LcmBinding::on_message).
  static void on_pvt(const lcm::ReceiveBuffer *rb, const std::string &channel, Answers *self) {
    apvt::pvt_t p;
    if (p.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    self->received.emplace(p.obs_sequence, Clock::now());
    self->pvts.push_back(p);
    if (self->out) {
      const uint8_t *d = static_cast<const uint8_t *>(rb->data);
      self->out->write(channel, std::vector<uint8_t>(d, d + rb->data_size), rb->recv_utime);
    }
  }
};

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool replay_live(const std::string &log_path, const apvt_bus::Channels &ch,
                 const LiveOptions &opt, LiveSummary &sum, std::string &err, LogWriter *out) {
  LogReader log;
  if (!log.open(log_path, err)) return false;
  lcm::LCM lcm(opt.url);
  if (!lcm.good()) {
    err = "cannot open LCM on '" + (opt.url.empty() ? std::string("the default URL") : opt.url) +
          "'";
    return false;
  }
  Answers answers;
  answers.out = out;
  PhaseMap phases;
  lcm::Subscription *sub = lcm.subscribeFunction(ch.pvt, &Answers::on_pvt, &answers);
  sub->setQueueCapacity(100000);
  std::vector<std::string> feed = {ch.ephemeris, ch.iono, ch.obs, ch.baro};
  for (const std::string &m : metadata_channels(ch)) feed.push_back(m);
  std::map<int64_t, Clock::time_point> sent;  // obs sequence -> when published
  int64_t last_obs = -1;
  const auto listen = [&](double s) { lcm.handleTimeout(std::max(0, static_cast<int>(s * 1e3))); };
  const auto wait_answer = [&](int64_t seq) {
    const Clock::time_point until =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(opt.answer_wait_s));
    while (!answers.received.count(seq) && Clock::now() < until) listen(0.05);
    return answers.received.count(seq) > 0;
  };
  bool started = false;
  Clock::time_point last_publish;
  int64_t last_us = INT64_MIN;
  int64_t first_us = 0;
  Clock::time_point wall0;
  Event e;
  Clock::time_point next_bar = Clock::now();
  const auto bar = [&](bool last) {
    const double f = log.size() ? static_cast<double>(log.position()) / log.size() : 1.0;
    const int filled = static_cast<int>(f * 40);
    const int64_t s = started ? (e.time_us - first_us) / 1000000 : 0;
    std::fprintf(stderr, "\r[%-40s] %3.0f %%  %02lld:%02lld:%02lld of data, %ld epochs",
                 std::string(static_cast<size_t>(filled), '#').c_str(), f * 100,
                 static_cast<long long>(s / 3600), static_cast<long long>(s / 60 % 60),
                 static_cast<long long>(s % 60), sum.epochs);
    if (last) std::fprintf(stderr, "\n");
  };
  while (log.next(e)) {
    if (opt.progress && Clock::now() >= next_bar) {
      bar(false);
      next_bar += std::chrono::milliseconds(500);
    }
    if (!is_one_of(e.channel, feed)) continue;
    if (!started) {
      started = true;
      first_us = e.time_us;
      wall0 = Clock::now();
    }
    const bool obs = e.channel == ch.obs;
    if (opt.speed > 0) {
      const Clock::time_point due =
          wall0 + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>((e.time_us - first_us) * 1e-6 / opt.speed));
      for (Clock::time_point now = Clock::now(); now < due; now = Clock::now())
        listen(std::chrono::duration<double>(due - now).count());
      sum.max_late_s =
          std::max(sum.max_late_s, std::chrono::duration<double>(Clock::now() - due).count());
    } else if (obs && last_obs >= 0 && !wait_answer(last_obs)) {
      sum.problems.push_back("no answer within " + std::to_string(opt.answer_wait_s) +
                             " s to the epoch of obs sequence " + std::to_string(last_obs));
    }
    // Messages due at the same time (the navigation data at start) go out no faster than one
    // per millisecond: a burst overflows a slow subscriber's socket buffer (lcm-logger's).
    const Clock::time_point spaced =
        last_publish + std::chrono::microseconds(e.time_us == last_us ? 1000 : 0);
    last_us = e.time_us;
    while (Clock::now() < spaced) listen(0);
    int64_t seq = -1;
    if (obs) {
      apvt::obs_epoch_t m;
      if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) >= 0) seq = m.sequence;
    } else if (e.channel == ch.scenario) {
      apvt::scenario_t s;
      if (s.decode(e.data.data(), 0, static_cast<int>(e.data.size())) >= 0) add_phase(phases, s);
    }
    if (out) out->write(e.channel, e.data, wall_us());
    last_publish = Clock::now();
    if (lcm.publish(e.channel, e.data.data(), static_cast<unsigned>(e.data.size())) != 0) {
      sum.problems.push_back("event " + std::to_string(e.number) + " (" + e.channel +
                             "): publish failed");
      continue;
    }
    ++sum.published;
    if (seq >= 0) {
      sent[seq] = Clock::now();
      last_obs = seq;
      ++sum.epochs;
    }
    listen(0);
  }
  if (opt.progress) bar(true);
  if (last_obs >= 0) wait_answer(last_obs);
  listen(0.2);  // late answers to earlier epochs
  for (const auto &kv : sent) {
    const auto it = answers.received.find(kv.first);
    if (it == answers.received.end()) {
      ++sum.unanswered;
      continue;
    }
    ++sum.answered;
    sum.latency_s.push_back(std::chrono::duration<double>(it->second - kv.second).count());
  }
  sum.problems.insert(sum.problems.end(), log.problems().begin(), log.problems().end());
  for (const apvt::pvt_t &p : answers.pvts) sum.solutions.push_back(record_of(p, phases));
  lcm.unsubscribe(sub);
  return true;
}

}  // namespace apvt_replay
