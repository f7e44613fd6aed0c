#include "solver/spp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "gnss/corrections.hpp"
#include "gnss/geodesy.hpp"
#include "solver/spd.hpp"

namespace apvt {

const char *mode_name(SolutionMode m) {
  switch (m) {
    case SolutionMode::Full:
      return "FULL";
    case SolutionMode::Baro:
      return "BARO";
    case SolutionMode::Clock:
      return "CLOCK";
    case SolutionMode::ClockBaro:
      return "CLOCK_BARO";
    default:
      return "NONE";
  }
}

bool mode_from_name(const std::string &name, SolutionMode &m) {
  for (SolutionMode k : {SolutionMode::None, SolutionMode::Full, SolutionMode::Baro,
                         SolutionMode::Clock, SolutionMode::ClockBaro})
    if (name == mode_name(k)) {
      m = k;
      return true;
    }
  return false;
}

namespace {

// Regularised upper incomplete gamma Q(a, x), series below a+1 and Lentz continued fraction
// above (the standard split; both converge fast there). Needed for the chi-square quantile.
double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  const double lg = std::lgamma(a);
  if (x < a + 1.0) {
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 500; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - lg);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}

// What linearise derives from the receiver position through the satellite's direction: the
// pointing and the atmosphere along it. Through the direction they change by less than 2e-5 m
// per metre the receiver moves (at 5 deg elevation the troposphere's mapping slope, 300 m/rad,
// times the 1/20000 km the elevation turns per metre). The troposphere also thins with height,
// by 3e-4 m of zenith delay per metre up (standard atmosphere; ten times that along a 5 deg
// slant): that part is carried to first order, by the slant's height rate along the local
// vertical (its second order: 1e-8 m over a metre). Within a metre of the point where they
// were computed they are reused: at most 2e-5 m per satellite, 1/25000 of the smallest range
// sigma the weights assign (0.5 m), so with n satellites the fix moves by at most
// sqrt(n)/25000 of its own sigma whatever its DOP (measured on the shared days: within the
// CSV's 0.1 mm at PDOP 2, 0.5 mm at a BeiDou pair's PDOP 1300). An epoch seeded from the
// previous fix moves less than a metre in its first step (carrier-smoothed ranges: on the USNO
// day this halved the pointing work of a FULL epoch), and every later iteration, the final
// residuals, the report and the exclusion trials are closer still; there the solver otherwise
// repeats the same trigonometry two to ten times an epoch. Farther away they are computed
// again, so a cold start or a fast vehicle converges on the exact model.
constexpr double kPointingReuse_m = 1.0;
struct Pointing {
  bool set = false;
  Eigen::Vector3d at_m = Eigen::Vector3d::Zero();
  double az_rad = 0, el_rad = 0, iono_m = 0, tropo_m = 0;
  double sin_el = 1;  // the variance model's, once per pointing rather than per iteration
  Eigen::Vector3d up = Eigen::Vector3d::Zero();  // the local vertical at at_m (ECEF)
  double tropo_per_up_m = 0;                     // d(tropo_m)/d(height) [m/m]
};

// A measurement that survived the per-satellite checks, with what is fixed for the epoch.
struct Candidate {
  size_t use_index;  // into Solution::sats
  int sys_slot;      // 0 = GPS, 1 = BDS
  double pseudorange_m;
  double freq_hz;
  Eigen::Vector3d sat_pos_m;  // ECEF at transmission time
  double sat_clock_m;         // c x (clock - group delay) for this signal
  double sat_var_m2;
  mutable Pointing pointing;  // a cache: the candidate itself does not change
};

struct Row {
  size_t cand;
  Eigen::Vector3d los;
  double residual_m;
  double var_m2;
  double noise_var_m2;  // the receiver's part of var_m2 (noise, multipath)
  // d(predicted range)/dx of the whole model as linearised (pointing held): the line of sight,
  // the Earth's turn over the flight time growing with the range, the troposphere's height
  // rate. The normal equations use -los (the fix they converge to is defined by it); a
  // residual carried along a step needs every first-order term.
  Eigen::Vector3d grad;
  double range_m;
};

// P(chi'^2(dof, lambda) <= x): the noncentral chi-square as a Poisson mixture of central ones,
// sum_j Pois(j; lambda/2) P(dof/2 + j, x/2). One incomplete gamma function, then
// P(a+1, y) = P(a, y) - y^a e^-y / Gamma(a+1) and the Poisson weights by their own recurrence
// (the search evaluates this some twenty times per dof; a gamma function per term made it a
// noticeable share of a day's run). Absolute errors stay near 1e-16, far below any p_md.
double noncentral_chi2_cdf(int dof, double lambda, double x) {
  const double h = 0.5 * lambda, y = 0.5 * x;
  const int jmax = static_cast<int>(h + 12.0 * std::sqrt(h) + 60.0);
  double a = 0.5 * dof;
  double p = 1.0 - gamma_q(a, y);
  double t = y > 0 ? std::exp(a * std::log(y) - y - std::lgamma(a + 1.0)) : 0.0;
  // Weights in log form where e^-h would underflow, else by multiplication.
  const bool linear = h < 500;
  double wj = std::exp(-h);
  const double log_h = h > 0 ? std::log(h) : 0.0;
  double sum = 0;
  for (int j = 0; j <= jmax; ++j) {
    if (!linear) wj = std::exp(-h + j * log_h - std::lgamma(j + 1.0));
    if (h == 0 && j > 0) break;
    if (wj == 0 && j > h) break;
    sum += wj * std::max(0.0, p);
    p -= t;
    t *= y / (a + 1.0);
    a += 1.0;
    if (linear) wj *= h / (j + 1);
  }
  return sum;
}

}  // namespace

// The noncentrality a single fault must give the residual statistic to be detected by the test
// at threshold x with probability 1 - p_md (RAIM's "p_bias" is its square root).
double detectable_lambda_search(int dof, double x, double p_md);

double detectable_lambda(int dof, double x, double p_md) {
  // Called for every fix with the cached chi-square threshold of its dof and the run's one
  // p_md, and each search costs thousands of incomplete gamma functions (80 % of a day's run):
  // remembered per dof and thread, recomputed when x or p_md differ.
  struct Entry {
    double x = kNaN, p_md = kNaN, lambda = kNaN;
  };
  thread_local std::vector<Entry> cache;
  if (dof < 0 || dof >= 256) return detectable_lambda_search(dof, x, p_md);
  if (static_cast<size_t>(dof) >= cache.size()) cache.resize(static_cast<size_t>(dof) + 1);
  Entry &e = cache[static_cast<size_t>(dof)];
  if (!(e.x == x && e.p_md == p_md)) e = {x, p_md, detectable_lambda_search(dof, x, p_md)};
  return e.lambda;
}

