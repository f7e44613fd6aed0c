// Broadcast orbit and clock evaluation and ephemeris selection.
//
// References:
//   [GPS] IS-GPS-200N, 20.3.3.3.3 (clock, relativity, TGD) and Table 20-IV (orbit).
//   [BDS] BDS-SIS-ICD-B1I-3.0 (2019), 5.2.4 D1 navigation message: clock correction
//         parameters, equipment group delay differential, AODE, ephemeris parameters and
//         the user algorithm incl. GEO (5.2.4.12); CGCS2000 constants with the latter.
#include "gnss/ephemeris.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>

namespace apvt {

namespace {

// The user-algorithm constants of both systems are in gnss/constants.hpp.
constexpr double kGpsF = -4.442807633e-10;      // s/m^1/2, [GPS] 20.3.3.3.3.1
// [BDS] clock correction parameters: F = -2 sqrt(mu) / c^2 with the CGCS2000 mu.
const double kBdsF = -2.0 * std::sqrt(kBdsMu_m3ps2) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
// [BDS] 5.2.4.12: GEO elements are fitted in a frame inclined by 5 deg to avoid the
// singularity of a near-zero inclination.
constexpr double kBdsGeoTilt_rad = -5.0 * M_PI / 180.0;

constexpr double kKeplerTol_rad = 1e-13;
constexpr int kKeplerMaxIter = 30;

/// Variance used when the record gives no usable accuracy: the URA of GPS index 15 ("no
/// accuracy prediction", > 6144 m), so that the solver's URA gate can tell it apart.
constexpr double kNoUraSigma_m = 6144.0;

/// The URA a receiver may rely on for a RINEX "SV accuracy" value: the upper bound of its
/// URA index bin (IS-GPS-200 20.3.3.3.1.3; BDS uses the same table), since the index is all
/// the satellite broadcast. Zero or negative values come from merged files that wrote index
/// 0 as 0.0 m: taken as index 0. Unknown or beyond the table: index 15, "no prediction".
const double kBinUpper_m[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                              96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};

double ura_sigma_m(double ura_m) {
  if (!std::isfinite(ura_m)) return kNoUraSigma_m;
  for (double b : kBinUpper_m)
    if (ura_m <= b) return b;
  return kNoUraSigma_m;
}

struct SysConst {
  double mu, omega_e, f;
};

SysConst constants(Sys s) {
  if (s == Sys::BDS) return {kBdsMu_m3ps2, kBdsEarthRotation_radps, kBdsF};
  return {kGpsMu_m3ps2, kEarthRotation_radps, kGpsF};
}

bool usable(const Ephemeris &eph) {
  return eph.sqrt_a_sqrtm > 0 && std::isfinite(eph.sqrt_a_sqrtm) && eph.e >= 0 && eph.e < 1;
}

/// Clock polynomial ([GPS] 20.3.3.3.3.1 eq. 1, [BDS] clock correction parameters) plus the
/// relativistic term F e sqrt(A) sin(E) (same sections), which the ICDs include in the
/// satellite clock correction: it is the periodic part of the relativistic effect of the
/// eccentric orbit, the constant part being absorbed in the 10.22999999543 MHz clock offset.
double clock_at(const Ephemeris &eph, const GpsTime &t, double sin_ecc, double f) {
  const double dt = t - eph.toc;
  return eph.af0_s + eph.af1_sps * dt + eph.af2_sps2 * dt * dt +
         f * eph.e * eph.sqrt_a_sqrtm * sin_ecc;
}

}  // namespace

namespace {

// sin and cos of x - d from s = sin x, c = cos x. Up to 0.05 rad by the series of d, sine
// to d^7 and cosine to d^8: the first terms left out are below 6e-18 (d^9 / 9!), under
// rounding; larger steps take sin d and cos d themselves. Each application adds about an ulp
// to s and c; the few a Kepler solve chains stay near 1e-16 (3e-9 m along a GPS orbit).
constexpr double kRotateSeries_rad = 0.05;
void sincos_less(double s, double c, double d, double &sin_out, double &cos_out) {
  double cd, sd;
  if (std::fabs(d) > kRotateSeries_rad) {
    cd = std::cos(d);
    sd = std::sin(d);
  } else {
    // Horner in d^2 with the factorials' reciprocals (multiplications: a division by a
    // constant stays a division, and these chain).
    constexpr double k2 = 1.0 / 2, k4 = 1.0 / 24, k6 = 1.0 / 720, k8 = 1.0 / 40320;
    constexpr double k3 = 1.0 / 6, k5 = 1.0 / 120, k7 = 1.0 / 5040;
    const double d2 = d * d;
    cd = 1.0 - d2 * (k2 - d2 * (k4 - d2 * (k6 - d2 * k8)));
    sd = d * (1.0 - d2 * (k3 - d2 * (k5 - d2 * k7)));
  }
  sin_out = s * cd - c * sd;
  cos_out = c * cd + s * sd;
}

// [GPS] Table 20-IV, "Kepler's equation of eccentric anomaly (may be solved by iteration)":
// Newton's method from E = M (or a nearby start) converges quadratically for the small
// eccentricities of navigation orbits (3-5 steps from M); the iteration cap only guards
// absurd input. Also gives sin E and cos E at the root. The sine and cosine follow each
// step by the rotation above (a navigation orbit's first step from M is at most e < 0.05),
// so a cold start evaluates them once, at M, and a start with them known not at all: from a
// root a millisecond away the first step is the last.
double solve_kepler(double mean_anomaly_rad, double e, const KeplerRoot &start, double &sin_e,
                    double &cos_e) {
  const bool known = std::isfinite(start.ecc_rad);
  double ecc = known ? start.ecc_rad : mean_anomaly_rad;
  double s = known ? start.sin_e : std::sin(ecc), c = known ? start.cos_e : std::cos(ecc), d = 0;
  for (int i = 0; i < kKeplerMaxIter; ++i) {
    d = (ecc - e * s - mean_anomaly_rad) / (1.0 - e * c);
    ecc -= d;
    // Newton's error after a step of d is at most e d^2 / (2 (1 - e)) (|f''| <= e,
    // f' >= 1 - e): once that is below the tolerance the next evaluation would only confirm it.
    if (std::fabs(d) < kKeplerTol_rad || e * d * d < (1.0 - e) * kKeplerTol_rad) break;
    sincos_less(s, c, d, s, c);
    d = 0;
  }
  sincos_less(s, c, d, sin_e, cos_e);
  return ecc;
}

}  // namespace

double kepler_eccentric_anomaly(double mean_anomaly_rad, double e, double guess_rad) {
  KeplerRoot start;
  if (std::isfinite(guess_rad)) start = {guess_rad, std::sin(guess_rad), std::cos(guess_rad)};
  double s, c;
  return solve_kepler(mean_anomaly_rad, e, start, s, c);
}

// Semi-major axis and corrected mean motion ([GPS] Table 20-IV); the perigee's and the
// reference inclination's sine and cosine.
OrbitTerms orbit_terms(const Ephemeris &eph) {
  OrbitTerms o;
  if (!usable(eph)) return o;
  o.a_m = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  o.n_radps = std::sqrt(constants(eph.sat.sys).mu / (o.a_m * o.a_m * o.a_m)) + eph.delta_n_radps;
  o.sqrt_1me2 = std::sqrt(1.0 - eph.e * eph.e);
  o.sin_omega = std::sin(eph.omega_rad);
  o.cos_omega = std::cos(eph.omega_rad);
  o.sin_i0 = std::sin(eph.i0_rad);
  o.cos_i0 = std::cos(eph.i0_rad);
  return o;
}

namespace {

// Velocity is analytic: the time derivative of every step of Table 20-IV (with the GEO
// rotation differentiated for BDS GEO). It costs a few multiplications, is exact for the
// model (no step-size trade-off) and is checked against a central finite difference in
// test_ephemeris.
bool sat_state_with(const Ephemeris &eph, const OrbitTerms &o, const GpsTime &t, SatState &out,
                    const KeplerRoot *start) {
  if (!usable(eph)) return false;
  const SysConst k = constants(eph.sat.sys);
  const bool geo = is_bds_geo(eph.sat);

  // Mean anomaly. tk is a GPST difference: for BDS both t and toe are GPST, so the 14 s BDT
  // offset cancels and tk equals the ICD's t - toe in BDT. Week crossovers are inherent in
  // GpsTime differences.
  const double a = o.a_m;
  const double n = o.n_radps;
  const double tk = t - eph.toe;
  const double m = eph.m0_rad + n * tk;
  double sin_e, cos_e;
  solve_kepler(m, eph.e, start ? *start : KeplerRoot{}, sin_e, cos_e);
  const double one_m_ecos = 1.0 - eph.e * cos_e;
  const double e_dot = n / one_m_ecos;

  // True anomaly and argument of latitude with second-harmonic corrections.
  // The true anomaly only through its sine and cosine, which follow from E without an arc
  // tangent; phi = nu + omega by the addition formula. One sine and cosine of phi then serve
  // the harmonics (double angle) and u = phi + du (addition with the small correction du).
  const double sq1me2 = o.sqrt_1me2;
  const double sin_nu = sq1me2 * sin_e / one_m_ecos, cos_nu = (cos_e - eph.e) / one_m_ecos;
  const double sin_w = o.sin_omega, cos_w = o.cos_omega;
  const double sp = sin_nu * cos_w + cos_nu * sin_w, cp = cos_nu * cos_w - sin_nu * sin_w;
  const double s2 = 2.0 * sp * cp, c2 = (cp - sp) * (cp + sp);
  const double du = eph.cus_rad * s2 + eph.cuc_rad * c2;
  const double dr = eph.crs_m * s2 + eph.crc_m * c2;
  const double di = eph.cis_rad * s2 + eph.cic_rad * c2;
  const double r = a * one_m_ecos + dr;
  // The inclination moves from i0 by the harmonic and its rate (1e-4 rad in 4 h at most).
  const double inc_change = di + eph.idot_radps * tk;

  const double phi_dot = sq1me2 * e_dot / one_m_ecos;  // d(nu)/dt
  const double u_dot = phi_dot * (1.0 + 2.0 * (eph.cus_rad * c2 - eph.cuc_rad * s2));
  const double r_dot =
      a * eph.e * sin_e * e_dot + 2.0 * phi_dot * (eph.crs_m * c2 - eph.crc_m * s2);
  const double inc_dot = eph.idot_radps + 2.0 * phi_dot * (eph.cis_rad * c2 - eph.cic_rad * s2);

  // Position in the orbital plane.
  double su, cu;
  sincos_less(sp, cp, -du, su, cu);
  const double xp = r * cu, yp = r * su;
  const double xp_dot = r_dot * cu - r * su * u_dot;
  const double yp_dot = r_dot * su + r * cu * u_dot;

  // Longitude of the ascending node. The toe term uses the native seconds of week (BDT for
  // BDS) because Omega0 is referred to the start of the system's own week.
  // [GPS]/[BDS] MEO, IGSO: Earth-fixed node, Omega = Omega0 + (OmegaDot - We) tk - We toe.
  // [BDS] GEO: node in the inertial-like frame, Omega = Omega0 + OmegaDot tk - We toe; the
  // Earth rotation over tk is applied afterwards as Rz(We tk).
  const double omega_rate = geo ? eph.omega_dot_radps : eph.omega_dot_radps - k.omega_e;
  const double big_omega = eph.omega0_rad + omega_rate * tk - k.omega_e * eph.toe_sow_s;
  const double co = std::cos(big_omega), so = std::sin(big_omega);
  double si, ci;
  sincos_less(o.sin_i0, o.cos_i0, -inc_change, si, ci);

  const Eigen::Vector3d p(xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si);
  const Eigen::Vector3d v(
      xp_dot * co - yp_dot * ci * so + yp * si * so * inc_dot - p.y() * omega_rate,
      xp_dot * so + yp_dot * ci * co - yp * si * co * inc_dot + p.x() * omega_rate,
      yp_dot * si + yp * ci * inc_dot);

  if (geo) {
    // [BDS] 5.2.4.12: X = Rz(We tk) Rx(-5 deg) X_GK, with the ICD's rotation convention
    // Rx(a) = [1 0 0; 0 cos a sin a; 0 -sin a cos a], Rz(a) = [cos a sin a 0; -sin a cos a 0;
    // 0 0 1] (frame rotations, i.e. the transpose of Eigen's active AngleAxis).
    const Eigen::Matrix3d rx =
        Eigen::AngleAxisd(kBdsGeoTilt_rad, Eigen::Vector3d::UnitX()).toRotationMatrix().transpose();
    const double z = k.omega_e * tk;
    const Eigen::Matrix3d rz =
        Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
    Eigen::Matrix3d rz_dot;  // d(rz)/dt
    rz_dot << -std::sin(z), std::cos(z), 0, -std::cos(z), -std::sin(z), 0, 0, 0, 0;
    rz_dot *= k.omega_e;
    const Eigen::Vector3d pg = rx * p, vg = rx * v;
    out.position_m = rz * pg;
    out.velocity_mps = rz * vg + rz_dot * pg;
  } else {
    out.position_m = p;
    out.velocity_mps = v;
  }

  const double dt = t - eph.toc;
  out.clock_s = clock_at(eph, t, sin_e, k.f);
  out.clock_drift_sps =
      eph.af1_sps + 2.0 * eph.af2_sps2 * dt + k.f * eph.e * eph.sqrt_a_sqrtm * cos_e * e_dot;
  const double sigma = ura_sigma_m(eph.ura_m);
  out.variance_m2 = sigma * sigma;
  // Finite fields can still overflow (a mean motion of 1e300 rad/s): such a state is no state.
  return out.position_m.allFinite() && out.velocity_mps.allFinite() &&
         std::isfinite(out.clock_s) && std::isfinite(out.clock_drift_sps);
}

double sat_clock_with(const Ephemeris &eph, const OrbitTerms &o, const GpsTime &t,
                      KeplerRoot *root) {
  if (root) *root = KeplerRoot{};
  if (!usable(eph)) return eph.af0_s + eph.af1_sps * (t - eph.toc);
  double sin_e, cos_e;
  const double ecc =
      solve_kepler(eph.m0_rad + o.n_radps * (t - eph.toe), eph.e, KeplerRoot{}, sin_e, cos_e);
  if (root) *root = {ecc, sin_e, cos_e};
  return clock_at(eph, t, sin_e, constants(eph.sat.sys).f);
}

}  // namespace

bool sat_state(const Ephemeris &eph, const GpsTime &t, SatState &out, const KeplerRoot *start) {
  return sat_state_with(eph, orbit_terms(eph), t, out, start);
}

bool sat_state(const StoredEphemeris &eph, const GpsTime &t, SatState &out,
               const KeplerRoot *start) {
  return sat_state_with(eph, eph.terms, t, out, start);
}

// Includes the relativistic term, so it equals sat_state().clock_s at the same time (bit for
// bit from the same start of Kepler's equation; from another start the roots agree to 1e-13
// rad, 1e-20 s of clock): a caller that corrects the transmission time with this value and
// then evaluates sat_state sees one consistent clock. Its root (with the root's sine and
// cosine) is the orbit's starting point 1 ms later (spp's candidates).
double sat_clock_s(const Ephemeris &eph, const GpsTime &t, KeplerRoot *root) {
  return sat_clock_with(eph, orbit_terms(eph), t, root);
}

double sat_clock_s(const StoredEphemeris &eph, const GpsTime &t, KeplerRoot *root) {
  return sat_clock_with(eph, eph.terms, t, root);
}

// Sign convention: the value returned is SUBTRACTED from the satellite clock offset of
// sat_state() before the pseudorange is corrected, i.e.
//   rho = P + c * (clock_s - group_delay_s(eph, code)) - ...
// [GPS] 20.3.3.3.3.2: (dt_sv)L1P(Y) = dt_sv - TGD, (dt_sv)L2P(Y) = dt_sv - gamma TGD with
// gamma = (77/60)^2; the C/A code uses the L1 P(Y) value (LNAV carries no ISC). [BDS]
// equipment group delay differential: dt_sv,B1I = dt_sv - TGD1, dt_sv,B2I = dt_sv - TGD2, B3I is
// the reference (0). BDS band 1 in RINEX 3.02 ("C1I", "C1Q", "C1X") is B1I; RINEX 3.04 reuses "C1X"
// for B1C, which has its own CNAV1 group delay: a D1/D2 user of B1C gets the B1I value, which is
// the nearest available (the obs reader renames 3.02 codes to "C2x", so this only matters
// for callers that pass raw codes). Other signals (GPS L5, BDS B2a/B1C "C1D"/"C1P") have
// no LNAV/D1/D2 group delay and return 0.
double group_delay_s(const Ephemeris &eph, const char *code) {
  if (!code || (code[0] != 'C' && code[0] != 'P') || code[1] == '\0') return 0.0;
  const char band = code[1];
  const char attr = code[2];  // '\0' for RINEX 2 codes ("C1", "P2")
  if (eph.sat.sys == Sys::GPS) {
    constexpr double kGamma = (77.0 / 60.0) * (77.0 / 60.0);
    if (band == '1') return eph.tgd_s[0];
    if (band == '2') return kGamma * eph.tgd_s[0];
    return 0.0;
  }
  if (eph.sat.sys == Sys::BDS) {
    if (code[0] != 'C' || attr == '\0') return 0.0;
    const bool iqx = attr == 'I' || attr == 'Q' || attr == 'X';
    if (!iqx) return 0.0;
    if (band == '2' || band == '1') return eph.tgd_s[0];  // B1I (3.03+ / 3.02 notation)
    if (band == '7') return eph.tgd_s[1];                 // B2I
    return 0.0;                                           // B3I ('6') and the rest
  }
  return 0.0;
}

namespace {

// GPS: half the fit interval ([GPS] 20.3.4.4: the 4 h curve fit is centred on the data set's
// toe to within an hour), at least the +-2 h of a 4 h fit, which RTKLIB also uses (MAXDTOE
// 7200 s). The 60 s margin covers toe values that uploads shift off the 2 h grid by a few
// seconds (e.g. 16 s) at the end of a file; the extra orbit error over 60 s is centimetres.
constexpr double kGpsDefaultFit_h = 4.0;
constexpr double kGpsMargin_s = 60.0;
// BDS: D1/D2 ephemerides are refreshed every hour (toe on the hour, [BDS] AODE),
// so with continuous reception |t - toe| <= 30 min and the closest-toe rule picks that one.
// When newer records are missing (gaps in a station's nav file), older ones are accepted up
// to 2 h. Measured on ESBC 2020-177 (record aged by dt against the record broadcast at
// toe + dt; test_orbit_realdata keeps checking it): 1 h: 0.4 m RMS; 2 h: 2.3-3.2 m RMS
// (max 7.6 m) for GEO, IGSO and MEO alike; 3 h: 9-13 m RMS (max 29 m); 6 h, RTKLIB's
// MAXDTOE_CMP: 94-140 m RMS. 2 h keeps an aged record within the few-metre URA class.
constexpr double kBdsMaxAge_s = 2 * 3600.0;
constexpr double kOtherMaxAge_s = 7200.0;
// Two toe distances closer than this are equal for the tie-break (toe are whole seconds).
constexpr double kTieTol_s = 1e-3;

double validity_s(const Ephemeris &e) {
  switch (e.sat.sys) {
    case Sys::GPS: {
      const double fit_h = (std::isfinite(e.fit_interval_h) && e.fit_interval_h > 0)
                               ? e.fit_interval_h
                               : kGpsDefaultFit_h;
      return std::max(fit_h, kGpsDefaultFit_h) * 1800.0 + kGpsMargin_s;
    }
    case Sys::BDS:
      return kBdsMaxAge_s;
    default:
      return kOtherMaxAge_s;
  }
}

bool ttr_known(const Ephemeris &e) {
  return std::isfinite(e.ttr.tow_s);
}

/// Tie-break between two records at the same distance from t: a message that had been
/// sent by t (ttr <= t), the later the better (the newest upload); then one of unknown ttr;
/// then one sent after t, the earliest first. Returns true if a is preferred to b.
bool better_tie(const Ephemeris &a, const Ephemeris &b, const GpsTime &t) {
  auto rank = [&](const Ephemeris &e) { return !ttr_known(e) ? 1 : (e.ttr - t <= 0 ? 0 : 2); };
  const int ra = rank(a), rb = rank(b);
  if (ra != rb) return ra < rb;
  if (ra == 0) return b.ttr < a.ttr;
  if (ra == 2) return a.ttr < b.ttr;
  return false;
}

bool toe_less(const Ephemeris &a, const Ephemeris &b) {
  return a.toe < b.toe;
}

}  // namespace

// Records are kept sorted by toe per satellite, so select() is a binary search plus a
// scan over the few records within the validity window. Identical records (same toe and
// IODE; mixed files merge several receivers' copies) are stored once, keeping the
// earliest known transmission time because the data were available from then on.
const char *ephemeris_problem(const Ephemeris &e) {
  if (e.sat.prn <= 0) return "PRN must be positive";
  // NaN passes every comparison the models make (an elevation mask, a validity window) and
  // then poisons the solve, so it is refused here, once.
  const struct {
    const char *problem;
    double v;
  } fields[] = {
      {"toe is not finite", e.toe.tow_s},
      {"toc is not finite", e.toc.tow_s},
      {"af0 is not finite", e.af0_s},
      {"af1 is not finite", e.af1_sps},
      {"af2 is not finite", e.af2_sps2},
      {"crs is not finite", e.crs_m},
      {"crc is not finite", e.crc_m},
      {"cus is not finite", e.cus_rad},
      {"cuc is not finite", e.cuc_rad},
      {"cis is not finite", e.cis_rad},
      {"cic is not finite", e.cic_rad},
      {"delta_n is not finite", e.delta_n_radps},
      {"m0 is not finite", e.m0_rad},
      {"e is not finite", e.e},
      {"sqrt_a is not finite", e.sqrt_a_sqrtm},
      {"omega0 is not finite", e.omega0_rad},
      {"i0 is not finite", e.i0_rad},
      {"omega is not finite", e.omega_rad},
      {"omega_dot is not finite", e.omega_dot_radps},
      {"idot is not finite", e.idot_radps},
      {"tgd1 is not finite", e.tgd_s[0]},
      {"tgd2 is not finite", e.tgd_s[1]},
  };
  for (const auto &f : fields)
    if (!std::isfinite(f.v)) return f.problem;
  if (std::isinf(e.ttr.tow_s)) return "transmission time is infinite (NaN means unknown)";
  if (std::isinf(e.ura_m)) return "URA is infinite (NaN means unknown)";
  // An infinite fit interval would make the record valid forever (NaN and 0: the default).
  if (std::isinf(e.fit_interval_h) || e.fit_interval_h < 0)
    return "fit interval is infinite or negative (0 or NaN means the default)";
  if (e.week < 0 || e.toe.week < 0 || e.toc.week < 0) return "week number is negative";
  // Clock and orbit are one upload: a toc a week or more from toe is a wrong week number.
  if (!(std::fabs(e.toc - e.toe) < kSecondsPerWeek)) return "toc is a week or more from toe";
  if (!(e.sqrt_a_sqrtm > 0)) return "sqrt(A) must be positive";
  if (!(e.e >= 0 && e.e < 1)) return "eccentricity outside [0, 1)";
  return nullptr;
}

namespace {

StoredEphemeris stored(const Ephemeris &eph) {
  return {eph, orbit_terms(eph)};
}

}  // namespace

GpsTime known_from(const Ephemeris &eph, const GpsTime &start) {
  return std::isfinite(eph.ttr.tow_s) && start < eph.ttr ? eph.ttr : start;
}

const char *EphemerisStore::add(const Ephemeris &eph) {
  if (const char *problem = ephemeris_problem(eph)) return problem;
  Records &r = by_sat_[eph.sat];
  std::vector<StoredEphemeris> &v = r.by_toe;
  auto it = std::lower_bound(v.begin(), v.end(), eph, toe_less);
  for (auto j = it; j != v.end() && j->toe == eph.toe; ++j) {
    if (j->iode != eph.iode) continue;
    GpsTime ttr = j->ttr;
    if (ttr_known(eph) && (!ttr_known(*j) || eph.ttr < j->ttr)) ttr = eph.ttr;
    if (j->health != 0 && eph.health == 0) *j = stored(eph);  // a healthy copy wins
    j->ttr = ttr;
    return nullptr;
  }
  auto pos = std::upper_bound(v.begin(), v.end(), eph, toe_less);
  v.insert(pos, stored(eph));
  r.max_validity_s = std::max(r.max_validity_s, validity_s(eph));
  note_expiry(eph);
  if (have_now_ && v.size() > kMaxPerSatellite) {
    // Only a store asked in time order (a live one) is capped: an offline store holds its
    // whole file, days of it, before the first epoch. Farthest from now (the last epoch asked; before any, the newest toe): the least likely
    // to be selected.
    const GpsTime ref = have_now_ ? now_ : v.back().toe;
    const auto far = std::max_element(v.begin(), v.end(), [&](const Ephemeris &a,
                                                               const Ephemeris &b) {
      return std::fabs(a.toe - ref) < std::fabs(b.toe - ref);
    });
    v.erase(far);
  }
  return nullptr;
}

void EphemerisStore::note_expiry(const Ephemeris &e) {
  const GpsTime expiry = e.toe + validity_s(e);
  if (!have_expiry_ || expiry < first_expiry_) first_expiry_ = expiry;
  have_expiry_ = true;
}

void EphemerisStore::forget_before(const GpsTime &t) {
  now_ = t;
  have_now_ = true;
  if (have_expiry_ && t - first_expiry_ <= 0) return;  // NaN: sweep
  have_expiry_ = false;
  for (auto it = by_sat_.begin(); it != by_sat_.end();) {
    std::vector<StoredEphemeris> &v = it->second.by_toe;
    v.erase(std::remove_if(v.begin(), v.end(),
                           [&](const Ephemeris &e) { return t - e.toe > validity_s(e); }),
            v.end());
    for (const Ephemeris &e : v) note_expiry(e);
    it = v.empty() ? by_sat_.erase(it) : std::next(it);
  }
}

const StoredEphemeris *EphemerisStore::select(const SatId &sat, const GpsTime &t) const {
  const auto found = by_sat_.find(sat);
  if (found == by_sat_.end()) return nullptr;
  const std::vector<StoredEphemeris> &v = found->second.by_toe;
  const double cap = found->second.max_validity_s;

  const StoredEphemeris *best = nullptr;
  double best_dt = 0;
  auto consider = [&](const StoredEphemeris &e, double adt) {
    if (e.health != 0 || adt > validity_s(e)) return;
    if (!best || adt < best_dt - kTieTol_s ||
        (adt <= best_dt + kTieTol_s && better_tie(e, *best, t))) {
      best = &e;
      best_dt = adt;
    }
  };
  // First record with toe >= t; scan outwards while the distance can still win.
  const auto mid = std::lower_bound(v.begin(), v.end(), t,
                                    [](const Ephemeris &e, const GpsTime &x) { return e.toe < x; });
  for (auto it = mid; it != v.end(); ++it) {
    const double adt = it->toe - t;
    if (adt > cap || (best && adt > best_dt + kTieTol_s)) break;
    consider(*it, adt);
  }
  for (auto it = mid; it != v.begin();) {
    --it;
    const double adt = t - it->toe;
    if (adt > cap || (best && adt > best_dt + kTieTol_s)) break;
    consider(*it, adt);
  }
  return best;
}

size_t EphemerisStore::size() const {
  size_t n = 0;
  for (const auto &kv : by_sat_) n += kv.second.by_toe.size();
  return n;
}

double ura_m_from_index(int index) {
  if (index < 0 || index >= static_cast<int>(sizeof kBinUpper_m / sizeof kBinUpper_m[0]))
    return kNoUraSigma_m;
  return kBinUpper_m[index];
}

}  // namespace apvt
