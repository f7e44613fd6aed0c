#include "smoothing.hpp"

#include <cmath>
#include <cstring>

#include "corrections.hpp"
#include "spp.hpp"

namespace apvt {

void CarrierSmoother::apply(ObsEpoch &epoch, const SppConfig &spp) {
  if (!enabled()) return;
  for (SatObs &so : epoch.sats) {
    double code_m = kNaN;
    const char *code = select_code(so, spp, code_m);
    if (!code) continue;
    const std::string code_name = code;  // select_code points into spp; copy before editing
    char carrier[4] = {'L', code_name[1], code_name[2], 0};
    ObsValue *code_value = nullptr;
    const ObsValue *carrier_value = nullptr;
    for (ObsValue &v : so.values) {
      if (!std::strcmp(v.code.data(), code_name.c_str())) code_value = &v;
      if (!std::strcmp(v.code.data(), carrier)) carrier_value = &v;
    }
    const auto key = std::make_pair(so.sat, code_name);
    const double f_hz = code_frequency_hz(so.sat.sys, carrier);
    const double lambda_m = f_hz > 0 ? kSpeedOfLight_mps / f_hz : kNaN;
    if (!code_value || !carrier_value || !std::isfinite(carrier_value->value) ||
        carrier_value->value == 0.0 || !std::isfinite(lambda_m)) {
      state_.erase(key);
      continue;
    }
    const double carrier_m = carrier_value->value * lambda_m;
    auto it = state_.find(key);
    bool restart = it == state_.end() || (carrier_value->lli & 1u) != 0;
    if (!restart) {
      const State &s = it->second;
      const double dt_s = epoch.time - s.t;
      const double predicted_m = s.smoothed_m + (carrier_m - s.carrier_m);
      restart = !(dt_s > 0) || dt_s > cfg_.max_gap_s ||
                !(std::fabs(code_m - predicted_m) <= cfg_.max_jump_m);
      if (restart) ++restarts_;
    }
    if (restart) {
      state_[key] = State{epoch.time, carrier_m, code_m, 1};
      continue;  // the raw code stands for the first epoch of an arc
    }
    State &s = it->second;
    const double dt_s = epoch.time - s.t;
    // The carrier is advanced by the ionosphere as much as the code is delayed.
    const auto io = iono_.find(so.sat);
    const double iono_change_m =
        cfg_.model_divergence && io != iono_.end() && epoch.time - io->second.t <= cfg_.max_gap_s
            ? io->second.rate_mps * dt_s
            : 0.0;
    // The filter length in epochs follows the data rate, so the window is in seconds.
    const int n_max = std::max(1, static_cast<int>(std::lround(cfg_.window_s / dt_s)));
    s.n = std::min(s.n + 1, n_max);
    const double predicted_m = s.smoothed_m + (carrier_m - s.carrier_m) + 2.0 * iono_change_m;
    s.smoothed_m = code_m / s.n + (s.n - 1.0) / s.n * predicted_m;
    s.carrier_m = carrier_m;
    s.t = epoch.time;
    code_value->value = s.smoothed_m;
  }
}

void CarrierSmoother::observe(const Solution &sol) {
  if (!enabled() || !cfg_.model_divergence) return;
  for (const SatUse &u : sol.sats) {
    if (!u.used) continue;
    auto it = iono_.find(u.sat);
    if (it == iono_.end()) {
      iono_[u.sat] = Iono{sol.time, u.iono_m, 0.0};
      continue;
    }
    Iono &io = it->second;
    const double dt_s = sol.time - io.t;
    io.rate_mps = dt_s > 0 && dt_s <= cfg_.max_gap_s ? (u.iono_m - io.delay_m) / dt_s : 0.0;
    io.t = sol.time;
    io.delay_m = u.iono_m;
  }
}

}  // namespace apvt