double detectable_lambda_search(int dof, double x, double p_md) {
  // g(lambda) = cdf - p_md falls with lambda. Bracket the root by doubling, then regula falsi
  // with the Illinois step (superlinear, about ten cdf evaluations where bisection to the last
  // bit takes sixty) to a relative width of 1e-12, far below any printed protection level.
  // The upper end is returned: a fault that large is missed with probability p_md at most.
  auto g = [&](double lambda) { return noncentral_chi2_cdf(dof, lambda, x) - p_md; };
  double lo = 0, hi = 1.0, glo = g(lo), ghi = g(hi);
  while (ghi > 0 && hi < 1e6) {
    lo = hi;
    glo = ghi;
    hi *= 2;
    ghi = g(hi);
  }
  int kept = 0;  // which end stayed put last time: +1 lo, -1 hi
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi && glo > 0 && ghi <= 0; ++it) {
    const double mid = (lo * ghi - hi * glo) / (ghi - glo);
    const double gm = g(mid);
    if (gm == 0) return mid;
    if (gm > 0) {
      lo = mid;
      glo = gm;
      if (kept == -1) ghi *= 0.5;
      kept = -1;
    } else {
      hi = mid;
      ghi = gm;
      if (kept == +1) glo *= 0.5;
      kept = +1;
    }
  }
  return hi;
}

namespace {

constexpr double kMinValidRadius_m = 6.0e6;  // below: the position is not yet near the Earth

struct Geometry {
  bool have_position;
  EnuFrame frame;  // once per linearisation: every satellite's azimuth and elevation use it
  SaastamoinenZenith zenith;  // and the troposphere's zenith delays (and height rate) at it
};

// The pointing and atmosphere of line of sight los from the receiver at frame (below the
// mask only the pointing: the satellite is rejected there).
Pointing point(const Candidate &c, const Eigen::Vector3d &x, const Geometry &geometry,
               const Eigen::Vector3d &los, const ObsEpoch &epoch, const NavContext &nav,
               const SppConfig &cfg) {
  const EnuFrame &frame = geometry.frame;
  Pointing p{true, x, 0, M_PI / 2, 0, 0};
  const LookAngles look = look_angles(frame, los);
  p.az_rad = look.az_rad;
  p.el_rad = look.el_rad;
  p.sin_el = look.sin_el;
  if (!(p.el_rad >= cfg.elevation_mask_rad)) return p;
  if (cfg.iono == IonoModel::Klobuchar) {
    if (c.sys_slot == 1 && nav.bds_iono.valid) {
      const GpsTime bdt = epoch.time + kBdtMinusGpst_s;
      const double r = kFreqBdsB1I_hz / c.freq_hz;
      p.iono_m = klobuchar_bds_m(nav.bds_iono, frame.geo, look, bdt.tow_s) * r * r;
    } else {
      const double r = kFreqGpsL1_hz / c.freq_hz;
      p.iono_m = klobuchar_gps_m(nav.gps_iono, frame.geo, look, epoch.time.tow_s) * r * r;
    }
  }
  if (cfg.tropo == TropoModel::Saastamoinen) {
    p.tropo_m = saastamoinen_slant_m(geometry.zenith, p.sin_el);
    if (p.tropo_m != 0) {
      p.up = frame.rotation.row(2).transpose();
      p.tropo_per_up_m = geometry.zenith.per_up_m / p.sin_el;
    }
  }
  return p;
}

// Every linearisation writes the per-satellite report (Solution::sats); counted, so that the
// report of the chosen fit is redone only when a later trial has overwritten it.
thread_local uint64_t linearisation_count = 0;

}  // namespace

thread_local bool always_relinearise = false;

