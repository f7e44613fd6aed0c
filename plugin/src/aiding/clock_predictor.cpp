#include "aiding/clock_predictor.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace apvt {

namespace {

bool finite(double v) {
  return std::isfinite(v);
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  const double hi = v[k];
  if (v.size() % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<long>(k));
  return 0.5 * (lo + hi);
}


}  // namespace

// ---------------------------------------------------------------------------------------------
// Time-prediction model

TimePredictionModel::TimePredictionModel() {
  std::vector<std::pair<double, double>> t;
  for (double tau : {1.0, 10.0, 100.0, 1e3, 1e4, 1e5})
    t.push_back({tau, std::max(1e-11 / std::sqrt(tau), 1e-12)});
  build(t);
  measured_ = false;
}

TimePredictionModel::TimePredictionModel(const std::vector<std::pair<double, double>> &tau_adev) {
  build(tau_adev);
  if (log_tau_.empty()) *this = TimePredictionModel();
}

TimePredictionModel TimePredictionModel::from_table(const StabilityTable &t) {
  std::vector<std::pair<double, double>> v;
  for (const StabilityPoint &p : t.points) v.push_back({p.tau_s, p.adev});
  return TimePredictionModel(v);
}

void TimePredictionModel::build(const std::vector<std::pair<double, double>> &tau_adev) {
  std::vector<std::pair<double, double>> v;
  for (const auto &p : tau_adev)
    if (finite(p.first) && finite(p.second) && p.first > 0 && p.second > 0) v.push_back(p);
  std::sort(v.begin(), v.end());
  log_tau_.clear();
  log_g_.clear();
  double run = 0.0;
  for (const auto &p : v) {
    if (!log_tau_.empty() && std::log(p.first) <= log_tau_.back()) continue;  // duplicate tau
    run = std::max(run, p.first * p.second);  // running max keeps sigma_x non-decreasing
    log_tau_.push_back(std::log(p.first));
    log_g_.push_back(std::log(run));
  }
  measured_ = !log_tau_.empty();
  slope_lo_ = slope_hi_ = 0.5;
  const size_t k = log_tau_.size();
  if (k >= 2) {
    auto clamp = [](double s) { return std::min(2.0, std::max(0.5, s)); };
    slope_lo_ = clamp((log_g_[1] - log_g_[0]) / (log_tau_[1] - log_tau_[0]));
    slope_hi_ = clamp((log_g_[k - 1] - log_g_[k - 2]) / (log_tau_[k - 1] - log_tau_[k - 2]));
  }
}

double TimePredictionModel::sigma_x_s(double tau_s) const {
  if (!(tau_s > 0) || log_tau_.empty()) return 0.0;
  const double lt = std::log(tau_s);
  if (lt <= log_tau_.front()) return std::exp(log_g_.front() + slope_lo_ * (lt - log_tau_.front()));
  if (lt >= log_tau_.back()) return std::exp(log_g_.back() + slope_hi_ * (lt - log_tau_.back()));
  const size_t i = static_cast<size_t>(std::upper_bound(log_tau_.begin(), log_tau_.end(), lt) -
                                       log_tau_.begin());
  const double f = (lt - log_tau_[i - 1]) / (log_tau_[i] - log_tau_[i - 1]);
  return std::exp(log_g_[i - 1] + f * (log_g_[i] - log_g_[i - 1]));
}

// ---------------------------------------------------------------------------------------------
// Clock jumps

