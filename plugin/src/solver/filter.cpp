#include "solver/filter.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "aiding/baro.hpp"
#include "gnss/constants.hpp"
#include "gnss/geodesy.hpp"
#include "solver/velocity.hpp"

namespace apvt {

const char *dynamics_name(Dynamics d) {
  switch (d) {
    case Dynamics::Static:
      return "static";
    case Dynamics::Pedestrian:
      return "pedestrian";
    default:
      return "vehicle";
  }
}

void acceleration_psd(Dynamics d, double &h, double &v) {
  switch (d) {
    case Dynamics::Static:
      h = v = 1e-8;
      return;
    case Dynamics::Pedestrian:
      h = 1.0;
      v = 0.01;
      return;
    default:
      h = 10.0;
      v = 0.1;
  }
}

WeatherDrift weather_drift_from(const std::vector<BaroSigmaPoint> &curve) {
  // sigma^2 = a age^2 + b age, each point weighted by its own variance (relative residuals).
  Eigen::Matrix2d n = Eigen::Matrix2d::Zero();
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (const BaroSigmaPoint &p : curve) {
    if (!(p.age_s > 0) || !(p.sigma_m > 0)) continue;
    const double v = p.sigma_m * p.sigma_m;
    const Eigen::Vector2d row(p.age_s * p.age_s / v, p.age_s / v);
    n += row * row.transpose();
    y += row;
  }
  WeatherDrift w;
  const Eigen::Vector2d c = n.ldlt().solve(y);
  if (!c.allFinite()) return w;
  w.rate_sigma_mps = std::sqrt(std::max(0.0, c(0)));
  w.bias_psd_m2ps = std::max(0.0, c(1));
  return w;
}

ClockH fit_h_coefficients(const StabilityTable &t) {
  // Columns: tau^-2, tau^-1 / 2, 2 ln2, 2 pi^2 tau / 3, each row divided by the measured AVAR
  // (relative residuals: the table spans decades).
  std::vector<Eigen::Vector4d> a;
  for (const StabilityPoint &p : t.points) {
    if (!(p.adev > 0) || !(p.tau_s > 0) || p.n_adev < 4) continue;
    const double avar = p.adev * p.adev;
    a.push_back(Eigen::Vector4d(1.0 / (p.tau_s * p.tau_s), 0.5 / p.tau_s, 2.0 * std::log(2.0),
                                2.0 * M_PI * M_PI * p.tau_s / 3.0) /
                avar);
  }
  ClockH out;
  if (a.size() < 3) return out;
  // Non-negative least squares by trying every subset of terms (four terms: 15 subsets) and
  // keeping the best fit whose coefficients are all non-negative.
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector4d best_c = Eigen::Vector4d::Zero();
  // A table of octaves has a few tens of points at most: its matrices live on the stack (this
  // runs at every re-identification); a longer one takes the heap.
  constexpr int kStackRows = 64;
  const auto fit = [&](auto A, auto ones, const int *cols, int n_cols) {
    for (size_t i = 0; i < a.size(); ++i)
      for (int j = 0; j < n_cols; ++j) A(static_cast<Eigen::Index>(i), j) = a[i](cols[j]);
    ones.setOnes();
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> c = A.colPivHouseholderQr().solve(ones);
    if (!c.allFinite() || (c.array() < 0).any()) return;
    const double r = (A * c - ones).squaredNorm();
    if (r < best) {
      best = r;
      best_c.setZero();
      for (int j = 0; j < n_cols; ++j) best_c(cols[j]) = c(j);
    }
  };
  const Eigen::Index rows = static_cast<Eigen::Index>(a.size());
  for (int mask = 1; mask < 16; ++mask) {
    int cols[4], n_cols = 0;
    for (int k = 0; k < 4; ++k)
      if (mask & (1 << k)) cols[n_cols++] = k;
    using StackA = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kStackRows, 4>;
    using StackV = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kStackRows, 1>;
    if (rows <= kStackRows)
      fit(StackA(rows, n_cols), StackV(rows), cols, n_cols);
    else
      fit(Eigen::MatrixXd(rows, n_cols), Eigen::VectorXd(rows), cols, n_cols);
  }
  if (!std::isfinite(best)) return out;
  out.white_pm_s2 = best_c(0) / 3.0;
  out.h0 = best_c(1);
  out.h_1 = best_c(2);
  out.h_2 = best_c(3);
  out.ok = true;
  return out;
}

Eigen::Matrix2d clock_process_noise(const ClockH &h, double dt) {
  const double c2 = kSpeedOfLight_mps * kSpeedOfLight_mps;
  const double sf = 0.5 * h.h0, sg = 2.0 * M_PI * M_PI * h.h_2;
  Eigen::Matrix2d q;
  q(0, 0) = sf * dt + sg * dt * dt * dt / 3.0 + 2.0 * std::log(2.0) * h.h_1 * dt * dt;
  q(0, 1) = q(1, 0) = sg * dt * dt / 2.0;
  q(1, 1) = sg * dt;
  return c2 * q;
}

Eigen::MatrixXd kalman_update(Eigen::VectorXd &x, Eigen::MatrixXd &P, const Eigen::MatrixXd &H,
                              const Eigen::VectorXd &nu, const Eigen::VectorXd &r_var) {
  Eigen::MatrixXd S = H * P * H.transpose();
  S.diagonal() += r_var;
  const Eigen::MatrixXd K =
      P * H.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(S.rows(), S.rows()));
  x += K * nu;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(P.rows(), P.rows()) - K * H;
  P = IKH * P * IKH.transpose() + K * r_var.asDiagonal() * K.transpose();
  return K;
}

