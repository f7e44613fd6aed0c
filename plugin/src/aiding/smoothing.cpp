#include "aiding/smoothing.hpp"

#include <algorithm>
#include <cmath>

#include "gnss/corrections.hpp"

namespace apvt {

namespace {

// System, PRN and up to three characters of the code, ordered as the pair would be for every
// PRN an epoch can carry (the C API's 8 bits, RINEX's two digits; 24 bits are kept).
uint64_t filter_key(const SatId &sat, const char *code) {
  uint64_t k = static_cast<uint64_t>(sat.sys) << 56 |
               (static_cast<uint64_t>(static_cast<uint32_t>(sat.prn)) & 0xffffffu) << 24;
  for (int i = 0; i < 3 && code[i]; ++i)
    k |= static_cast<uint64_t>(static_cast<unsigned char>(code[i])) << (16 - 8 * i);
  return k;
}

SatId filter_sat(uint64_t key) {
  return {static_cast<Sys>(key >> 56), static_cast<int>(key >> 24 & 0xffffffu)};
}

}  // namespace

void CarrierSmoother::apply(ObsEpoch &epoch, const SignalSelection &signals) {
  if (!enabled()) return;
  // A receiver power failure (RINEX epoch flag 1) breaks every carrier.
  if (epoch.flag == 1) reset();
  for (SatObs &so : epoch.sats) {
    double code_m = kNaN;
    const char *code = select_code(so, signals, code_m);
    if (!code) continue;
    std::array<char, 4> code_name{0, 0, 0, 0};  // the state's key: up to three characters
    for (size_t i = 0; i < 3 && code[i]; ++i) code_name[i] = code[i];
    const char carrier[4] = {'L', code_name[1], code_name[2], 0};
    ObsValue *code_value = nullptr;
    const ObsValue *carrier_value = nullptr;
    for (ObsValue &v : so.values) {  // the first of each, as select_code and get() read
      if (!code_value && has_code(v, code_name.data())) code_value = &v;
      if (!carrier_value && has_code(v, carrier)) carrier_value = &v;
    }
    const uint64_t key = filter_key(so.sat, code_name.data());
    const double f_hz = code_frequency_hz(so.sat.sys, carrier);
    // No carrier this epoch while the code is there: tracking of the phase was lost, and what
    // comes back may carry a slip no test can see (the carrier differences need the epoch
    // before), so the filter starts again. Raw code stands meanwhile.
    if (!code_value || !carrier_value || !std::isfinite(carrier_value->value) ||
        carrier_value->value == 0.0 || !(f_hz > 0)) {
      const auto gone = find_sorted(state_, key);
      if (gone != state_.end()) {
        state_.erase(gone);
        ++restarts_;
      }
      continue;
    }
    const double carrier_m = carrier_value->value * kSpeedOfLight_mps / f_hz;
    auto it = find_sorted(state_, key);
    bool restart = it == state_.end();
    double dt_s = 0.0, iono_change_m = 0.0;
    if (!restart) {
      const State &st = it->second;
      dt_s = epoch.time - st.t;
      // The carrier is advanced by the ionosphere as much as the code is delayed.
      const auto io = find_sorted(iono_, so.sat);
      if (cfg_.model_divergence && io != iono_.end() && epoch.time - io->second.t <= cfg_.max_gap_s)
        iono_change_m = io->second.rate_mps * dt_s;
      const double predicted_m = st.smoothed_m + (carrier_m - st.carrier_m) + 2.0 * iono_change_m;
      restart = (carrier_value->lli & 1u) != 0 || !(dt_s > 0) || dt_s > cfg_.max_gap_s ||
                !(std::fabs(code_m - predicted_m) <= cfg_.max_jump_m) ||
                (!slipped_.empty() && slipped_.count(so.sat) != 0);
      if (restart) ++restarts_;
    }
    if (!slipped_.empty()) slipped_.erase(so.sat);
    if (restart) {
      insert_sorted(state_, key) = State{epoch.time, carrier_m, code_m, 1};
      continue;  // the raw code stands for the first epoch of an arc
    }
    State &st = it->second;
    // The filter length in epochs follows the data rate, so the window is in seconds.
    const double n_max = std::clamp(std::round(cfg_.window_s / dt_s), 1.0, 1e6);
    st.n = std::min(st.n + 1, static_cast<int>(n_max));
    const double predicted_m = st.smoothed_m + (carrier_m - st.carrier_m) + 2.0 * iono_change_m;
    st.smoothed_m = code_m / st.n + (st.n - 1.0) / st.n * predicted_m;
    st.carrier_m = carrier_m;
    st.t = epoch.time;
    code_value->value = st.smoothed_m;
  }
}

void CarrierSmoother::restart(const SatId &sat) {
  slipped_.insert(sat);
}

void CarrierSmoother::reset() {
  state_.clear();
  iono_.clear();
  slipped_.clear();
}

void CarrierSmoother::forget_unseen(const GpsTime &t) {
  const auto stale = [&](const auto &e) { return t - e.second.t > kForget_s; };
  state_.erase(std::remove_if(state_.begin(), state_.end(), stale), state_.end());
  iono_.erase(std::remove_if(iono_.begin(), iono_.end(), stale), iono_.end());
  // A pending slip matters only to a filter that still exists.
  for (auto it = slipped_.begin(); it != slipped_.end();) {
    const bool has_filter = std::any_of(state_.begin(), state_.end(),
                                        [&](const auto &e) { return filter_sat(e.first) == *it; });
    it = has_filter ? std::next(it) : slipped_.erase(it);
  }
}

void CarrierSmoother::model_changed() {
  iono_.clear();
}

void CarrierSmoother::observe(const GpsTime &t, const std::vector<SatUse> &sats) {
  if (!enabled() || !cfg_.model_divergence) return;
  for (const SatUse &u : sats) {
    if (!u.used) continue;
    auto it = find_sorted(iono_, u.sat);
    if (it == iono_.end()) {
      insert_sorted(iono_, u.sat) = Iono{t, u.iono_m, 0.0};
      continue;
    }
    Iono &io = it->second;
    const double dt_s = t - io.t;
    const double rate = dt_s > 0 && dt_s <= cfg_.max_gap_s ? (u.iono_m - io.delay_m) / dt_s : 0.0;
    // Faster than any ionosphere (a model switched, a satellite's geometry reset): no rate.
    io.rate_mps = std::fabs(rate) <= cfg_.max_iono_rate_mps ? rate : 0.0;
    io.t = t;
    io.delay_m = u.iono_m;
  }
}

}  // namespace apvt