namespace {

// One linearisation at x: residuals, line-of-sight vectors and variances of every candidate
// that passes the elevation mask (the mask needs a position, so the first iterations from the
// Earth's centre use every candidate, as any cold-start solver must).
void linearise(const std::vector<Candidate> &cands, const std::vector<bool> &excluded,
               const Eigen::Vector3d &x, const double clock_m[2], const ObsEpoch &epoch,
               const NavContext &nav, const SppConfig &cfg, const MetSample *met, Solution &sol,
               std::vector<Row> &rows) {
  ++linearisation_count;
  rows.clear();
  rows.reserve(cands.size());
  Geometry g{x.norm() > kMinValidRadius_m, {}, {}};
  bool have_frame = false;
  for (size_t k = 0; k < cands.size(); ++k) {
    if (excluded[k]) continue;
    const Candidate &c = cands[k];
    SatUse &u = sol.sats[c.use_index];
    // Sagnac: the satellite position is rotated into the ECEF frame of reception time.
    double range = (c.sat_pos_m - x).norm();
    Eigen::Vector3d s = rotate_earth(c.sat_pos_m, range / kSpeedOfLight_mps);
    range = (s - x).norm();
    const Eigen::Vector3d los = (s - x) / range;
    // The flight time tau = |sat - x| / c turns the satellite by we tau: d(range)/dx is
    // -los (1 + los . ds/dtau / c), ds/dtau = we (s_y, -s_x, 0): 6.5e-6 m per metre.
    const double sagnac_rate =
        kEarthRotation_radps * (los.x() * s.y() - los.y() * s.x()) / kSpeedOfLight_mps;
    Eigen::Vector3d grad = -(1.0 + sagnac_rate) * los;
    // A finite state can still give a range that overflows: no geometry, no row.
    if (!std::isfinite(range) || !los.allFinite()) {
      u.reject = "satellite geometry not finite";
      continue;
    }
    double az = 0, el = M_PI / 2, sin_el = 1;
    double iono = 0, tropo = 0;
    if (g.have_position) {
      Pointing &p = c.pointing;
      if (!(p.set && (x - p.at_m).squaredNorm() < kPointingReuse_m * kPointingReuse_m)) {
        if (!have_frame) {
          g.frame = enu_frame(x);
          if (cfg.tropo == TropoModel::Saastamoinen) {
            g.zenith = met ? saastamoinen_zenith(
                                 g.frame.geo, met->pressure_pa, met->temperature_k,
                                 std::isfinite(met->humidity_pct) ? met->humidity_pct / 100.0 : 0.7)
                           : saastamoinen_zenith(g.frame.geo);
          }
        }
        have_frame = true;
        p = point(c, x, g, los, epoch, nav, cfg);
      }
      az = p.az_rad;
      el = p.el_rad;
      u.azimuth_rad = az;
      u.elevation_rad = el;
      u.sin_elevation = p.sin_el;
      if (!(el >= cfg.elevation_mask_rad)) {  // written so that a NaN elevation is masked too
        u.reject = "below elevation mask";
        continue;
      }
      iono = p.iono_m;
      tropo = p.tropo_m + p.tropo_per_up_m * p.up.dot(x - p.at_m);
      grad += p.tropo_per_up_m * p.up;
      sin_el = p.sin_el;
    }
    u.iono_m = iono;
    u.tropo_m = tropo;
    u.sat_position_m = s;
    u.sat_clock_m = c.sat_clock_m;
    u.reject = "";
    const double predicted = range + clock_m[c.sys_slot] - c.sat_clock_m + iono + tropo;
    const double v = c.pseudorange_m - predicted;
    const double noise = cfg.sigma_a_m * cfg.sigma_a_m + cfg.sigma_b_m * cfg.sigma_b_m / sin_el;
    const double iono_sigma_m = cfg.iono_error_ratio * iono;
    const double tropo_sigma_m = cfg.tropo_error_zenith_m / (sin_el + 0.1);
    const double var = noise + cfg.sigma_bias_m * cfg.sigma_bias_m + c.sat_var_m2 +
                       iono_sigma_m * iono_sigma_m + tropo_sigma_m * tropo_sigma_m;
    // One row that is not finite would poison the whole solve: it is this satellite's
    // problem (an overflowing model, a zero elevation), so only this satellite is dropped.
    if (!std::isfinite(v) || !std::isfinite(var) || !(var > 0) || !(noise > 0)) {
      u.reject = "range model not finite";
      continue;
    }
    rows.push_back({k, los, v, var, noise, grad, range});
  }
}

// What a fit adds to the satellite rows: clock pseudo-observations and a height row.
struct ModeSpec {
  SolutionMode mode = SolutionMode::Full;
  bool clock = false;
  bool height = false;
};

ModeSpec spec_of(SolutionMode m) {
  ModeSpec s;
  s.mode = m;
  s.clock = m == SolutionMode::Clock || m == SolutionMode::ClockBaro;
  s.height = m == SolutionMode::Baro || m == SolutionMode::ClockBaro;
  return s;
}

struct Fit {
  bool ok = false;
  bool converged = false;
  ModeSpec spec;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double clock_m[2] = {0, 0};
  bool sys_used[2] = {false, false};
  std::vector<Row> rows;  // satellite rows only
  // Of [x y z clocks...] (at most 5 unknowns: on the stack). Empty until a step succeeded.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 5, 5> cov;
  int col_of_sys[2] = {-1, -1};  // the clock column of each system in cov
  int n_unknowns = 0;
  int n_aid_rows = 0;
  int iterations = 0;
  double chi2 = 0;
  uint64_t final_linearisation = 0;  // linearisation_count after the converged fit's last one
  int dof() const { return static_cast<int>(rows.size()) + n_aid_rows - n_unknowns; }
};

}  // namespace

// Height and its gradient (ECEF, metres per metre) under the chosen constraint form.
void height_and_gradient(const Eigen::Vector3d &x, HeightForm form, double &h,
                         Eigen::Vector3d &grad) {
  if (form == HeightForm::Geodetic) {
    // The gradient of geodetic height is the ellipsoid normal: the local up vector.
    const EnuFrame f = enu_frame(x);
    h = f.geo.height_m;
    grad = f.rotation.row(2).transpose();
    return;
  }
  h = paper_ellipsoid_height_m(x);
  const double ah = wgs84_semi_major_m() + h, bh = wgs84_semi_minor_m() + h;
  const double rho2 = x.x() * x.x() + x.y() * x.y();
  const double den = rho2 / (ah * ah * ah) + x.z() * x.z() / (bh * bh * bh);  // eq. 10
  grad << x.x() / (ah * ah) / den, x.y() / (ah * ah) / den, x.z() / (bh * bh) / den;
}

namespace {

// The aiding pseudo-observations of a mode at (x, clock): one row per predicted system
// clock and one for the height, each with its residual and weight. Columns as in iterate().
struct AidRow {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();  // coefficients of x, y, z
  int clock_col = -1;                             // coefficient 1 in this column, if any
  double v = 0, w = 0;
};

// At most a clock per system and the height: on the stack (an iteration builds them each step).
struct AidRows {
  AidRow row[3];
  int n = 0;
  void push_back(const AidRow &r) { row[n++] = r; }
  const AidRow *begin() const { return row; }
  const AidRow *end() const { return row + n; }
};

AidRows aiding_rows(const ModeSpec &spec, const AidingInput *aid, const Fit &f,
                    const int col_of_sys[2], const SppConfig &cfg) {
  AidRows rows;
  if (spec.clock)
    for (int s = 0; s < 2; ++s) {
      if (!f.sys_used[s]) continue;
      AidRow r;
      r.clock_col = col_of_sys[s];
      r.v = aid->clock_m[s] - f.clock_m[s];
      r.w = 1.0 / (aid->clock_sigma_m * aid->clock_sigma_m);
      rows.push_back(r);
    }
  if (spec.height) {
    AidRow r;
    double h;
    height_and_gradient(f.x, cfg.height_form, h, r.pos);
    r.v = aid->height_m - h;
    r.w = 1.0 / (aid->height_sigma_m * aid->height_sigma_m);
    rows.push_back(r);
  }
  return rows;
}

// The normal matrix is singular for all practical purposes when its pivots span more than
// 1e18 (a lower bound of its condition number: spd_solve); Eigen's 1-norm estimate (rcond)
// cost ten times as much for the same verdict here. The normal equations have at most 5
// unknowns (position and a clock per system): their matrices live on the stack.
using Normal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 5, 5>;
using Step = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 5, 1>;
constexpr double kMinPivotRatio = 1e-18;

// The normal equations at their compile-time size.
bool chol_small(const Normal &A, const Step *b, Step *x, Normal *inverse,
                double min_pivot_ratio) {
  switch (A.rows()) {
    case 3:
      return spd_solve<3>(A, min_pivot_ratio, b, x, inverse);
    case 4:
      return spd_solve<4>(A, min_pivot_ratio, b, x, inverse);
    case 5:
      return spd_solve<5>(A, min_pivot_ratio, b, x, inverse);
    default:
      return false;
  }
}

// h . v for a satellite row's coefficients h = [-los, 1 in its clock column] (-1: none).
double row_dot(const Eigen::Vector3d &los, int clock_col, const Step &v) {
  return -los.dot(v.head<3>()) + (clock_col >= 0 ? v(clock_col) : 0.0);
}

// DOPs of n_rows lines of sight (los_enu(i), system slot_of(i)) from the unweighted normal
// matrix G'G, x y z in ENU first, then a clock per system present unless the clock is known;
// the height constraint adds the unit up row. Singular as FullPivLU would call it (pivots
// spanning more than n x epsilon): NaN DOPs. One body for the fit's rows and for callers'
// vectors, so that neither copies the other's.
template <class Los, class Slot>
Dops dops_of_rows(size_t n_rows, const Los &los_enu, const Slot &slot_of, bool clock_known,
                  bool height_row) {
  bool used[2] = {false, false};
  for (size_t i = 0; i < n_rows; ++i) used[slot_of(i)] = true;
  int col_of_sys[2] = {-1, -1};
  int n = 3;
  if (!clock_known)
    for (int s = 0; s < 2; ++s)
      if (used[s]) col_of_sys[s] = n++;
  if (static_cast<int>(n_rows) + (height_row ? 1 : 0) < n) return Dops{};
  Normal N = Normal::Zero(n, n);
  for (size_t i = 0; i < n_rows; ++i) {
    const Eigen::Vector3d los = los_enu(i);
    double g[5] = {-los.x(), -los.y(), -los.z(), 0, 0};
    if (col_of_sys[slot_of(i)] >= 0) g[col_of_sys[slot_of(i)]] = 1.0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) N(r, c) += g[r] * g[c];
  }
  if (height_row) N(2, 2) += 1.0;
  N.triangularView<Eigen::StrictlyUpper>() = N.transpose();
  Normal Q;
  Dops d;
  if (!chol_small(N, nullptr, nullptr, &Q, n * std::numeric_limits<double>::epsilon())) return d;
  d.hdop = std::sqrt(Q(0, 0) + Q(1, 1));
  d.vdop = std::sqrt(Q(2, 2));
  d.pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
  d.tdop = n > 3 ? std::sqrt(Q(3, 3)) : 0.0;
  d.gdop = std::sqrt(Q.trace());
  return d;
}

