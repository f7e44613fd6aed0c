#include "gnss/corrections.hpp"

#include <cmath>

namespace apvt {

namespace {
constexpr double kSemicircle = M_PI;
}  // namespace

double code_frequency_hz(Sys sys, const char *code) {
  if (!code || !code[0] || !code[1]) return 0.0;  // the band is the second character
  const char band = code[1];
  if (sys == Sys::GPS || sys == Sys::QZS) {
    if (band == '1') return kFreqGpsL1_hz;
    if (band == '2') return kFreqGpsL2_hz;
    return 0.0;
  }
  if (sys == Sys::BDS) {
    // RINEX 3.02 named B1I band 1; the reader renames it to band 2, but accept both.
    if (band == '1' || band == '2') return kFreqBdsB1I_hz;
    if (band == '7') return kFreqBdsB2I_hz;
    if (band == '6') return kFreqBdsB3I_hz;
  }
  return 0.0;
}

namespace {

// Local time of day in [0, 86400) s. By floor rather than fmod (exact, and several times
// dearer): the rounding is below 1e-10 s of a week's seconds, for a model good to half its
// delay.
double seconds_of_day(double t_s) {
  const double t = t_s - 86400.0 * std::floor(t_s / 86400.0);
  return t >= 86400.0 ? t - 86400.0 : t;
}

}  // namespace

double klobuchar_gps_m(const KlobucharParams &p, const Geodetic &g, double az, double el,
                       double tow_s) {
  return klobuchar_gps_m(p, g, look_angles(az, el), tow_s);
}

double klobuchar_gps_m(const KlobucharParams &p, const Geodetic &g, const LookAngles &look,
                       double tow_s) {
  const double el = look.el_rad;
  if (!p.valid || el <= 0) return 0.0;
  // All angles of the ICD algorithm are in semicircles.
  const double phi_u = g.lat_rad / kSemicircle, lam_u = g.lon_rad / kSemicircle;
  const double e = el / kSemicircle;
  const double psi = 0.0137 / (e + 0.11) - 0.022;  // Earth-centred angle
  double phi_i = phi_u + psi * look.cos_az;
  if (phi_i > 0.416) phi_i = 0.416;
  if (phi_i < -0.416) phi_i = -0.416;
  const double lam_i = lam_u + psi * look.sin_az / std::cos(phi_i * kSemicircle);
  const double phi_m = phi_i + 0.064 * std::cos((lam_i - 1.617) * kSemicircle);
  const double t = seconds_of_day(4.32e4 * lam_i + tow_s);
  const double d = 0.53 - e;
  const double f = 1.0 + 16.0 * d * d * d;  // obliquity factor
  double amp = 0, per = 0;
  for (int n = 3; n >= 0; --n) {
    amp = amp * phi_m + p.alpha[n];
    per = per * phi_m + p.beta[n];
  }
  if (amp < 0) amp = 0;
  if (per < 72000.0) per = 72000.0;
  const double x = 2.0 * M_PI * (t - 50400.0) / per;
  const double delay_s = std::fabs(x) < 1.57
                             ? f * (5e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0))
                             : f * 5e-9;
  return kSpeedOfLight_mps * delay_s;
}

double klobuchar_bds_m(const KlobucharParams &p, const Geodetic &g, double az, double el,
                       double bdt_sow_s) {
  return klobuchar_bds_m(p, g, look_angles(az, el), bdt_sow_s);
}

double klobuchar_bds_m(const KlobucharParams &p, const Geodetic &g, const LookAngles &look,
                       double bdt_sow_s) {
  const double el = look.el_rad;
  if (!p.valid || el <= 0) return 0.0;
  constexpr double kR_m = 6378e3, kH_m = 375e3;
  const double k = kR_m / (kR_m + kH_m) * std::cos(el);
  const double psi = M_PI / 2 - el - std::asin(k);
  const double phi_m = std::asin(std::sin(g.lat_rad) * std::cos(psi) +
                                 std::cos(g.lat_rad) * std::sin(psi) * look.cos_az);
  const double lam_m = g.lon_rad + std::asin(std::sin(psi) * look.sin_az / std::cos(phi_m));
  const double t = seconds_of_day(bdt_sow_s + lam_m * 43200.0 / M_PI);
  const double phi_sc = std::fabs(phi_m / kSemicircle);  // ICD polynomial in |phi_M| semicircles
  double a2 = 0, a4 = 0;
  for (int n = 3; n >= 0; --n) {
    a2 = a2 * phi_sc + p.alpha[n];
    a4 = a4 * phi_sc + p.beta[n];
  }
  if (a2 < 0) a2 = 0;
  if (a4 >= 172800.0) a4 = 172800.0;
  if (a4 < 72000.0) a4 = 72000.0;
  double iz_s = 5e-9;
  if (std::fabs(t - 50400.0) < a4 / 2) iz_s += a2 * std::cos(2 * M_PI * (t - 50400.0) / a4);
  return kSpeedOfLight_mps * iz_s / std::sqrt(1.0 - k * k);
}

