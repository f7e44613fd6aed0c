#include "solver/velocity.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "gnss/constants.hpp"
#include "gnss/corrections.hpp"
#include "gnss/ephemeris.hpp"
#include "gnss/geodesy.hpp"
#include "solver/spd.hpp"

namespace apvt {

namespace {

struct DopplerRow {
  SatId sat;
  Eigen::Vector4d h;  // d(range rate) / d(v, drift)
  double y;           // measured range rate minus its satellite part
  double var;
};

double chi2_of(const std::vector<DopplerRow> &rows, const std::vector<bool> &skip,
               const Eigen::Vector4d &x) {
  double c = 0;
  for (size_t i = 0; i < rows.size(); ++i)
    if (!skip[i]) {
      const double r = rows[i].y - rows[i].h.dot(x);
      c += r * r / rows[i].var;
    }
  return c;
}

bool solve_rows(const std::vector<DopplerRow> &rows, const std::vector<bool> &skip,
                Eigen::Vector4d &x, Eigen::Matrix4d &cov) {
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < rows.size(); ++i)
    if (!skip[i]) {
      const Eigen::Vector4d wh = rows[i].h / rows[i].var;
      N.noalias() += wh * rows[i].h.transpose();
      b += wh * rows[i].y;
    }
  // Singular as FullPivLU would call it: pivots spanning more than 4 x epsilon.
  if (!spd_solve<4>(N, 4 * std::numeric_limits<double>::epsilon(), &b, &x, &cov)) return false;
  return x.allFinite() && cov.allFinite();
}

}  // namespace

bool range_rate_row(const SatObs &obs, const SatUse &u, const Eigen::Vector3d &r,
                    const SppConfig &cfg, RangeRate &out) {
  // The Doppler and C/N0 of the code's own signal: "C1C" -> "D1C", "S1C".
  char dcode[4] = {'D', u.code[1], u.code[2], 0}, scode[4] = {'S', u.code[1], u.code[2], 0};
  const double doppler_hz = obs.get(dcode);
  const double f = code_frequency_hz(u.sat.sys, u.code.data());
  // Satellite motion (< 1 km/s along the line of sight), a vehicle and a crystal's drift
  // (10 ppm: 3 km/s) stay far inside 100 kHz at L1; beyond it the value is no Doppler (and a
  // huge one would swamp the state it updates).
  constexpr double kMaxDoppler_hz = 1e5;
  if (!(std::fabs(doppler_hz) < kMaxDoppler_hz) || !(f > 0)) return false;
  if (!std::isfinite(u.sat_clock_drift_sps)) return false;  // no orbit evaluated for it
  SatState st;
  st.position_m = u.sat_tx_position_m;
  st.velocity_mps = u.sat_tx_velocity_mps;
  st.clock_drift_sps = u.sat_clock_drift_sps;
  // Into the frame of reception: the Earth turned during the flight.
  const double tau = u.pseudorange_m / kSpeedOfLight_mps;
  const Eigen::Vector3d rs = rotate_earth(st.position_m, tau);
  const Eigen::Vector3d vs = rotate_earth(st.velocity_mps, tau);
  const Eigen::Vector3d los = rs - r;
  const double range = los.norm();
  if (!(range > 0)) return false;
  const Eigen::Vector3d e = los / range;
  const double lambda = kSpeedOfLight_mps / f;
  const double measured = -lambda * doppler_hz;
  // The range is to the satellite at transmission rotated by the Earth's turn over the flight
  // time tau, R(we tau) s(t - tau). Its rate per second of reception: R s' (1 - tau') plus
  // we tau' (ys, -xs, 0) from the rotation angle growing with tau, where tau' = (range
  // rate) / c. Solved for the range rate: k (e.vs - e.v), k = 1 / (1 + (e.vs - we (ex ys -
  // ey xs)) / c). Both parts are ~ 800 m/s x 2.7e-6: millimetres per second, which a
  // first-order model leaves in.
  const double wr = kEarthRotation_radps * (e.x() * rs.y() - e.y() * rs.x());
  const double k = 1.0 / (1.0 + (e.dot(vs) - wr) / kSpeedOfLight_mps);
  out.h_v = -k * e;
  out.y_mps = measured - (k * e.dot(vs) - kSpeedOfLight_mps * st.clock_drift_sps);
  const double cn0 = obs.get(scode);
  const double sin_el = std::isfinite(u.sin_elevation) ? u.sin_elevation : 1.0;
  const double scale = std::isfinite(cn0) && cn0 > 0
                           ? std::pow(10.0, (45.0 - std::clamp(cn0, 20.0, 55.0)) / 20.0)
                           : 1.0 / std::sqrt(std::max(0.05, sin_el));
  out.var_m2ps2 = std::pow(cfg.doppler_sigma_mps * scale, 2);
  return true;
}