// Whether a linearisation at x would reuse the pointing of every candidate it looks at: then
// it would change nothing but the ranges, and the rows can be carried there instead.
bool pointing_holds(const std::vector<Candidate> &cands, const std::vector<bool> &excluded,
                    const Eigen::Vector3d &x) {
  if (!(x.norm() > kMinValidRadius_m)) return false;
  for (size_t k = 0; k < cands.size(); ++k) {
    if (excluded[k]) continue;
    const Pointing &p = cands[k].pointing;
    if (!(p.set && (x - p.at_m).squaredNorm() < kPointingReuse_m * kPointingReuse_m)) return false;
  }
  return true;
}

// The rows (and the report's troposphere; its satellite positions keep the Earth's turn of the
// first flight time, within 7e-6 m a metre) after the step dx, to first order: residuals by
// the model's gradient, lines of sight by their turn -(I - los los') dx / range (which weak
// geometries amplify: a 2-satellite fix's DOPs would show 5e-8 rad). Within the pointing's
// metre, what a new linearisation would compute differs from this by second-order terms,
// |dx|^2 / (2 x range) < 2.5e-8 m and (|dx| / range)^2: the step that follows is the same, and
// the solver skips its most expensive part (ranges with the Earth's turn, the variance model)
// on every iteration but the first of an epoch seeded from its last fix.
void carry(std::vector<Row> &rows, const std::vector<Candidate> &cands, const int col_of_sys[2],
           const Step &dx, Solution &sol) {
  const Eigen::Vector3d d = dx.head<3>();
  for (Row &r : rows) {
    const Candidate &c = cands[r.cand];
    const int col = col_of_sys[c.sys_slot];
    r.residual_m -= r.grad.dot(d) + (col >= 0 ? dx(col) : 0.0);
    const double along = r.los.dot(d);
    const Eigen::Vector3d turn = -(d - along * r.los) / r.range_m;
    r.los += turn;
    r.grad -= turn;
    r.range_m -= along;
    const Pointing &p = c.pointing;
    sol.sats[c.use_index].tropo_m += p.tropo_per_up_m * p.up.dot(d);
  }
}

