// Barometric altimeter (Li Bo et al., JEIT 2018, sec. 2). See baro.hpp.
#include "aiding/baro.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace apvt {

double hypsometric_height_m(double p_pa, double t_k, double p0_pa, double t0_k, double h0_m) {
  return kRdDryAir_JpkgK / kStandardGravity_mps2 * 0.5 * (t0_k + t_k) * std::log(p0_pa / p_pa) +
         h0_m;
}

double hypsometric_pressure_pa(double h_m, double t_k, double p0_pa, double t0_k, double h0_m) {
  return p0_pa *
         std::exp(-(h_m - h0_m) * kStandardGravity_mps2 / (kRdDryAir_JpkgK * 0.5 * (t0_k + t_k)));
}

double pressure_step_height_m(double p_pa, double t_k, double dp_pa) {
  return hypsometric_height_m(p_pa - dp_pa, t_k, p_pa, t_k, 0.0);
}

const char *baro_reject_name(BaroReject r) {
  switch (r) {
    case BaroReject::None:
      return "accepted";
    case BaroReject::NonFinite:
      return "non-finite";
    case BaroReject::PressureRange:
      return "pressure out of range";
    case BaroReject::TemperatureRange:
      return "temperature out of range";
    case BaroReject::Duplicate:
      return "duplicate time";
    case BaroReject::OutOfOrder:
      return "out of order";
    case BaroReject::PressureSpike:
      return "pressure spike";
    case BaroReject::TemperatureSpike:
      return "temperature spike";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Conditioner

BaroConditioner::BaroConditioner(const BaroConditionerConfig &cfg) : cfg_(cfg) {}

void BaroConditioner::reset() {
  counters_ = BaroCounters();
  accepted_.clear();
  recent_.clear();
  tail_max_age_s_ = kNaN;
}

namespace {

double median_of(std::vector<double> v) {
  const size_t n = v.size();
  std::sort(v.begin(), v.end());
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

BaroReject BaroConditioner::check(const MetSample &s) const {
  if (!std::isfinite(s.pressure_pa) || !std::isfinite(s.temperature_k) ||
      !std::isfinite(s.time.tow_s))
    return BaroReject::NonFinite;
  if (s.pressure_pa < cfg_.min_pressure_pa || s.pressure_pa > cfg_.max_pressure_pa)
    return BaroReject::PressureRange;
  if (s.temperature_k < cfg_.min_temperature_k || s.temperature_k > cfg_.max_temperature_k)
    return BaroReject::TemperatureRange;
  if (!accepted_.empty()) {
    const double dt = s.time - accepted_.back().time;
    if (dt == 0.0) return BaroReject::Duplicate;
    if (dt < 0.0) return BaroReject::OutOfOrder;
  }
  // The spike window also holds spike-rejected samples; order against them too.
  if (!recent_.empty()) {
    const double dt = s.time - recent_.back().time;
    if (dt == 0.0) return BaroReject::Duplicate;
    if (dt < 0.0) return BaroReject::OutOfOrder;
  }
  return BaroReject::None;
}

BaroReject BaroConditioner::push(const MetSample &s) {
  BaroReject r = check(s);
  if (r == BaroReject::None) {
    // After a gap the old window says nothing about the present: start again.
    if (!recent_.empty() && s.time - recent_.back().time > tail_max_age_s_) recent_.clear();
    if (static_cast<int>(recent_.size()) >= std::max(1, cfg_.spike_min_history)) {
      std::vector<double> p, t;
      for (const MetSample &m : recent_) {
        p.push_back(m.pressure_pa);
        t.push_back(m.temperature_k);
      }
      const double p_med = median_of(p), t_med = median_of(t);
      const double dt = s.time - recent_.front().time;
      const double dh =
          std::fabs(hypsometric_height_m(s.pressure_pa, s.temperature_k, p_med, t_med, 0.0));
      if (dh > cfg_.spike_floor_m + cfg_.max_vertical_rate_mps * dt)
        r = BaroReject::PressureSpike;
      else if (std::fabs(s.temperature_k - t_med) >
               cfg_.temperature_spike_floor_k + cfg_.max_temperature_rate_kps * dt)
        r = BaroReject::TemperatureSpike;
    }
    recent_.push_back(s);
    while (static_cast<int>(recent_.size()) > std::max(1, cfg_.spike_window)) recent_.pop_front();
  }
  switch (r) {
    case BaroReject::None:
      ++counters_.accepted;
      accepted_.push_back(s);
      if (cfg_.history_s > 0)
        while (accepted_.size() > 1 && s.time - accepted_.front().time > cfg_.history_s)
          accepted_.pop_front();
      tail_max_age_s_ = max_age_before(accepted_.end());  // what a live query asks for
      break;
    case BaroReject::NonFinite:
      ++counters_.nonfinite;
      break;
    case BaroReject::PressureRange:
      ++counters_.pressure_range;
      break;
    case BaroReject::TemperatureRange:
      ++counters_.temperature_range;
      break;
    case BaroReject::Duplicate:
      ++counters_.duplicate;
      break;
    case BaroReject::OutOfOrder:
      ++counters_.out_of_order;
      break;
    case BaroReject::PressureSpike:
      ++counters_.pressure_spike;
      break;
    case BaroReject::TemperatureSpike:
      ++counters_.temperature_spike;
      break;
  }
  return r;
}

BaroSample BaroConditioner::at(const GpsTime &t) const {
  BaroSample out;
  out.time = t;
  if (accepted_.empty() || !std::isfinite(t.tow_s)) return out;
  // First sample later than t.
  const auto hi = std::upper_bound(accepted_.begin(), accepted_.end(), t,
                                   [](const GpsTime &a, const MetSample &m) { return a < m.time; });
  if (hi == accepted_.begin()) {
    out.pressure_pa = hi->pressure_pa;
    out.temperature_k = hi->temperature_k;
    out.age_s = hi->time - t;
  } else if (hi == accepted_.end()) {
    const MetSample &a = accepted_.back();
    out.pressure_pa = a.pressure_pa;
    out.temperature_k = a.temperature_k;
    out.age_s = t - a.time;
  } else {
    const MetSample &a = *(hi - 1), &b = *hi;
    const double span = b.time - a.time, f = (t - a.time) / span;
    out.pressure_pa = a.pressure_pa + f * (b.pressure_pa - a.pressure_pa);
    out.temperature_k = a.temperature_k + f * (b.temperature_k - a.temperature_k);
    out.age_s = std::min(t - a.time, b.time - t);
  }
  // The sampling around t: the samples up to the first one after it (the first ones, near
  // the start).
  auto end = hi == accepted_.end() ? hi : hi + 1;
  end = std::max(end, accepted_.begin() + std::min<long>(accepted_.size(), kIntervalSamples));
  out.max_age_s = end == accepted_.end() ? tail_max_age_s_ : max_age_before(end);
  // A sample taken at t is current whatever the sensor's rate (the first one too).
  out.stale = !(out.age_s == 0.0 || out.age_s <= out.max_age_s);
  out.valid = !out.stale;
  return out;
}

double BaroConditioner::max_age_before(std::deque<MetSample>::const_iterator end) const {
  if (cfg_.max_sample_age_s > 0) return cfg_.max_sample_age_s;
  // The median interval, so that one lost sample or a late one does not set the rate.
  const auto begin = accepted_.begin();
  const long n = std::min<long>(end - begin, kIntervalSamples);
  if (n < 2) return kNaN;
  std::vector<double> dt;
  for (auto it = end - n + 1; it != end; ++it) dt.push_back(it->time - (it - 1)->time);
  return kAgeIntervals * median_of(std::move(dt));
}

// ---------------------------------------------------------------------------------------------
// Altimeter

std::vector<BaroSigmaPoint> paper_table3_sigma() {
  return {{900.0, 1.54}, {1800.0, 2.73}, {2700.0, 3.97}, {3600.0, 4.97}};
}

BaroAltimeter::BaroAltimeter(const BaroConfig &cfg) : cfg_(cfg), cond_(cfg.conditioner) {
  std::sort(cfg_.age_sigma.begin(), cfg_.age_sigma.end(),
            [](const BaroSigmaPoint &a, const BaroSigmaPoint &b) { return a.age_s < b.age_s; });
  // (0, 0) is the curve's origin: drop points at or before it.
  cfg_.age_sigma.erase(std::remove_if(cfg_.age_sigma.begin(), cfg_.age_sigma.end(),
                                      [](const BaroSigmaPoint &p) { return !(p.age_s > 0.0); }),
                       cfg_.age_sigma.end());
}

void BaroAltimeter::reset() {
  cond_.reset();
  window_.clear();
  drift_.clear();
  still_ = 0;
  still_since_ = GpsTime();
  cal_ = BaroCalibrationEpoch();
  dirty_ = false;
  drift_dirty_ = true;
}

double BaroAltimeter::age_sigma_m(double age_s) const {
  const std::vector<BaroSigmaPoint> &c = cfg_.age_sigma;
  if (c.empty()) return 0.0;
  if (!std::isfinite(age_s)) return kNaN;
  const double a = std::fabs(age_s);
  double a0 = 0.0, s0 = 0.0;
  for (const BaroSigmaPoint &p : c) {
    if (a <= p.age_s) return s0 + (p.sigma_m - s0) * (a - a0) / (p.age_s - a0);
    a0 = p.age_s;
    s0 = p.sigma_m;
  }
  // Beyond the last point: the last segment's slope (from (0, 0) if there is one point).
  const double ap = c.size() > 1 ? c[c.size() - 2].age_s : 0.0;
  const double sp = c.size() > 1 ? c[c.size() - 2].sigma_m : 0.0;
  return s0 + (s0 - sp) / (a0 - ap) * (a - a0);
}

bool BaroAltimeter::calibrate(const GpsTime &t, double gnss_height_m, double gnss_height_sigma_m,
                              double pdop, bool stationary) {
  if (cfg_.drift_window_s > 0.0) {
    if (!stationary) {  // moved (or unknown): a new still stretch begins here
      ++still_;
      still_since_ = t;
    }
    // One point per sensor sample, not per epoch: epochs between two samples repeat (or
    // interpolate) the same reading, and counting them would shrink the fit's standard error
    // for nothing. Only samples taken since the stretch began belong to it.
    const std::deque<MetSample> &acc = cond_.accepted();
    for (auto it = acc.rbegin(); it != acc.rend(); ++it) {
      if (t < it->time) continue;  // a sample after this epoch (a file pushed ahead)
      if (it->time < still_since_ || !std::isfinite(it->pressure_pa) ||
          !std::isfinite(it->temperature_k) || (!drift_.empty() && !(drift_.back().t < it->time)))
        break;
      drift_.push_back({it->time, it->pressure_pa, it->temperature_k, still_});
      while (it->time - drift_.front().t > cfg_.drift_window_s) drift_.pop_front();
      dirty_ = drift_dirty_ = true;
      break;
    }
  }
  if (!(pdop < cfg_.max_pdop) || !std::isfinite(gnss_height_m) ||
      !std::isfinite(gnss_height_sigma_m) || gnss_height_sigma_m < 0.0)
    return false;
  if (!window_.empty() && !(window_.back().t < t)) return false;  // old or repeated epoch
  const BaroSample s = cond_.at(t);
  if (!s.valid) return false;
  Entry e;
  e.t = t;
  e.h_sensor_m = gnss_height_m + cfg_.sensor_above_antenna_m;
  e.sigma_m = gnss_height_sigma_m;
  e.p_pa = s.pressure_pa;
  e.t_k = s.temperature_k;
  if (cfg_.policy == BaroCalibration::LastGoodEpoch) window_.clear();
  window_.push_back(e);
  while (window_.size() > 1 && !(t - window_.front().t < cfg_.calibration_window_s))
    window_.pop_front();
  dirty_ = true;
  return true;
}

BaroCalibrationEpoch BaroAltimeter::calibration_epoch() const {
  if (!dirty_) return cal_;
  dirty_ = false;
  cal_ = BaroCalibrationEpoch();
  if (window_.empty()) return cal_;
  const Entry &ref = window_.back();
  double sum_h0 = 0.0, sum_var = 0.0;
  for (const Entry &e : window_) {
    // Epoch i's GNSS sensor height carried to the reference level (H_i - h_rel_i).
    sum_h0 += e.h_sensor_m - hypsometric_height_m(e.p_pa, e.t_k, ref.p_pa, ref.t_k, 0.0);
    sum_var += e.sigma_m * e.sigma_m;
  }
  const double n = static_cast<double>(window_.size());
  double n_eff = n;
  if (cfg_.gnss_height_correlation_s > 0.0)
    n_eff = std::min(n, 1.0 + (ref.t - window_.front().t) / cfg_.gnss_height_correlation_s);
  cal_.valid = true;
  cal_.time = ref.t;
  cal_.first_time = window_.front().t;
  cal_.n_epochs = static_cast<int>(window_.size());
  cal_.h0_sensor_m = sum_h0 / n;
  cal_.p0_pa = ref.p_pa;
  cal_.t0_k = ref.t_k;
  cal_.sigma_m = std::sqrt(sum_var / n / n_eff);
  // The slope's points are sensor samples (one per 5 min at a station), the window's are epochs:
  // refitted only when a sample came or went.
  if (drift_dirty_) {
    drift_mps_ = drift_slope();
    drift_dirty_ = false;
  }
  cal_.drift_mps = drift_mps_;
  return cal_;
}

double BaroAltimeter::drift_slope() const {
  if (cfg_.drift_window_s <= 0.0 || drift_.size() < 3) return 0.0;
  // One slope, one offset per still stretch: sum over stretches of the centred sums. Heights
  // are eq. 1 against the newest sample, as in calibration_epoch(): close levels, so the
  // temperature's part in them is negligible.
  const DriftPoint &ref = drift_.back();
  std::vector<double> z(drift_.size());
  for (size_t i = 0; i < drift_.size(); ++i)
    z[i] = hypsometric_height_m(drift_[i].p_pa, drift_[i].t_k, ref.p_pa, ref.t_k, 0.0);
  std::vector<double> xc(drift_.size()), zc(drift_.size());
  double sxx = 0, sxz = 0, still_span_s = 0;
  int stretches = 0;
  for (size_t i = 0; i < drift_.size();) {
    size_t j = i;
    double mx = 0, mz = 0;
    for (; j < drift_.size() && drift_[j].still == drift_[i].still; ++j) {
      mx += drift_[j].t - ref.t;
      mz += z[j];
    }
    const double n = static_cast<double>(j - i);
    mx /= n;
    mz /= n;
    for (size_t k = i; k < j; ++k) {
      xc[k] = (drift_[k].t - ref.t) - mx;
      zc[k] = z[k] - mz;
      sxx += xc[k] * xc[k];
      sxz += xc[k] * zc[k];
    }
    still_span_s += drift_[j - 1].t - drift_[i].t;
    ++stretches;
    i = j;
  }
  const int dof = static_cast<int>(drift_.size()) - stretches - 1;
  if (still_span_s < cfg_.drift_min_span_s || !(sxx > 0.0) || dof < 1) return 0.0;
  const double slope = sxz / sxx;
  // A slope its own scatter cannot tell from zero (short or noisy still stretches, e.g. a
  // vehicle's stops) would only add noise to the height.
  double rss = 0;
  for (size_t k = 0; k < drift_.size(); ++k) rss += std::pow(zc[k] - slope * xc[k], 2);
  const double standard_error = std::sqrt(rss / dof / sxx);
  if (std::fabs(slope) < cfg_.drift_min_significance * standard_error) return 0.0;
  return std::fabs(slope) <= cfg_.max_drift_mps ? slope : 0.0;
}

double BaroAltimeter::drift_m(double slope_mps, double age_s) const {
  // Damped trend: the tendency decays with the persistence time instead of running on.
  const double tau = cfg_.drift_persistence_s;
  if (!(tau > 0.0)) return slope_mps * age_s;
  return slope_mps * tau * (1.0 - std::exp(-age_s / tau));
}

BaroHeight BaroAltimeter::height(const GpsTime &t) const {
  BaroHeight h;
  const BaroCalibrationEpoch c = calibration_epoch();
  const BaroSample s = cond_.at(t);
  h.sample_age_s = s.age_s;
  if (!c.valid) return h;
  h.calibrated = true;
  h.calibration_age_s = t - c.time;
  h.stale = std::fabs(h.calibration_age_s) > cfg_.max_calibration_age_s;
  const double sa = age_sigma_m(h.calibration_age_s);
  h.vertical_rate = baro_vertical_rate(cond_.accepted(), t, kBaroRateWindow_s);
  const BaroRate &r = h.vertical_rate;
  double hold_m = 0.0;
  if (std::isfinite(s.age_s) && s.age_s > 0 && std::isfinite(r.rate_mps) &&
      std::isfinite(r.sigma_mps))
    hold_m = std::hypot(r.rate_mps, r.sigma_mps) * s.age_s;
  h.sigma_m = std::sqrt(c.sigma_m * c.sigma_m + sa * sa + hold_m * hold_m);
  if (std::isfinite(s.pressure_pa))
    h.height_m =
        hypsometric_height_m(s.pressure_pa, s.temperature_k, c.p0_pa, c.t0_k, c.h0_sensor_m) -
        cfg_.sensor_above_antenna_m - drift_m(c.drift_mps, h.calibration_age_s);
  h.valid = s.valid && std::isfinite(h.height_m);
  return h;
}

BaroRate baro_vertical_rate(const std::deque<MetSample> &samples, const GpsTime &t,
                            double window_s) {
  BaroRate out;
  // The window reaches back to the third-newest sample at t, if that is further.
  int seen = 0;
  for (auto it = samples.rbegin(); it != samples.rend(); ++it)
    if (t - it->time >= 0 && std::isfinite(it->pressure_pa) && ++seen == 3) {
      window_s = std::max(window_s, t - it->time + 1e-6);
      break;
    }
  // The samples in the window, newest first, as (time relative to t, pressure): visited three
  // times (means, centred sums, scatter) instead of being copied out.
  const auto each = [&](auto &&f) {
    for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
      const double age = t - it->time;
      if (age < 0) continue;
      if (age >= window_s) break;
      if (std::isfinite(it->pressure_pa)) f(-age, *it);
    }
  };
  double st = 0, sp = 0, n = 0, t_lo = kNaN, t_hi = kNaN, mean_t = 0, mean_k = 0;
  each([&](double x, const MetSample &m) {
    st += x;
    sp += m.pressure_pa;
    mean_k += std::isfinite(m.temperature_k) ? m.temperature_k : 288.15;
    n += 1;
    t_hi = std::isnan(t_hi) ? x : std::max(t_hi, x);
    t_lo = std::isnan(t_lo) ? x : std::min(t_lo, x);
  });
  if (n < 3 || !(t_hi - t_lo >= 2.0)) return out;
  mean_t = st / n;
  const double mean_p = sp / n;
  mean_k /= n;
  double stt = 0, stp = 0;
  each([&](double x, const MetSample &m) {
    stt += (x - mean_t) * (x - mean_t);
    stp += (x - mean_t) * (m.pressure_pa - mean_p);
  });
  const double slope = stp / stt;
  double ss = 0;
  each([&](double x, const MetSample &m) {
    const double r = m.pressure_pa - mean_p - slope * (x - mean_t);
    ss += r * r;
  });
  // Two points leave no scatter to judge by: 3 are required; with them, at least 1 Pa of noise.
  const double noise2 = std::max(ss / (n - 2), 1.0);
  const double slope_sigma = std::sqrt(noise2 / stt);
  const double k = kRdDryAir_JpkgK * mean_k / (kStandardGravity_mps2 * mean_p);
  out.rate_mps = -k * slope;
  out.sigma_mps = k * slope_sigma;
  return out;
}

}  // namespace apvt