std::vector<double> remove_jumps(const std::vector<double> &x, double threshold, double quantum,
                                 std::vector<ClockJump> *jumps) {
  std::vector<double> out = x;
  std::vector<size_t> idx;
  for (size_t i = 0; i < x.size(); ++i)
    if (finite(x[i])) idx.push_back(i);
  if (idx.size() < 2 || !(threshold > 0)) return out;
  const size_t K = idx.size();
  // Increment k between consecutive finite samples, and whether it is a step.
  const auto increment = [&](size_t k) { return x[idx[k]] - x[idx[k - 1]]; };
  const auto is_step = [&](size_t k) { return std::fabs(increment(k)) > threshold; };
  // Most logs have no step at all: one pass over the increments tells, before any bookkeeping.
  bool any_step = false;
  for (size_t k = 1; k < K && !any_step; ++k) any_step = is_step(k);
  if (!any_step) return out;
  // Per-sample rate of each increment, and which are steps.
  std::vector<double> rate(K, kNaN);
  std::vector<bool> step(K, false);
  for (size_t k = 1; k < K; ++k) {
    rate[k] = increment(k) / static_cast<double>(idx[k] - idx[k - 1]);
    step[k] = is_step(k);
  }
  double offset = 0.0;
  size_t next = 0;  // first index of out not yet shifted by the current offset
  for (size_t k = 1; k < K; ++k) {
    if (!step[k]) continue;
    // The clock's own motion across the step: median of up to 5 ordinary increments each side.
    std::vector<double> nb;
    for (size_t j = k; j-- > 1 && nb.size() < 5;)
      if (!step[j]) nb.push_back(rate[j]);
    const size_t before = nb.size();
    for (size_t j = k + 1; j < K && nb.size() < before + 5; ++j)
      if (!step[j]) nb.push_back(rate[j]);
    const double motion = nb.empty() ? 0.0 : median(nb) * static_cast<double>(idx[k] - idx[k - 1]);
    double s = x[idx[k]] - x[idx[k - 1]] - motion;
    if (quantum > 0) {
      const double q = std::round(s / quantum) * quantum;
      if (q != 0.0 && std::fabs(s - q) < threshold) s = q;
    }
    for (; next < idx[k]; ++next) out[next] = x[next] - offset;
    offset += s;
    if (jumps) {
      ClockJump j;
      j.index = idx[k];
      j.size = s;
      jumps->push_back(j);
    }
  }
  for (; next < x.size(); ++next) out[next] = x[next] - offset;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Predictors

namespace {

struct MeanState {
  double mean = kNaN, sigma = kNaN;
  GpsTime t_mean;
};

MeanState weighted_mean(const std::deque<ClockSample> &h, double default_sigma) {
  MeanState s;
  if (h.empty()) return s;
  const GpsTime t_last = h.back().t;
  double sw = 0, swb = 0, swt = 0;
  for (const ClockSample &c : h) {
    const double sg = std::isfinite(c.sigma_m) && c.sigma_m > 0 ? c.sigma_m : default_sigma;
    const double w = 1.0 / (sg * sg);
    sw += w;
    swb += w * c.bias_m;
    swt += w * (c.t - t_last);
  }
  s.mean = swb / sw;
  s.t_mean = t_last + swt / sw;
  s.sigma = 1.0 / std::sqrt(sw);
  const size_t n = h.size();
  if (n >= 3) {
    double ss = 0;
    for (const ClockSample &c : h) ss += (c.bias_m - s.mean) * (c.bias_m - s.mean);
    const double emp = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
    s.sigma = std::max(s.sigma, emp);
  }
  return s;
}

}  // namespace

void ClockPredictor::reset() {
  hist_.clear();
  raw_.clear();
  jumps_.clear();
  n_added_ = 0;
  on_history_changed();
}

ClockPredictor::AddResult ClockPredictor::add(const GpsTime &t, double bias_m, double sigma_m) {
  if (!finite(bias_m) || !finite(t.tow_s)) return AddResult::Rejected;
  if (!hist_.empty() && !(t - hist_.back().t > 0.0)) return AddResult::Rejected;
  AddResult r = AddResult::Accepted;
  if (!hist_.empty()) {
    const ClockPrediction p = predict(t);
    double thr = cfg_.jump_threshold_m;
    if (finite(p.sigma_m)) thr = std::max(thr, cfg_.jump_sigma_factor * p.sigma_m);
    if (p.valid && std::fabs(bias_m - p.bias_m) > thr) {
      ClockJump j;
      j.time = t;
      j.index = n_added_;
      j.size = bias_m - p.bias_m;
      jumps_.push_back(j);
      hist_.clear();  // re-anchor: the old level says nothing about the new one
      raw_.clear();
      r = AddResult::Jump;
    }
  }
  raw_.push_back({t, bias_m, sigma_m});
  hist_.push_back({t, bias_m - rate_mps_ * (t - rate_ref_), sigma_m});
  ++n_added_;
  while (hist_.size() > 1 && hist_.back().t - hist_.front().t >= cfg_.window_s) {
    hist_.pop_front();
    raw_.pop_front();
  }
  on_history_changed();
  return r;
}

void ClockPredictor::set_rate(double rate_mps, double sigma_mps) {
  rate_mps_ = finite(rate_mps) ? rate_mps : 0.0;
  rate_sigma_mps_ = finite(sigma_mps) && sigma_mps > 0 ? sigma_mps : 0.0;
  if (!raw_.empty()) rate_ref_ = raw_.back().t;
  for (size_t i = 0; i < raw_.size(); ++i)
    hist_[i].bias_m = raw_[i].bias_m - rate_mps_ * (raw_[i].t - rate_ref_);
  if (!hist_.empty()) on_history_changed();
}

ClockPrediction ClockPredictor::predict(const GpsTime &t) const {
  ClockPrediction p;
  if (hist_.empty()) return p;
  double bias = kNaN, sa = kNaN;
  GpsTime ref = hist_.back().t;
  estimate(t, bias, sa, ref);
  const double age = std::fabs(t - ref);
  const double sx = model_.sigma_x_m(age), sr = rate_sigma_mps_ * age;
  p.bias_m = bias + rate_mps_ * (t - rate_ref_);
  p.sigma_m = std::sqrt(sa * sa + sx * sx + sr * sr);
  p.age_s = t - hist_.back().t;
  p.valid = finite(p.bias_m) && finite(p.sigma_m);
  return p;
}

void EndpointPredictor::estimate(const GpsTime &, double &bias_m, double &sigma_anchor_m,
                                 GpsTime &ref) const {
  const ClockSample &s = hist_.back();
  bias_m = s.bias_m;
  sigma_anchor_m = sample_sigma(s);
  ref = s.t;
}

void MeanPredictor::on_history_changed() {
  const MeanState s = weighted_mean(hist_, cfg_.default_sigma_m);
  mean_m_ = s.mean;
  sigma_m_ = s.sigma;
  t_mean_ = s.t_mean;
}

void MeanPredictor::estimate(const GpsTime &, double &bias_m, double &sigma_anchor_m,
                             GpsTime &ref) const {
  bias_m = mean_m_;
  sigma_anchor_m = sigma_m_;
  ref = t_mean_;
}

void LinearFitPredictor::on_history_changed() {
  fitted_ = false;
  const size_t n = hist_.size();
  if (n < 3 || hist_.back().t - hist_.front().t < cfg_.min_fit_span_s) return;
  t_ref_ = hist_.back().t;
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd b(n), w(n);
  for (size_t i = 0; i < n; ++i) {
    const ClockSample &c = hist_[i];
    const double sg = sample_sigma(c);
    A(static_cast<long>(i), 0) = 1.0;
    A(static_cast<long>(i), 1) = c.t - t_ref_;
    b(static_cast<long>(i)) = c.bias_m;
    w(static_cast<long>(i)) = 1.0 / (sg * sg);
  }
  const Eigen::Matrix2d N = A.transpose() * w.asDiagonal() * A;
  const Eigen::Vector2d rhs = A.transpose() * w.asDiagonal() * b;
  Eigen::LDLT<Eigen::Matrix2d> ldlt(N);
  if (ldlt.info() != Eigen::Success) return;
  const Eigen::Vector2d x = ldlt.solve(rhs);
  Eigen::Matrix2d C = ldlt.solve(Eigen::Matrix2d::Identity());
  const Eigen::VectorXd r = b - A * x;
  const double chi2 = r.dot(w.asDiagonal() * r);
  const double dof = static_cast<double>(n) - 2.0;
  if (dof > 0 && chi2 / dof > 1.0) C *= chi2 / dof;  // the scatter, not the input sigmas
  if (!finite(x(0)) || !finite(x(1))) return;
  a_ = x(0);
  b_ = x(1);
  c00_ = C(0, 0);
  c01_ = C(0, 1);
  c11_ = C(1, 1);
  fitted_ = true;
}

void LinearFitPredictor::estimate(const GpsTime &t, double &bias_m, double &sigma_anchor_m,
                                  GpsTime &ref) const {
  if (!fitted_) {
    const MeanState s = weighted_mean(hist_, cfg_.default_sigma_m);
    bias_m = s.mean;
    sigma_anchor_m = s.sigma;
    ref = s.t_mean;
    return;
  }
  const double dt = t - t_ref_;
  bias_m = a_ + b_ * dt;
  sigma_anchor_m = std::sqrt(std::max(0.0, c00_ + 2.0 * dt * c01_ + dt * dt * c11_));
  ref = t_ref_;
}

std::unique_ptr<ClockPredictor> make_predictor_for(NoiseType t, const ClockPredictorConfig &cfg) {
  switch (t) {
    case NoiseType::WhitePM:
    case NoiseType::FlickerPM:
    case NoiseType::WhiteOrFlickerPM:
      return std::make_unique<MeanPredictor>(cfg);
    case NoiseType::RandomWalkFM:
    case NoiseType::RandomRunFM:
      return std::make_unique<LinearFitPredictor>(cfg);
    case NoiseType::WhiteFM:
    case NoiseType::FlickerFM:
    default:
      return std::make_unique<EndpointPredictor>(cfg);
  }
}

std::unique_ptr<ClockPredictor> make_predictor(const std::string &name,
                                               const ClockPredictorConfig &cfg) {
  if (name == "endpoint") return std::make_unique<EndpointPredictor>(cfg);
  if (name == "mean") return std::make_unique<MeanPredictor>(cfg);
  if (name == "linear") return std::make_unique<LinearFitPredictor>(cfg);
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Frequency offset

FrequencyEstimate estimate_frequency(const std::vector<double> &x_s, double tau0_s) {
  FrequencyEstimate f;
  const size_t n = x_s.size();
  if (n < 2 * static_cast<size_t>(kFrequencyBatches) || !(tau0_s > 0)) return f;
  std::vector<double> tb, xb;
  for (int b = 0; b < kFrequencyBatches; ++b) {
    const size_t lo = n * static_cast<size_t>(b) / kFrequencyBatches,
                 hi = n * static_cast<size_t>(b + 1) / kFrequencyBatches;
    double st = 0, sx = 0;
    int m = 0;
    for (size_t i = lo; i < hi; ++i)
      if (finite(x_s[i])) {
        st += static_cast<double>(i) * tau0_s;
        sx += x_s[i];
        ++m;
      }
    if (m < 4) continue;
    tb.push_back(st / m);
    xb.push_back(sx / m);
  }
  f.batches = static_cast<int>(tb.size());
  if (f.batches < 4) return f;
  double tm = 0, xm = 0;
  for (size_t k = 0; k < tb.size(); ++k) {
    tm += tb[k];
    xm += xb[k];
  }
  tm /= f.batches;
  xm /= f.batches;
  double stt = 0, stx = 0;
  for (size_t k = 0; k < tb.size(); ++k) {
    stt += (tb[k] - tm) * (tb[k] - tm);
    stx += (tb[k] - tm) * (xb[k] - xm);
  }
  if (!(stt > 0)) return f;
  f.rate = stx / stt;
  double ss = 0;
  for (size_t k = 0; k < tb.size(); ++k) {
    const double r = xb[k] - xm - f.rate * (tb[k] - tm);
    ss += r * r;
  }
  f.sigma = std::sqrt(ss / (f.batches - 2) / stt);
  f.significant = std::fabs(f.rate) > kFrequencySignificance * f.sigma;
  return f;
}

// ---------------------------------------------------------------------------------------------
// Series

size_t ClockSeries::valid_count() const {
  return static_cast<size_t>(std::count_if(bias_m.begin(), bias_m.end(), finite));
}

std::vector<double> ClockSeries::seconds() const {
  std::vector<double> x(bias_m.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = bias_m[i] / kSpeedOfLight_mps;
  return x;
}

ClockSeries make_series(std::vector<ClockSample> samples, double tau0_s) {
  ClockSeries s;
  samples.erase(std::remove_if(samples.begin(), samples.end(),
                               [](const ClockSample &c) { return !finite(c.bias_m); }),
                samples.end());
  if (samples.empty()) return s;
  // The engine's log arrives in time order: checked in one pass, sorted only when it is not.
  const auto earlier = [](const ClockSample &a, const ClockSample &b) { return a.t < b.t; };
  if (!std::is_sorted(samples.begin(), samples.end(), earlier))
    std::stable_sort(samples.begin(), samples.end(), earlier);
  if (!(tau0_s > 0)) {
    std::vector<double> d;
    for (size_t i = 1; i < samples.size(); ++i) {
      const double dt = samples[i].t - samples[i - 1].t;
      if (dt > 1e-6) d.push_back(dt);
    }
    tau0_s = d.empty() ? 1.0 : median(d);
  }
  s.t0 = samples.front().t;
  s.tau0_s = tau0_s;
  const double span = samples.back().t - s.t0;
  const size_t n = static_cast<size_t>(std::llround(span / tau0_s)) + 1;
  if (n > 50000000) return ClockSeries();  // absurd grid: refuse rather than exhaust memory
  s.bias_m.assign(n, kNaN);
  for (const ClockSample &c : samples) {
    const long long k = std::llround((c.t - s.t0) / tau0_s);
    if (k < 0 || static_cast<size_t>(k) >= n) continue;
    if (!finite(s.bias_m[static_cast<size_t>(k)])) s.bias_m[static_cast<size_t>(k)] = c.bias_m;
  }
  return s;
}

}  // namespace apvt