// Iterated weighted least squares. Columns: x, y, z, then one clock per system present
// among the satellite rows. Aided modes add pseudo-observations: the predicted clock of each
// used system, and the barometric height, each weighted by its predicted uncertainty, so
// the same normal equations serve every mode and the covariance carries the aiding errors.
Fit iterate(const std::vector<Candidate> &cands, const std::vector<bool> &excluded,
            Eigen::Vector3d x0, const double clock0[2], const ModeSpec &spec,
            const AidingInput *aid, const ObsEpoch &epoch, const NavContext &nav,
            const SppConfig &cfg, const MetSample *met, Solution &sol) {
  Fit f;
  f.spec = spec;
  f.x = x0;
  f.clock_m[0] = clock0[0];
  f.clock_m[1] = clock0[1];
  if ((spec.clock || spec.height) && (!aid || x0.norm() < kMinValidRadius_m)) return f;
  // The covariance is the last good step's: its normal matrix is kept and inverted once,
  // when the fit is returned.
  Normal good_N;
  bool good = false;
  const auto finish = [&] {
    if (good && !chol_small(good_N, nullptr, nullptr, &f.cov, kMinPivotRatio)) f.cov.resize(0, 0);
  };
  bool carried = false;  // f.rows already describe f.x: carried along the last step
  for (int it = 0; it < cfg.max_iterations; ++it) {
    f.iterations = it + 1;
    if (!carried) linearise(cands, excluded, f.x, f.clock_m, epoch, nav, cfg, met, sol, f.rows);
    carried = false;
    f.sys_used[0] = f.sys_used[1] = false;
    for (const Row &r : f.rows) f.sys_used[cands[r.cand].sys_slot] = true;
    int col_of_sys[2] = {-1, -1};
    int n = 3;
    for (int s = 0; s < 2; ++s)
      if (f.sys_used[s]) col_of_sys[s] = n++;
    f.n_unknowns = n;
    f.n_aid_rows = 0;
    if (spec.clock)
      for (int s = 0; s < 2; ++s) {
        if (!f.sys_used[s]) continue;
        if (!std::isfinite(aid->clock_m[s])) {  // no prediction for this system
          finish();
          return f;
        }
        ++f.n_aid_rows;
      }
    if (spec.height) ++f.n_aid_rows;
    const int ms = static_cast<int>(f.rows.size());
    const int m = ms + f.n_aid_rows;
    if (ms == 0 || m < n) {
      finish();
      return f;
    }
    // The normal equations straight from the rows: a row has at most four non-zero
    // coefficients (the line of sight and its system's clock), so N and H'Wv are summed
    // without ever forming H (whose product cost more than the whole rest of the step).
    Normal N = Normal::Zero(n, n);
    Step b = Step::Zero(n);
    double chi2 = 0;
    // A row is (pos, 1 in its clock column): the position block and the clock's row of the
    // lower triangle by fixed loops (the sums, term by term in row order, of h h' w).
    const auto add_row = [&](const Eigen::Vector3d &pos, int clock_col, double v, double w) {
      for (int r = 0; r < 3; ++r) {
        const double wh = w * pos[r];
        b(r) += wh * v;
        for (int c = 0; c <= r; ++c) N(r, c) += wh * pos[c];
      }
      if (clock_col >= 0) {
        b(clock_col) += w * v;
        for (int c = 0; c < 3; ++c) N(clock_col, c) += w * pos[c];
        N(clock_col, clock_col) += w;
      }
      chi2 += v * v * w;
    };
    for (int i = 0; i < ms; ++i) {
      const Row &r = f.rows[i];
      add_row(-r.los, col_of_sys[cands[r.cand].sys_slot], r.residual_m, 1.0 / r.var_m2);
    }
    for (const AidRow &a : aiding_rows(spec, aid, f, col_of_sys, cfg))
      add_row(a.pos, a.clock_col, a.v, a.w);
    // Only the lower triangle is read; the factorisation mirrors it.
    N.triangularView<Eigen::StrictlyUpper>() = N.transpose();
    Step dx;
    if (!chol_small(N, &b, &dx, nullptr, kMinPivotRatio)) {
      finish();
      return f;
    }
    f.x += dx.head<3>();
    for (int s = 0; s < 2; ++s)
      if (col_of_sys[s] >= 0) f.clock_m[s] += dx(col_of_sys[s]);
    // A system without rows inherits the other's clock, so a later iteration that sees it
    // again (after the mask changes) starts close.
    if (!f.sys_used[0]) f.clock_m[0] = f.clock_m[1];
    if (!f.sys_used[1]) f.clock_m[1] = f.clock_m[0];
    f.chi2 = chi2;
    f.ok = true;
    good = true;
    good_N = N;
    f.col_of_sys[0] = col_of_sys[0];
    f.col_of_sys[1] = col_of_sys[1];
    if (dx.norm() < cfg.convergence_m) {
      // The residuals above were taken before this (negligible) step; the residual test and
      // the report must describe the solution itself. The step's effect on them is the
      // linear one, -h.dx, to within |dx|^2 / range (1e-15 m): evaluating the range model
      // again there (a third of the solver's work) would give the same numbers. The rows'
      // geometry (pointing, mask, weights) stays as it is, as a new linearisation within a
      // metre (kPointingReuse_m) would have kept it.
      for (Row &r : f.rows) r.residual_m -= row_dot(r.los, col_of_sys[cands[r.cand].sys_slot], dx);
      f.chi2 = 0;
      for (const Row &r : f.rows) f.chi2 += r.residual_m * r.residual_m / r.var_m2;
      for (const AidRow &a : aiding_rows(spec, aid, f, col_of_sys, cfg)) f.chi2 += a.v * a.v * a.w;
      f.converged = true;
      f.final_linearisation = linearisation_count;
      finish();
      return f;
    }
    if (!always_relinearise && pointing_holds(cands, excluded, f.x)) {
      carry(f.rows, cands, col_of_sys, dx, sol);
      carried = true;
    }
  }
  finish();
  return f;
}

// R: ECEF to ENU at the fix.
Dops compute_dops(const Fit &f, const std::vector<Candidate> &cands, const Eigen::Matrix3d &R) {
  return dops_of_rows(
      f.rows.size(), [&](size_t i) { return R * f.rows[i].los; },
      [&](size_t i) { return cands[f.rows[i].cand].sys_slot; }, f.spec.clock, f.spec.height);
}

}  // namespace

// Inverse of the standard normal upper tail: P(Z > k) = p (cached: one risk per run).
double normal_upper_quantile(double p) {
  thread_local double cached_p = kNaN, cached_k = kNaN;
  if (p == cached_p) return cached_k;
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(mid / std::sqrt(2.0)) > p)
      lo = mid;
    else
      hi = mid;
  }
  cached_p = p;
  return cached_k = 0.5 * (lo + hi);
}