SaastamoinenZenith saastamoinen_zenith(const Geodetic &g, double pressure_pa,
                                       double temperature_k, double rel_humidity) {
  SaastamoinenZenith z;
  const double h = g.height_m;
  if (h < -100.0 || h > 1e4) return z;
  const double hgt = h < 0 ? 0.0 : h;
  const double hgt_per_h = h < 0 ? 0.0 : 1.0;
  // Standard atmosphere (as in RTKLIB's tropmodel) unless surface meteorology is given.
  const double base = 1.0 - 2.2557e-5 * hgt;
  double pres_hpa = 1013.25 * std::pow(base, 5.2568);
  double pres_rate = -5.2568 * 2.2557e-5 * pres_hpa / base * hgt_per_h;  // hPa/m
  double temp_k = 15.0 - 6.5e-3 * hgt + 273.16;
  double temp_rate = -6.5e-3 * hgt_per_h;  // K/m
  if (std::isfinite(pressure_pa)) {
    pres_hpa = pressure_pa / 100.0;
    pres_rate = 0;
  }
  if (std::isfinite(temperature_k)) {
    temp_k = temperature_k;
    temp_rate = 0;
  }
  const double e_hpa =
      6.108 * rel_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  // d/dT of the exponent: (17.15 (T - 38.45) - (17.15 T - 4684)) / (T - 38.45)^2.
  const double e_rate =
      e_hpa * (4684.0 - 17.15 * 38.45) / ((temp_k - 38.45) * (temp_k - 38.45)) * temp_rate;
  const double denom = 1.0 - 0.00266 * std::cos(2.0 * g.lat_rad) - 0.00028 * hgt / 1e3;
  const double denom_rate = -0.00028 / 1e3 * hgt_per_h;
  z.in_range = true;
  z.dry_m = 0.0022768 * pres_hpa / denom;
  z.wet_m = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa;
  z.per_up_m = 0.0022768 * (pres_rate * denom - pres_hpa * denom_rate) / (denom * denom) +
               0.002277 * (-1255.0 / (temp_k * temp_k) * temp_rate * e_hpa +
                           (1255.0 / temp_k + 0.05) * e_rate);
  return z;
}

double saastamoinen_slant_m(const SaastamoinenZenith &z, double sin_el) {
  if (!z.in_range || sin_el <= 0) return 0.0;
  return z.dry_m / sin_el + z.wet_m / sin_el;  // cos(z) = sin(el)
}

double saastamoinen_m(const Geodetic &g, double el, double pressure_pa, double temperature_k,
                      double rel_humidity) {
  if (el <= 0) return 0.0;  // where cos(pi/2 - el) may still round above 0
  return saastamoinen_slant_m(saastamoinen_zenith(g, pressure_pa, temperature_k, rel_humidity),
                              std::cos(M_PI / 2.0 - el));
}

Eigen::Vector3d rotate_earth(const Eigen::Vector3d &s, double tau_s) {
  const double a = kEarthRotation_radps * tau_s;
  // Signal flight times (< 0.1 s) turn the Earth by < 1e-5 rad, where the series to the
  // terms kept is exact to double precision (the first left out is a^4/24 < 1e-21).
  double c, sn;
  if (std::fabs(a) < 1e-5) {
    c = 1.0 - 0.5 * a * a;
    sn = a - a * a * a / 6.0;
  } else {
    c = std::cos(a);
    sn = std::sin(a);
  }
  return {c * s.x() + sn * s.y(), -sn * s.x() + c * s.y(), s.z()};
}

}  // namespace apvt
