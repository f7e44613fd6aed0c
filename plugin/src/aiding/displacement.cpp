#include "aiding/displacement.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "gnss/corrections.hpp"

namespace apvt {

void CarrierDisplacement::note(const ObsEpoch &epoch) {
  if (epoch.flag == 1) {
    reset();
    return;
  }
  for (const SatObs &so : epoch.sats)
    for (const ObsValue &v : so.values)
      if (v.code[0] == 'L' && (v.lli & 1u)) {
        const auto it = find_sorted(prev_, so.sat);
        if (it != prev_.end()) prev_.erase(it);
      }
}

bool CarrierDisplacement::update(const ObsEpoch &epoch, const Eigen::Vector3d &rx_position_m,
                                 const std::vector<SatUse> &sats, Eigen::Vector3d &delta_m,
                                 std::vector<SatId> *slipped) {
  Sats &now = now_;
  now.clear();
  // The solver's report lists the epoch's satellites in its order, each with the signal it
  // selected there.
  SatObsCursor observations(epoch);
  for (const SatUse &u : sats) {
    if (!u.used || !std::isfinite(u.sat_clock_m)) continue;
    const SatObs *so = observations.find(u.sat);
    if (!so || !u.code[0]) continue;
    const char carrier[4] = {'L', u.code[1], u.code[2], 0};
    const double f_hz = code_frequency_hz(so->sat.sys, carrier);
    for (const ObsValue &v : so->values) {
      // A loss-of-lock mark means the carrier cannot be differenced with the last epoch.
      if (!has_code(v, carrier) || !std::isfinite(v.value) || v.value == 0.0 || (v.lli & 1u) ||
          f_hz <= 0)
        continue;
      const Sat sat{v.value * kSpeedOfLight_mps / f_hz, u.sat_position_m, u.sat_clock_m, u.iono_m,
                    u.tropo_m};
      auto same = std::find_if(now.begin(), now.end(),
                               [&](const std::pair<SatId, Sat> &e) { return e.first == u.sat; });
      if (same != now.end())
        same->second = sat;  // the last value of a repeated code, as before
      else
        now.push_back({u.sat, sat});
    }
  }
  std::sort(now.begin(), now.end(),
            [](const std::pair<SatId, Sat> &a, const std::pair<SatId, Sat> &b) {
              return a.first < b.first;
            });
  const bool chained =
      have_prev_ && epoch.time - prev_time_ > 0 && epoch.time - prev_time_ <= cfg_.max_gap_s;
  std::vector<Obs> &obs = obs_;
  std::vector<SatId> &ids = ids_;
  obs.clear();
  ids.clear();
  if (chained) {
    for (const auto &kv : now) {
      const auto it = find_sorted(prev_, kv.first);
      if (it == prev_.end()) continue;
      const Sat &a = it->second, &b = kv.second;
      // Range change if the receiver had not moved, and the modelled satellite clock,
      // ionosphere (advances the carrier) and troposphere changes.
      const double static_change =
          (b.position_m - prev_rx_m_).norm() - (a.position_m - prev_rx_m_).norm();
      const double y = (b.carrier_m - a.carrier_m) - static_change + (b.clock_m - a.clock_m) +
                       (b.iono_m - a.iono_m) - (b.tropo_m - a.tropo_m);
      obs.push_back({(b.position_m - prev_rx_m_).normalized(), y});
      ids.push_back(kv.first);
    }
  }
  have_prev_ = true;
  prev_time_ = epoch.time;
  prev_rx_m_ = rx_position_m;
  prev_.swap(now);
  if (!chained) return false;
  // y = -los . dx + dclock: solve, then drop the worst satellite while it looks like a slip.
  // By the 4 x 4 normal equations (Cholesky): this runs every epoch, and a QR of the n x 4
  // design cost several times as much. Line-of-sight geometry of four or more satellites is
  // conditioned far within what squaring the condition number can afford (N's condition is
  // 1e2-1e4); a geometry near degenerate, where it would not be (LLT fails, or its pivots
  // span more than 1e8, a lower bound of N's condition), is solved by column-pivoting QR
  // as before.
  const auto fit = [&](int &worst) -> std::pair<Eigen::Vector4d, double> {
    const int n = static_cast<int>(obs.size());
    const auto row = [&](int i) {
      Eigen::Vector4d h;
      h << -obs[i].los, 1.0;
      return h;
    };
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector4d h = row(i);
      N.noalias() += h * h.transpose();
      b += h * obs[i].y;
    }
    const Eigen::LLT<Eigen::Matrix4d> llt(N);
    const Eigen::Vector4d pivots = llt.matrixLLT().diagonal().array().square();
    Eigen::Vector4d x;
    if (llt.info() == Eigen::Success && pivots.minCoeff() > 1e-8 * pivots.maxCoeff()) {
      x = llt.solve(b);
    } else {
      Eigen::MatrixX4d A(n, 4);
      Eigen::VectorXd y(n);
      for (int i = 0; i < n; ++i) {
        A.row(i) = row(i).transpose();
        y(i) = obs[i].y;
      }
      x = A.colPivHouseholderQr().solve(y);
    }
    double largest = -1;
    for (int i = 0; i < n; ++i) {
      const double r = std::fabs(obs[i].y - row(i).dot(x));
      if (std::isnan(r)) {  // nothing to trust in this fit: drop that row first
        worst = i;
        return {x, std::numeric_limits<double>::infinity()};
      }
      if (r > largest) {
        largest = r;
        worst = i;
      }
    }
    return {x, largest};
  };
  while (static_cast<int>(obs.size()) >= cfg_.min_sats) {
    int worst = 0;
    const std::pair<Eigen::Vector4d, double> xr = fit(worst);
    const Eigen::Vector4d &x = xr.first;
    if (xr.second <= cfg_.max_residual_m) {
      delta_m = x.head<3>();
      return true;
    }
    if (slipped) slipped->push_back(ids[worst]);
    obs.erase(obs.begin() + worst);
    ids.erase(ids.begin() + worst);
  }
  return false;
}

}  // namespace apvt