namespace {

// Everything one mode's attempt produces, so modes can be compared before one is chosen.
struct Attempt {
  Fit fit;
  std::vector<bool> excluded;
  uint32_t flags = 0;
  size_t excluded_cand = SIZE_MAX;
  bool usable() const { return fit.ok && fit.converged && !(flags & kFlagResidualFailed); }
  double position_sigma_m() const {
    return fit.ok ? std::sqrt(fit.cov.topLeftCorner<3, 3>().trace()) : kNaN;
  }
};

// One mode with the residual test and single-fault exclusion (RAIM FDE).
Attempt attempt_mode(const std::vector<Candidate> &cands, SolutionMode mode,
                     const Eigen::Vector3d &x0, const AidingInput *aid, const ObsEpoch &epoch,
                     const NavContext &nav, const SppConfig &cfg, const MetSample *met,
                     Solution &sol) {
  Attempt a;
  a.excluded.assign(cands.size(), false);
  const double clock0[2] = {aid && std::isfinite(aid->clock_m[0]) ? aid->clock_m[0] : 0.0,
                            aid && std::isfinite(aid->clock_m[1]) ? aid->clock_m[1] : 0.0};
  const ModeSpec spec = spec_of(mode);
  a.fit = iterate(cands, a.excluded, x0, clock0, spec, aid, epoch, nav, cfg, met, sol);
  if (!a.fit.ok) {
    a.flags |= kFlagTooFewSats;
    return a;
  }
  if (!a.fit.converged) a.flags |= kFlagNotConverged;
  auto passes = [&](const Fit &f) {
    return f.dof() <= 0 || f.chi2 <= chi2_quantile_upper(f.dof(), cfg.chi2_alpha);
  };
  if (a.fit.converged && !passes(a.fit)) {
    bool recovered = false;
    if (cfg.raim_fde && a.fit.dof() >= 2) {
      // Single-fault exclusion: the satellite whose removal passes with the smallest chi2.
      Fit best;
      size_t best_k = SIZE_MAX;
      for (const Row &r : a.fit.rows) {
        std::vector<bool> ex = a.excluded;
        ex[r.cand] = true;
        Fit trial =
            iterate(cands, ex, a.fit.x, a.fit.clock_m, spec, aid, epoch, nav, cfg, met, sol);
        if (trial.converged && passes(trial) && (best_k == SIZE_MAX || trial.chi2 < best.chi2)) {
          best = trial;
          best_k = r.cand;
        }
      }
      if (best_k != SIZE_MAX) {
        a.excluded[best_k] = true;
        a.fit = best;
        a.excluded_cand = best_k;
        a.flags |= kFlagSatExcluded;
        recovered = true;
      }
    }
    if (!recovered) a.flags |= kFlagResidualFailed;
  }
  if (a.fit.dof() <= 0) a.flags |= kFlagNoRaim;
  return a;
}

// Exactly determined aided fixes (two ranges + height + clock; three ranges + clock) have a
// second solution. Where it is depends on the satellites: the mirror image of the fix in
// the plane through both satellites and the Earth's centre (two ranges, a near-spherical
// height surface), or in the plane of the three satellites. Start the iteration there and
// see where it lands; then keep whichever solution agrees with where the receiver can be.
void check_mirror(Attempt &a, const std::vector<Candidate> &cands, const AidingInput *aid,
                  const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
                  const MetSample *met, Solution &sol) {
  const Fit &f = a.fit;
  if (f.dof() != 0 || !f.spec.clock) return;
  Eigen::Vector3d seed;
  if (f.rows.size() == 2 && f.spec.height) {
    const Eigen::Vector3d n =
        cands[f.rows[0].cand].sat_pos_m.cross(cands[f.rows[1].cand].sat_pos_m).normalized();
    seed = f.x - 2.0 * f.x.dot(n) * n;
  } else if (f.rows.size() == 3 && !f.spec.height) {
    const Eigen::Vector3d s1 = cands[f.rows[0].cand].sat_pos_m;
    const Eigen::Vector3d n = (cands[f.rows[1].cand].sat_pos_m - s1)
                                  .cross(cands[f.rows[2].cand].sat_pos_m - s1)
                                  .normalized();
    seed = f.x - 2.0 * (f.x - s1).dot(n) * n;
  } else {
    return;
  }
  if (seed.norm() < kMinValidRadius_m) return;
  Fit other = iterate(cands, a.excluded, seed, f.clock_m, f.spec, aid, epoch, nav, cfg, met, sol);
  // Where the mirror puts a satellite below the mask the pair cannot be seen there: the
  // iteration then has too few rows and fails, which rules the mirror out.
  if (!other.converged || other.rows.size() != f.rows.size() || (other.x - f.x).norm() < 1.0)
    return;
  sol.mirror_m = other.x;
  if (aid && aid->have_prior && std::isfinite(aid->prior_radius_m)) {
    const double d_this = (f.x - aid->prior_m).norm();
    const double d_other = (other.x - aid->prior_m).norm();
    const bool this_ok = d_this <= aid->prior_radius_m;
    const bool other_ok = d_other <= aid->prior_radius_m;
    if (other_ok && !this_ok) {
      sol.mirror_m = f.x;
      a.fit = other;  // the iteration had converged to the wrong one
      return;
    }
    if (!other_ok) return;  // the mirror is out of reach: no ambiguity
  }
  a.flags |= kFlagMirrorPossible;
}

bool mode_allowed(SolutionMode m, const SppConfig &cfg, const AidingInput *aid) {
  if (cfg.mode != ModePolicy::Auto && static_cast<int>(cfg.mode) != static_cast<int>(m))
    return false;
  const ModeSpec s = spec_of(m);
  if (s.clock && !(aid && aid->clock_available)) return false;
  if (s.height && !(aid && aid->height_available)) return false;
  return true;
}

}  // namespace

Dops geometry_dops(const std::vector<Eigen::Vector3d> &los_enu, const std::vector<int> &slot,
                   bool clock_known, bool height_row) {
  return dops_of_rows(
      los_enu.size(), [&](size_t i) { return los_enu[i]; }, [&](size_t i) { return slot[i]; },
      clock_known, height_row);
}

double chi2_quantile_search(int dof, double alpha);

double chi2_quantile_upper(int dof, double alpha) {
  if (dof <= 0 || alpha <= 0 || alpha >= 1) return kNaN;
  // Called for every fit and exclusion trial with the same alpha: cache per thread.
  thread_local double cached_alpha = kNaN;
  thread_local std::vector<double> cache;
  if (alpha != cached_alpha) {
    cached_alpha = alpha;
    cache.clear();
  }
  if (static_cast<size_t>(dof) < cache.size() && std::isfinite(cache[dof])) return cache[dof];
  if (static_cast<size_t>(dof) < 256) {
    cache.resize(std::max(cache.size(), static_cast<size_t>(dof) + 1), kNaN);
    return cache[dof] = chi2_quantile_search(dof, alpha);
  }
  return chi2_quantile_search(dof, alpha);
}

double chi2_quantile_search(int dof, double alpha) {
  // Bisection on Q(dof/2, x/2) = alpha; Q decreases monotonically in x.
  double lo = 0, hi = dof + 20.0 * std::sqrt(2.0 * dof) + 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (gamma_q(0.5 * dof, 0.5 * mid) > alpha)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

// The satellites of an epoch that have a selected signal, a plausible pseudorange and an
// evaluable ephemeris; every satellite of a selected system gets its entry in sol.sats.
void candidates(const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg, Solution &sol,
                std::vector<Candidate> &cands) {
  cands.clear();
  sol.sats.reserve(sol.sats.size() + epoch.sats.size());
  for (const SatObs &so : epoch.sats) {
    const int slot = system_slot(so.sat.sys, cfg);
    if (slot < 0) continue;  // system not selected: not part of this solution at all
    SatUse u;
    u.sat = so.sat;
    const char *code = select_code(so, cfg, u.pseudorange_m);
    // Codes are at most three characters (select_code returns the list's own strings).
    for (size_t i = 0; code && i < 3 && code[i]; ++i) u.code[i] = code[i];
    const size_t idx = sol.sats.size();
    if (!code) {
      u.reject = "no selected signal";
      sol.sats.push_back(u);
      continue;
    }
    if (u.pseudorange_m < 1.0e7 || u.pseudorange_m > 6.0e7) {
      u.reject = "pseudorange out of range";
      sol.sats.push_back(u);
      continue;
    }
    const StoredEphemeris *eph = nav.ephemerides.select(so.sat, epoch.time);
    if (!eph) {
      u.reject = "no ephemeris";
      sol.sats.push_back(u);
      continue;
    }
    // Transmission time: receiver time minus flight time, then the satellite clock. Satellite
    // clocks are kept within a millisecond of system time; a record whose polynomial gives
    // seconds (or overflows) describes no satellite.
    GpsTime t_tx = epoch.time - u.pseudorange_m / kSpeedOfLight_mps;
    KeplerRoot root;  // the orbit below starts Kepler's equation from it (1 ms and 1e-7 rad on)
    const double dts_s = sat_clock_s(*eph, t_tx, &root);
    if (!(std::fabs(dts_s) < 1.0)) {
      // NaN: the orbit's relativistic term already failed; else the polynomial itself.
      u.reject = std::isnan(dts_s) ? "ephemeris not evaluable" : "satellite clock not plausible";
      sol.sats.push_back(u);
      continue;
    }
    t_tx = t_tx - dts_s;
    SatState st;
    if (!sat_state(*eph, t_tx, st, &root)) {
      u.reject = "ephemeris not evaluable";
      sol.sats.push_back(u);
      continue;
    }
    if (!(st.variance_m2 <= cfg.max_sat_sigma_m * cfg.max_sat_sigma_m)) {
      u.reject = "broadcast accuracy too low (URA)";
      sol.sats.push_back(u);
      continue;
    }
    const double f = code_frequency_hz(so.sat.sys, code);
    if (f <= 0) {
      u.reject = "signal frequency unknown";
      sol.sats.push_back(u);
      continue;
    }
    u.sat_tx_position_m = st.position_m;
    u.sat_tx_velocity_mps = st.velocity_mps;
    u.sat_clock_drift_sps = st.clock_drift_sps;
    sol.sats.push_back(u);
    cands.push_back({idx, slot, u.pseudorange_m, f, st.position_m,
                     kSpeedOfLight_mps * (st.clock_s - group_delay_s(*eph, code)), st.variance_m2,
                     Pointing{}});
  }
}

}  // namespace