VelocityFix solve_velocity(const ObsEpoch &epoch, const Solution &sol, const SppConfig &cfg,
                           const VelocityAid *aid) {
  VelocityFix out;
  if (sol.mode == SolutionMode::None || !sol.position_m.allFinite()) return out;
  const Eigen::Vector3d r = sol.position_m;
  // Per thread, so that an epoch allocates nothing once the largest was seen (no recursion).
  thread_local std::vector<DopplerRow> rows;
  rows.clear();
  SatObsCursor obs(epoch);  // the report lists the epoch's satellites in its order
  for (const SatUse &u : sol.sats) {
    if (!u.used || !std::isfinite(u.pseudorange_m)) continue;
    const SatObs *so = obs.find(u.sat);
    if (!so) continue;
    RangeRate rr;
    if (!range_rate_row(*so, u, r, cfg, rr)) continue;
    DopplerRow row;
    row.sat = u.sat;
    row.h << rr.h_v, 1.0;
    row.y = rr.y_mps;
    row.var = rr.var_m2ps2;
    rows.push_back(row);
  }
  out.n_doppler = static_cast<int>(rows.size());
  // Aid rows where the position was aided too (its geometry is the Doppler's), or where the
  // Doppler alone leaves the four unknowns undetermined.
  const bool aided = sol.mode != SolutionMode::Full || rows.size() < 4;
  if (aid && aided && std::isfinite(aid->drift_mps) && aid->drift_sigma_mps > 0) {
    DopplerRow a;
    a.h << 0, 0, 0, 1;
    a.y = aid->drift_mps;
    a.var = aid->drift_sigma_mps * aid->drift_sigma_mps;
    rows.push_back(a);
    out.drift_aided = true;
  }
  if (aid && aided && std::isfinite(aid->up_rate_mps) && aid->up_rate_sigma_mps > 0) {
    const Eigen::Matrix3d R = enu_frame(r).rotation;
    DopplerRow a;
    a.h << R(2, 0), R(2, 1), R(2, 2), 0;
    a.y = aid->up_rate_mps;
    a.var = aid->up_rate_sigma_mps * aid->up_rate_sigma_mps;
    rows.push_back(a);
    out.up_aided = true;
  }
  if (rows.size() < 4) return out;
  thread_local std::vector<bool> skip;
  skip.assign(rows.size(), false);
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
  if (!solve_rows(rows, skip, x, cov)) return out;
  int dof = static_cast<int>(rows.size()) - 4;
  double chi2 = chi2_of(rows, skip, x);
  if (dof >= 1 && chi2 > chi2_quantile_upper(dof, cfg.chi2_alpha)) {
    // One faulty Doppler (a cycle slip inside the tracking loop, a reflection): drop the row
    // whose exclusion fits best, if the rest then passes; otherwise no velocity.
    size_t best = rows.size();
    double best_chi2 = chi2;
    Eigen::Vector4d bx = Eigen::Vector4d::Zero();
    Eigen::Matrix4d bcov = Eigen::Matrix4d::Zero();
    for (size_t i = 0; i < static_cast<size_t>(out.n_doppler); ++i) {
      std::vector<bool> s2 = skip;
      s2[i] = true;
      Eigen::Vector4d x2;
      Eigen::Matrix4d c2;
      if (!solve_rows(rows, s2, x2, c2)) continue;
      const double q = chi2_of(rows, s2, x2);
      if (q < best_chi2) {
        best_chi2 = q;
        best = i;
        bx = x2;
        bcov = c2;
      }
    }
    if (best == rows.size() || dof - 1 < 1 ||
        best_chi2 > chi2_quantile_upper(dof - 1, cfg.chi2_alpha))
      return out;
    out.excluded = rows[best].sat;
    x = bx;
    cov = bcov;
    chi2 = best_chi2;
    --dof;
  }
  out.ok = true;
  out.velocity_mps = x.head<3>();
  out.clock_drift_mps = x(3);
  out.covariance_m2ps2 = cov.topLeftCorner<3, 3>();
  out.clock_drift_sigma_mps = std::sqrt(std::max(0.0, cov(3, 3)));
  out.chi2 = chi2;
  out.dof = dof;
  return out;
}

}  // namespace apvt