namespace {

constexpr double kUnknownVar = 1e8;     // (10 km)^2: a state nothing has informed yet
constexpr double kAmbiguityVar = 1e4;   // a restarted carrier: its offset is the code's
constexpr double kDropAfter_s = 300.0;  // a satellite unseen this long loses its states
constexpr double kIsbPsd = 1e-6;        // hardware delays: constant but for temperature
constexpr double kClockJump_m = 1000.0;  // a common code innovation beyond it: a clock step

ClockH crystal_default() {
  ClockH h;
  h.h0 = 2e-19;
  h.h_1 = 7e-21;
  h.h_2 = 2e-20;
  h.ok = true;
  return h;
}

// The carrier of the code's signal, in metres, with its loss-of-lock flag.
bool carrier_of(const SatObs &so, const std::array<char, 4> &code, double freq_hz, double &m,
                bool &slip) {
  const char l[4] = {'L', code[1], code[2], 0};
  for (const ObsValue &v : so.values)
    if (std::strncmp(v.code.data(), l, 4) == 0 && std::isfinite(v.value) && v.value != 0) {
      m = v.value * kSpeedOfLight_mps / freq_hz;
      slip = (v.lli & 1) != 0;
      return true;
    }
  return false;
}

enum class Kind : uint8_t { Code, Phase, Doppler, Baro };

struct Meas {
  Kind kind;
  size_t use_index;  // into the solution's sats (code, phase, Doppler)
  SatId sat;
  Eigen::VectorXd h;
  double innovation;
  double var;
};

}  // namespace

NavFilter::NavFilter(const FilterConfig &fc, const SppConfig &cfg)
    : fc_(fc), cfg_(cfg), clock_h_(crystal_default()) {
  weather_ = weather_drift_from(paper_table3_sigma());
  if (std::isfinite(fc.baro_rate_sigma_mps)) weather_.rate_sigma_mps = fc.baro_rate_sigma_mps;
  if (std::isfinite(fc.baro_bias_psd_m2ps)) weather_.bias_psd_m2ps = fc.baro_bias_psd_m2ps;
  // The tendency changes by about its own size over 3 h.
  baro_rate_psd_m2ps3_ = weather_.rate_sigma_mps * weather_.rate_sigma_mps / 10800.0;
  if (std::isfinite(fc.clock_h0) && std::isfinite(fc.clock_h_2)) {
    clock_h_.h0 = fc.clock_h0;
    clock_h_.h_1 = 0;
    clock_h_.h_2 = fc.clock_h_2;
  }
}

void NavFilter::set_clock_stability(const ClockH &h) {
  if (std::isfinite(fc_.clock_h0) && std::isfinite(fc_.clock_h_2)) return;  // given
  if (h.ok) clock_h_ = h;
}