std::vector<RangeRow> range_rows(const ObsEpoch &epoch, const NavContext &nav,
                                 const SppConfig &cfg, const Eigen::Vector3d &x,
                                 const MetSample *met, Solution &sol) {
  sol.sats.clear();
  std::vector<Candidate> cands;
  candidates(epoch, nav, cfg, sol, cands);
  const double no_clock[2] = {0, 0};
  std::vector<RangeRow> out;
  std::vector<Row> rows;
  linearise(cands, std::vector<bool>(cands.size(), false), x, no_clock, epoch, nav, cfg, met, sol,
            rows);
  for (const Row &r : rows) {
    const Candidate &c = cands[r.cand];
    RangeRow o;
    o.use_index = c.use_index;
    o.slot = c.sys_slot;
    o.freq_hz = c.freq_hz;
    o.los = r.los;
    o.pseudorange_m = c.pseudorange_m;
    o.model_m = c.pseudorange_m - r.residual_m;
    o.noise_var_m2 = r.noise_var_m2;
    o.bias_var_m2 = r.var_m2 - r.noise_var_m2;
    out.push_back(o);
  }
  return out;
}

Solution solve_spp(const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
                   const Eigen::Vector3d &seed, const MetSample *met, const AidingInput *aid) {
  Solution sol;
  solve_spp_into(epoch, nav, cfg, seed, met, aid, sol);
  return sol;
}