void NavFilter::add_baro(const MetSample &m) {
  if (std::isfinite(m.pressure_pa) && std::isfinite(m.temperature_k)) baro_pending_.push_back(m);
}

int NavFilter::add_state(double value, double var) {
  const int n = static_cast<int>(x_.size());
  x_.conservativeResize(n + 1);
  x_(n) = value;
  P_.conservativeResize(n + 1, n + 1);
  P_.row(n).setZero();
  P_.col(n).setZero();
  P_(n, n) = var;
  return n;
}

void NavFilter::drop_state(int i) {
  const int n = static_cast<int>(x_.size());
  const int tail = n - i - 1;
  x_.segment(i, tail) = x_.tail(tail).eval();
  x_.conservativeResize(n - 1);
  P_.block(i, 0, tail, n) = P_.block(i + 1, 0, tail, n).eval();
  P_.block(0, i, n, tail) = P_.block(0, i + 1, n, tail).eval();
  P_.conservativeResize(n - 1, n - 1);
  for (auto &kv : sats_) {
    if (kv.second.beta > i) --kv.second.beta;
    if (kv.second.amb > i) --kv.second.amb;
  }
}

void NavFilter::restart_ambiguity(int i, double value) {
  x_(i) = value;
  P_.row(i).setZero();
  P_.col(i).setZero();
  P_(i, i) = kAmbiguityVar;
}

void NavFilter::start(const Solution &s) {
  x_ = Eigen::VectorXd::Zero(kFixed);
  P_ = Eigen::MatrixXd::Zero(kFixed, kFixed);
  sats_.clear();
  x_.segment<3>(kR) = s.position_m;
  // The snapshot's covariance is formal; twice its sigma leaves room for what it does not model.
  P_.block<3, 3>(kR, kR) = 4.0 * s.covariance_m2;
  double ah, av;
  acceleration_psd(fc_.dynamics, ah, av);
  if (s.velocity_mps.allFinite()) {
    x_.segment<3>(kV) = s.velocity_mps;
    P_.block<3, 3>(kV, kV) = 4.0 * s.velocity_covariance_m2ps2;
  } else {
    // Unknown: what the dynamics allow over a minute.
    P_.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * std::max(1e-4, ah * 60.0);
  }
  bool gps = false, bds = false;
  for (const SatUse &u : s.sats)
    if (u.used) (u.sat.sys == Sys::BDS ? bds : gps) = true;
  const double cs2 = std::isfinite(s.clock_sigma_m) ? 4.0 * s.clock_sigma_m * s.clock_sigma_m : 100.0;
  x_(kB) = s.clock_bias_m;
  P_(kB, kB) = cs2;
  x_(kIsb) = gps && bds ? s.isb_m : 0.0;
  // BDS alone: the BDS clock is the solved one (b + isb), so isb is known as b's complement.
  P_(kIsb, kIsb) = gps && bds ? cs2 : kUnknownVar;
  if (bds && !gps) P_(kB, kIsb) = P_(kIsb, kB) = 0;
  if (std::isfinite(s.clock_drift_mps)) {
    x_(kD) = s.clock_drift_mps;
    P_(kD, kD) = 4.0 * s.clock_drift_sigma_mps * s.clock_drift_sigma_mps;
  } else {
    P_(kD, kD) = 1e4;
  }
  x_(kHb) = 0;
  P_(kHb, kHb) = kUnknownVar;
  // The broadcast model's stated accuracy (SppConfig::iono_error_ratio, RTKLIB's 0.5).
  P_(kIono, kIono) = cfg_.iono_error_ratio * cfg_.iono_error_ratio;
  // The tendency starts at none, with the weather's typical size as the sigma.
  P_(kHbRate, kHbRate) = weather_.rate_sigma_mps * weather_.rate_sigma_mps;
  hb_init_ = false;
  t_ = s.time;
  last_update_ = last_clock_fix_ = s.time;
  init_ = true;
}