void solve_spp_into(const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
                    const Eigen::Vector3d &seed, const MetSample *met, const AidingInput *aid,
                    Solution &sol) {
  std::vector<SatUse> sats = std::move(sol.sats);
  sats.clear();
  sol = Solution{};
  sol.sats = std::move(sats);
  sol.time = epoch.time;
  // The candidate lists live as long as the thread: a solve allocates nothing for them once
  // it has seen its largest epoch (solve_spp does not recurse).
  thread_local std::vector<Candidate> cands, aided;
  candidates(epoch, nav, cfg, sol, cands);

  Eigen::Vector3d x0 = seed.norm() > kMinValidRadius_m ? seed : Eigen::Vector3d::Zero();

  // FULL first: when it is good it is the answer, and the reference the aiding trusts.
  Attempt chosen;
  bool have = false, full_good = false;
  Dops full_dops;
  Eigen::Matrix3d full_R = Eigen::Matrix3d::Identity();
  if (mode_allowed(SolutionMode::Full, cfg, aid)) {
    chosen = attempt_mode(cands, SolutionMode::Full, x0, aid, epoch, nav, cfg, met, sol);
    have = chosen.fit.ok;
    if (chosen.usable()) {
      full_R = enu_frame(chosen.fit.x).rotation;
      full_dops = compute_dops(chosen.fit, cands, full_R);
      full_good = full_dops.pdop <= cfg.max_pdop && full_dops.gdop <= cfg.max_gdop;
    }
  }
  if (!full_good) {
    aided = cands;
    if (aid)
      for (Candidate &c : aided)
        for (const auto &b : aid->range_bias_m)
          if (b.first == sol.sats[c.use_index].sat) c.pseudorange_m -= b.second;
    for (SolutionMode m : {SolutionMode::ClockBaro, SolutionMode::Clock, SolutionMode::Baro}) {
      if (!mode_allowed(m, cfg, aid)) continue;
      Attempt a = attempt_mode(aided, m, x0, aid, epoch, nav, cfg, met, sol);
      if (!a.fit.ok) {
        if (!have) chosen = a;
        continue;
      }
      check_mirror(a, aided, aid, epoch, nav, cfg, met, sol);
      // Smallest formal position sigma wins; a usable fix always beats an unusable one.
      const bool better =
          !have || (a.usable() && !chosen.usable()) ||
          (a.usable() == chosen.usable() && a.position_sigma_m() < chosen.position_sigma_m());
      if (better) {
        chosen = a;
        have = true;
      }
    }
  }

  sol.flags |= chosen.flags;
  if (!chosen.fit.ok) return;
  const Fit &fit = chosen.fit;
  if (chosen.excluded_cand != SIZE_MAX)
    sol.sats[cands[chosen.excluded_cand].use_index].reject = "excluded by RAIM";
  // The per-satellite report must describe the chosen fit, not the last trial; linearise
  // leaves the excluded satellite's entry alone. (Pseudoranges do not enter the report, so the
  // aided candidates' last linearisation is the same report as the original ones' would be.)
  if (!(fit.converged && fit.final_linearisation == linearisation_count)) {
    std::vector<Row> rows;  // the report is what is wanted here, not the rows
    linearise(cands, chosen.excluded, fit.x, fit.clock_m, epoch, nav, cfg, met, sol, rows);
  }
  sol.position_m = fit.x;
  sol.clock_bias_m = fit.sys_used[0] ? fit.clock_m[0] : fit.clock_m[1];
  sol.isb_m = (fit.sys_used[0] && fit.sys_used[1]) ? fit.clock_m[1] - fit.clock_m[0] : 0.0;
  if (fit.n_unknowns > 3) sol.clock_sigma_m = std::sqrt(std::max(0.0, fit.cov(3, 3)));
  sol.n_sats = static_cast<int>(fit.rows.size());
  sol.chi2 = fit.chi2;
  sol.dof = fit.dof();
  sol.iterations = fit.iterations;
  sol.covariance_m2 = fit.cov.topLeftCorner<3, 3>();
  for (const Row &r : fit.rows) {
    SatUse &u = sol.sats[cands[r.cand].use_index];
    u.used = true;
    u.residual_m = r.residual_m;
    u.sigma_m = std::sqrt(r.var_m2);
  }
  // A good FULL fix is the answer as it was checked: its frame and DOPs are already known.
  const Eigen::Matrix3d R = full_good ? full_R : enu_frame(fit.x).rotation;
  sol.dop = full_good ? full_dops : compute_dops(fit, cands, R);
  if (fit.spec.clock) {
    sol.flags |= kFlagClockPredicted;
    sol.clock_age_s = aid->clock_age_s;
    if (aid->clock_stale) sol.flags |= kFlagClockStale;
  }
  if (fit.spec.height) {
    sol.flags |= kFlagBaroAided;
    sol.baro_age_s = aid->height_age_s;
    sol.baro_height_m = aid->height_m;
    if (aid->height_stale) sol.flags |= kFlagBaroStale;
  }
  if (!(sol.dop.pdop <= cfg.max_pdop)) sol.flags |= kFlagPdopHigh;
  if (!(sol.dop.vdop <= cfg.max_vdop)) sol.flags |= kFlagVdopHigh;
  // Protection levels from the position covariance (which carries the aiding variances):
  // vertical two-sided normal tail; horizontal from the error ellipse's major axis with the
  // Rayleigh tail exp(-k^2/2), conservative for any ellipse.
  const Eigen::Matrix3d Q = R * sol.covariance_m2 * R.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Q.topLeftCorner<2, 2>());
  const double sigma_major = std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  sol.vpl_m = normal_upper_quantile(cfg.integrity_risk / 2) * std::sqrt(std::max(0.0, Q(2, 2)));
  sol.hpl_m = std::sqrt(-2.0 * std::log(cfg.integrity_risk)) * sigma_major;
  // And the error an undetected single satellite fault can cause (Walter & Enge 1995): a bias
  // b on row i moves the fix by A_i b and the residual statistic by lambda = b^2 w_i S_ii
  // (A the weighted least-squares map, S = I - H A); the largest fault the test misses with
  // probability missed_detection has lambda_det, so the slope max_i |A_i| / sqrt(w_i S_ii)
  // times sqrt(lambda_det) bounds it. Without redundancy (dof 0) nothing can be detected:
  // NO_RAIM says so, and the levels are the fault-free ones.
  // With Q = N^-1 (the fit's covariance) and h_i the row's coefficients, A_i = Q h_i w_i and
  // S_ii = 1 - w_i h_i' Q h_i: no m x m or n x m matrix is needed.
  if (fit.dof() >= 1 && fit.cov.rows() == fit.n_unknowns && fit.n_unknowns >= 3) {
    const double lambda = detectable_lambda(
        fit.dof(), chi2_quantile_upper(fit.dof(), cfg.chi2_alpha), cfg.missed_detection);
    double h_slope = 0, v_slope = 0;
    for (const Row &r : fit.rows) {
      const int col = fit.col_of_sys[cands[r.cand].sys_slot];
      Step qh = -fit.cov.leftCols<3>() * r.los;
      if (col >= 0) qh += fit.cov.col(col);
      const double w = 1.0 / r.var_m2;
      const double hqh = row_dot(r.los, col, qh);
      const double d = w * (1.0 - w * hqh);  // w_i S_ii
      const Eigen::Vector3d dp = w * (R * qh.head<3>());
      if (!(d > 1e-12)) {  // a fault on this row is invisible to the test
        h_slope = v_slope = std::numeric_limits<double>::infinity();
        break;
      }
      h_slope = std::max(h_slope, std::hypot(dp.x(), dp.y()) / std::sqrt(d));
      v_slope = std::max(v_slope, std::fabs(dp.z()) / std::sqrt(d));
    }
    sol.hpl_m = std::max(sol.hpl_m, h_slope * std::sqrt(lambda));
    sol.vpl_m = std::max(sol.vpl_m, v_slope * std::sqrt(lambda));
  }
  if (!(sol.hpl_m <= cfg.hal_m) || !(sol.vpl_m <= cfg.val_m)) sol.flags |= kFlagPlAboveAlert;
  // FULL beyond max_gdop is no solution (as in RTKLIB, so availability compares like for
  // like). An aided fix is the last resort of a receiver that would otherwise have nothing:
  // it is always given, and its weak geometry is in its flags (PDOP_HIGH, not valid).
  const bool geometry_ok = fit.spec.mode != SolutionMode::Full || sol.dop.gdop <= cfg.max_gdop;
  const bool solved = fit.converged && geometry_ok && !(sol.flags & kFlagResidualFailed);
  sol.mode = solved ? fit.spec.mode : SolutionMode::None;
  const uint32_t distrust = kFlagPdopHigh | kFlagVdopHigh | kFlagClockStale | kFlagBaroStale |
                            kFlagResidualFailed | kFlagMirrorPossible | kFlagNotConverged |
                            kFlagPlAboveAlert;
  sol.valid = solved && !(sol.flags & distrust);
  sol.trusted = solved && !(sol.flags & (distrust & ~kFlagPlAboveAlert));
}

double paper_ellipsoid_height_m(const Eigen::Vector3d &x) {
  // Newton on f(h) = rho^2/(a+h)^2 + z^2/(b+h)^2 - 1, from the geodetic height (close).
  const double rho2 = x.x() * x.x() + x.y() * x.y(), z2 = x.z() * x.z();
  double h = geodetic_from_ecef(x).height_m;
  for (int i = 0; i < 20; ++i) {
    const double ah = wgs84_semi_major_m() + h, bh = wgs84_semi_minor_m() + h;
    const double f = rho2 / (ah * ah) + z2 / (bh * bh) - 1.0;
    const double df = -2.0 * rho2 / (ah * ah * ah) - 2.0 * z2 / (bh * bh * bh);
    const double step = f / df;
    h -= step;
    if (std::fabs(step) < 1e-9) break;
  }
  return h;
}

}  // namespace apvt