void NavFilter::propagate(double dt) {
  if (!(dt > 0)) return;
  const int n = static_cast<int>(x_.size());
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
  // Standing still (the trial, or static dynamics): the position is carried over, not moved by
  // a velocity estimate (whose uncertainty across two lines of sight can be tens of m/s).
  const bool held = still_ || fc_.dynamics == Dynamics::Static;
  if (!held) F.block<3, 3>(kR, kV) = Eigen::Matrix3d::Identity() * dt;
  F(kB, kD) = dt;
  F(kHb, kHbRate) = dt;
  const double phi = std::exp(-dt / fc_.range_bias_tau_s);
  const double phi_iono = std::exp(-dt / fc_.iono_error_tau_s);
  F(kIono, kIono) = phi_iono;
  for (const auto &kv : sats_)
    if (kv.second.beta >= 0) F(kv.second.beta, kv.second.beta) = phi;
  x_ = F * x_;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  double ah, av;
  acceleration_psd(held ? Dynamics::Static : fc_.dynamics, ah, av);
  const Eigen::Matrix3d R = enu_rotation(geodetic_from_ecef(position()));
  const Eigen::Matrix3d qa = R.transpose() * Eigen::Vector3d(ah, ah, av).asDiagonal() * R;
  Q.block<3, 3>(kR, kR) = qa * dt * dt * dt / 3.0;
  Q.block<3, 3>(kR, kV) = Q.block<3, 3>(kV, kR) = qa * dt * dt / 2.0;
  Q.block<3, 3>(kV, kV) = qa * dt;
  const Eigen::Matrix2d qc = clock_process_noise(clock_h_, dt);
  Q(kB, kB) = qc(0, 0);
  Q(kB, kD) = Q(kD, kB) = qc(0, 1);
  Q(kD, kD) = qc(1, 1);
  Q(kIsb, kIsb) = kIsbPsd * dt;
  const double qr = baro_rate_psd_m2ps3_;
  Q(kHb, kHb) = weather_.bias_psd_m2ps * dt + qr * dt * dt * dt / 3.0;
  Q(kHb, kHbRate) = Q(kHbRate, kHb) = qr * dt * dt / 2.0;
  Q(kHbRate, kHbRate) = qr * dt;
  Q(kIono, kIono) = cfg_.iono_error_ratio * cfg_.iono_error_ratio * (1.0 - phi_iono * phi_iono);
  for (const auto &kv : sats_) {
    // The bias keeps its steady-state variance, the one P started it with.
    if (kv.second.beta >= 0) Q(kv.second.beta, kv.second.beta) = 0;
    if (kv.second.amb >= 0) Q(kv.second.amb, kv.second.amb) = fc_.ambiguity_psd_m2ps * dt;
  }
  P_ = F * P_ * F.transpose() + Q;
  if (held) {
    // Not moving: the velocity is zero, known to the static model's spread.
    x_.segment<3>(kV).setZero();
    P_.middleRows<3>(kV).setZero();
    P_.middleCols<3>(kV).setZero();
    P_.block<3, 3>(kV, kV) = Q.block<3, 3>(kV, kV);
  }
  // The jitter of the new epoch is independent of everything before it.
  x_(kJ) = 0;
  P_.row(kJ).setZero();
  P_.col(kJ).setZero();
  P_(kJ, kJ) = kSpeedOfLight_mps * kSpeedOfLight_mps * clock_h_.white_pm_s2;
  for (const auto &kv : sats_) {
    const int b = kv.second.beta;
    if (b >= 0) P_(b, b) += kv.second.beta_var * (1.0 - phi * phi);
  }
  t_ = t_ + dt;
}

bool NavFilter::step(const ObsEpoch &epoch, const NavContext &nav, const MetSample *met,
                     const Solution &snapshot, Solution &out) {
  const bool snapshot_good = snapshot.mode == SolutionMode::Full && snapshot.trusted;
  if (init_ && (epoch.time - last_update_ > fc_.max_coast_s ||
                !(P_.block<3, 3>(kR, kR).trace() < 1e10)))
    init_ = false;  // lost: start again from the next good snapshot fix
  if (!init_) {
    baro_pending_.erase(std::remove_if(baro_pending_.begin(), baro_pending_.end(),
                                       [&](const MetSample &m) { return m.time < epoch.time; }),
                        baro_pending_.end());
    if (!snapshot_good) return false;
    start(snapshot);
  } else if (fc_.standstill && fc_.dynamics != Dynamics::Static) {
    // The trial runs on the live state; a rejected one is undone from this copy.
    const NavFilter saved = *this;
    still_ = true;
    const bool still = update(epoch, nav, met, snapshot, out, true);
    still_ = false;
    if (still) {
      out.flags |= kFlagStandstill;
      return true;
    }
    *this = saved;
  }
  return update(epoch, nav, met, snapshot, out, false);
}

bool NavFilter::update(const ObsEpoch &epoch, const NavContext &nav, const MetSample *met,
                       const Solution &snapshot, Solution &out, bool strict) {
  const bool snapshot_good = snapshot.mode == SolutionMode::Full && snapshot.trusted;
  // Barometer samples up to this epoch, each at its own time.
  std::sort(baro_pending_.begin(), baro_pending_.end(),
            [](const MetSample &a, const MetSample &b) { return a.time < b.time; });
  size_t used_baro = 0;
  double baro_height = kNaN;
  for (const MetSample &m : baro_pending_) {
    if (epoch.time < m.time) break;
    ++used_baro;
    if (!have_baro_ref_) {
      baro_ref_ = m;
      have_baro_ref_ = true;
    }
    double late_var = 0;
    if (t_ < m.time) {
      propagate(m.time - t_);
    } else {
      // A sample older than the state: the height moved since by the vertical velocity.
      const Eigen::Vector3d up = enu_rotation(geodetic_from_ecef(position())).row(2).transpose();
      const double vu = up.dot(x_.segment<3>(kV));
      const double dt = t_ - m.time;
      late_var = dt * dt * (vu * vu + up.dot(P_.block<3, 3>(kV, kV) * up));
    }
    const double h_rel =
        hypsometric_height_m(m.pressure_pa, m.temperature_k, baro_ref_.pressure_pa,
                             baro_ref_.temperature_k, 0.0);
    double h;
    Eigen::Vector3d grad;
    height_and_gradient(position(), HeightForm::Geodetic, h, grad);
    if (!hb_init_) {
      x_(kHb) = h_rel - h;
      hb_init_ = true;
    }
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, x_.size());
    H.block<1, 3>(0, kR) = grad.transpose();
    H(0, kHb) = 1.0;
    const double sh = pressure_step_height_m(m.pressure_pa, m.temperature_k, fc_.baro_sigma_pa);
    const double var = sh * sh + late_var;
    const double nu = h_rel - (h + x_(kHb));
    const double s = (H * P_ * H.transpose())(0, 0) + var;
    const double gate = chi2_quantile_upper(1, cfg_.chi2_alpha);
    if (nu * nu / s > gate && P_(kHb, kHb) < 1e6) continue;  // a sample the state refutes
    kalman_update(x_, P_, H, Eigen::VectorXd::Constant(1, nu), Eigen::VectorXd::Constant(1, var));
    baro_height = h_rel - x_(kHb);
  }
  baro_pending_.erase(baro_pending_.begin(), baro_pending_.begin() + used_baro);
  if (t_ < epoch.time) propagate(epoch.time - t_);

  // Linearise every satellite at the predicted position.
  out = Solution();
  out.time = epoch.time;
  const std::vector<RangeRow> rows = range_rows(epoch, nav, cfg_, position(), met, out);
  for (const RangeRow &r : rows) {
    SatStates &st = sats_[out.sats[r.use_index].sat];
    if (st.beta < 0) st.beta = add_state(0.0, r.bias_var_m2);
    st.beta_var = r.bias_var_m2;  // follows the elevation
    st.last_seen = epoch.time;
  }
  // Satellites gone for a while take their states with them.
  for (auto it = sats_.begin(); it != sats_.end();) {
    if (epoch.time - it->second.last_seen > kDropAfter_s) {
      if (it->second.amb >= 0) drop_state(it->second.amb);
      if (it->second.beta >= 0) drop_state(it->second.beta);
      it = sats_.erase(it);
    } else {
      ++it;
    }
  }

  auto clock_of = [&](int slot) { return x_(kB) + x_(kJ) + (slot == 1 ? x_(kIsb) : 0.0); };
  std::vector<Meas> meas;
  // A receiver clock step (a millisecond of steering) shows as one common code innovation.
  std::vector<double> code_nu;
  for (const RangeRow &r : rows) {
    const SatStates &st = sats_[out.sats[r.use_index].sat];
    code_nu.push_back(r.pseudorange_m - (r.model_m + clock_of(r.slot) + x_(st.beta) +
                                         out.sats[r.use_index].iono_m * x_(kIono)));
  }
  if (!code_nu.empty()) {
    std::vector<double> sorted = code_nu;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double med = sorted[sorted.size() / 2];
    if (std::fabs(med) > kClockJump_m && med * med > 100.0 * P_(kB, kB)) {
      x_(kB) += med;
      P_(kB, kB) += med * med;
      for (auto &kv : sats_)
        if (kv.second.amb >= 0) P_(kv.second.amb, kv.second.amb) = kAmbiguityVar;
      out.flags |= kFlagClockStale;
      for (double &v : code_nu) v -= med;
    }
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const RangeRow &r = rows[i];
    const SatUse &u = out.sats[r.use_index];
    SatStates &st = sats_[u.sat];
    // Code and carrier share the geometry and the clock; each has its own offset state.
    // The ionosphere delays the code and advances the carrier.
    const auto range_h = [&](int offset_state, double iono_sign) {
      Eigen::VectorXd h = Eigen::VectorXd::Zero(x_.size());
      h.segment<3>(kR) = -r.los;
      h(kB) = h(kJ) = 1.0;
      if (r.slot == 1) h(kIsb) = 1.0;
      h(offset_state) = 1.0;
      h(kIono) = iono_sign * u.iono_m;
      return h;
    };
    meas.push_back(
        {Kind::Code, r.use_index, u.sat, range_h(st.beta, 1.0), code_nu[i], r.noise_var_m2});
    const SatObs *so = nullptr;
    for (const SatObs &o : epoch.sats)
      if (o.sat == u.sat) so = &o;
    double phase_m;
    bool slip = false;
    if (so && carrier_of(*so, u.code, r.freq_hz, phase_m, slip)) {
      const double model = r.model_m - 2.0 * u.iono_m + clock_of(r.slot) - u.iono_m * x_(kIono);
      if (st.amb < 0) {
        st.amb = add_state(phase_m - model, kAmbiguityVar);
      } else if (slip) {
        restart_ambiguity(st.amb, phase_m - model);
      }
      meas.push_back({Kind::Phase, r.use_index, u.sat, range_h(st.amb, -1.0),
                      phase_m - model - x_(st.amb),
                      std::pow(fc_.phase_sigma_m / std::max(0.1, u.sin_elevation), 2)});
    }
    RangeRate rr;
    if (so && range_rate_row(*so, u, position(), cfg_, rr)) {
      Meas d{Kind::Doppler, r.use_index, u.sat, Eigen::VectorXd::Zero(x_.size()),
             rr.y_mps - (rr.h_v.dot(x_.segment<3>(kV)) + x_(kD)), rr.var_m2ps2};
      d.h.segment<3>(kV) = rr.h_v;
      d.h(kD) = 1.0;
      meas.push_back(d);
    }
  }
  const int nn = static_cast<int>(x_.size());
  for (Meas &m : meas)
    if (m.h.size() < nn) {
      const int old = static_cast<int>(m.h.size());
      m.h.conservativeResize(nn);
      m.h.tail(nn - old).setZero();
    }

  // Innovation test with exclusion: the row with the largest normalised innovation goes (a
  // carrier row restarts its ambiguity: a slip), until the rest passes or three are gone.
  std::vector<bool> drop(meas.size(), false);
  Eigen::MatrixXd H, S;
  Eigen::VectorXd nu;
  std::vector<int> idx;
  double nis = 0;
  bool passed = false;
  for (int round = 0; round < 4; ++round) {
    idx.clear();
    for (size_t i = 0; i < meas.size(); ++i)
      if (!drop[i]) idx.push_back(static_cast<int>(i));
    const int m = static_cast<int>(idx.size());
    if (m == 0) break;
    H.resize(m, nn);
    nu.resize(m);
    Eigen::VectorXd rv(m);
    for (int k = 0; k < m; ++k) {
      H.row(k) = meas[idx[k]].h.transpose();
      nu(k) = meas[idx[k]].innovation;
      rv(k) = meas[idx[k]].var;
    }
    S = H * P_ * H.transpose();
    S.diagonal() += rv;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    const Eigen::VectorXd w = ldlt.solve(nu);
    nis = nu.dot(w);
    if (nis <= chi2_quantile_upper(m, cfg_.chi2_alpha)) {
      passed = true;
      break;
    }
    if (strict) return false;
    if (round == 3 || !cfg_.raim_fde) break;
    // The row to blame is the one with the largest w-test statistic (Baarda): the innovation
    // vector's projection on that row's fault direction, which accounts for the correlation
    // the shared states put between rows (a code and a carrier row of one satellite move
    // together with the position; a code step shows only in their difference).
    const Eigen::MatrixXd Sinv = ldlt.solve(Eigen::MatrixXd::Identity(m, m));
    int worst = -1;
    double worst_z = 0;
    for (int k = 0; k < m; ++k) {
      const double z = std::fabs(w(k)) / std::sqrt(std::max(1e-300, Sinv(k, k)));
      if (z > worst_z && meas[idx[k]].kind != Kind::Baro) {
        worst_z = z;
        worst = k;
      }
    }
    if (worst < 0) break;
    const Meas &bad = meas[idx[worst]];
    drop[idx[worst]] = true;
    if (bad.kind == Kind::Phase) {
      const int a = sats_[bad.sat].amb;
      restart_ambiguity(a, x_(a) + bad.innovation);
      // Its restarted ambiguity absorbs the row: keep it, innovation now zero.
      drop[idx[worst]] = false;
      meas[idx[worst]].innovation = 0;
    } else if (bad.kind == Kind::Code) {
      out.flags |= kFlagSatExcluded;
      out.sats[bad.use_index].reject = "excluded by the innovation test";
    }
  }
  if (strict && !passed) return false;
  last_nis_ = nis;
  last_dof_ = static_cast<int>(idx.size());
  if (!passed) out.flags |= kFlagResidualFailed;

  // Update.
  const Eigen::Vector3d r_pred = position();
  int n_code = 0;
  for (int k = 0; k < static_cast<int>(idx.size()); ++k)
    if (meas[idx[k]].kind == Kind::Code) ++n_code;
  Eigen::MatrixXd K;
  if (!idx.empty()) {
    Eigen::VectorXd rv(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) rv(k) = meas[idx[k]].var;
    K = kalman_update(x_, P_, H, nu, rv);
    if (n_code > 0) last_update_ = epoch.time;
    if (n_code >= 4) last_clock_fix_ = epoch.time;
  }

  // A filter whose own innovations fail and that left the snapshot far behind has diverged:
  // start again from it. One that passes keeps its state: the snapshot's single-epoch test
  // lets through faults (a code step of a few sigma) that the filter's prediction catches.
  if (snapshot_good && !passed) {
    const Eigen::Matrix3d C = P_.block<3, 3>(kR, kR) + snapshot.covariance_m2;
    const Eigen::Vector3d d = position() - snapshot.position_m;
    if (d.dot(C.ldlt().solve(d)) > chi2_quantile_upper(3, cfg_.chi2_alpha)) {
      start(snapshot);
      out = snapshot;
      return true;
    }
  }

  // A state that is no longer a number (a measurement that slipped past every check) must not
  // become a fix: the filter starts again from the next good snapshot.
  if (!x_.allFinite() || !P_.allFinite()) {
    init_ = false;
    return false;
  }

  // The solution.
  out.position_m = position();
  out.covariance_m2 = P_.block<3, 3>(kR, kR);
  out.velocity_mps = x_.segment<3>(kV);
  out.velocity_covariance_m2ps2 = P_.block<3, 3>(kV, kV);
  out.clock_drift_mps = x_(kD);
  out.clock_drift_sigma_mps = std::sqrt(std::max(0.0, P_(kD, kD)));
  bool gps = false, bds = false;
  std::vector<Eigen::Vector3d> los_enu;
  std::vector<int> slots;
  const Eigen::Matrix3d R = enu_rotation(geodetic_from_ecef(position()));
  for (const RangeRow &r : rows) {
    SatUse &u = out.sats[r.use_index];
    if (std::strcmp(u.reject, "excluded by the innovation test") == 0) continue;
    const SatStates &st = sats_[u.sat];
    u.used = true;
    // Post-fit: the model linearised at the prediction, moved to the updated state.
    u.residual_m = r.pseudorange_m - (r.model_m - r.los.dot(position() - r_pred) +
                                      clock_of(r.slot) + x_(st.beta) + u.iono_m * x_(kIono));
    u.sigma_m = std::sqrt(r.noise_var_m2);
    (r.slot == 1 ? bds : gps) = true;
    los_enu.push_back(R * r.los);
    slots.push_back(r.slot);
  }
  out.n_sats = n_code;
  // The clock of this epoch: its predictable part and this epoch's jitter.
  Eigen::VectorXd a = Eigen::VectorXd::Zero(x_.size());
  a(kB) = a(kJ) = 1.0;
  if (!gps) a(kIsb) = 1.0;
  out.clock_bias_m = a.dot(x_);
  out.clock_sigma_m = std::sqrt(std::max(0.0, a.dot(P_ * a)));
  out.isb_m = gps && bds ? x_(kIsb) : 0.0;
  out.chi2 = nis;
  out.dof = static_cast<int>(idx.size());
  out.iterations = 1;
  const bool aided = n_code < 4;
  out.dop = geometry_dops(los_enu, slots, aided, aided && hb_init_);
  if (n_code >= 4)
    out.mode = SolutionMode::Full;
  else if (n_code == 3)
    out.mode = SolutionMode::Clock;
  else if (n_code == 2)
    out.mode = SolutionMode::ClockBaro;
  else
    out.mode = SolutionMode::None;
  if (aided) {
    out.flags |= kFlagClockPredicted;
    // As the snapshot's: the time since the clock was last determined by the ranges alone.
    out.clock_age_s = epoch.time - last_clock_fix_;
    if (hb_init_) out.flags |= kFlagBaroAided;
  }
  if (hb_init_) {
    out.baro_height_m = std::isfinite(baro_height) ? baro_height : kNaN;
  }
  if (!(out.dop.pdop <= cfg_.max_pdop)) out.flags |= kFlagPdopHigh;
  if (!(out.dop.vdop <= cfg_.max_vdop)) out.flags |= kFlagVdopHigh;

  // Protection levels: covariance (fault-free) and the slope of each row of this update.
  const Eigen::Matrix3d Q = R * out.covariance_m2 * R.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Q.topLeftCorner<2, 2>());
  out.vpl_m = normal_upper_quantile(cfg_.integrity_risk / 2) * std::sqrt(std::max(0.0, Q(2, 2)));
  out.hpl_m = std::sqrt(-2.0 * std::log(cfg_.integrity_risk)) *
              std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  if (!idx.empty()) {
    const int m = static_cast<int>(idx.size());
    const Eigen::MatrixXd Sinv =
        Eigen::LDLT<Eigen::MatrixXd>(S).solve(Eigen::MatrixXd::Identity(m, m));
    const double lambda =
        detectable_lambda(m, chi2_quantile_upper(m, cfg_.chi2_alpha), cfg_.missed_detection);
    double hs = 0, vs = 0;
    for (int k = 0; k < m; ++k) {
      const Eigen::Vector3d dp = R * K.block<3, 1>(kR, k);
      const double d = std::sqrt(std::max(1e-300, Sinv(k, k)));
      hs = std::max(hs, std::hypot(dp.x(), dp.y()) / d);
      vs = std::max(vs, std::fabs(dp.z()) / d);
    }
    out.hpl_m = std::max(out.hpl_m, hs * std::sqrt(lambda));
    out.vpl_m = std::max(out.vpl_m, vs * std::sqrt(lambda));
  }
  if (!(out.hpl_m <= cfg_.hal_m) || !(out.vpl_m <= cfg_.val_m)) out.flags |= kFlagPlAboveAlert;
  const bool solved = out.mode != SolutionMode::None && !(out.flags & kFlagResidualFailed);
  out.trusted = solved;
  // The PDOP flag is the paper's rule and stays in the flags; validity is the alert limits':
  // the filter's covariance already carries the geometry.
  out.valid = solved && !(out.flags & kFlagPlAboveAlert);
  return true;
}

}  // namespace apvt
