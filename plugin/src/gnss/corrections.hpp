// Propagation models for single-frequency code positioning. Each function states its source.
#pragma once

#include "gnss/types.hpp"
#include "gnss/geodesy.hpp"

namespace apvt {

/// Carrier frequency of an observation code ("C1C", "C2I", "C6I", RINEX 2 "C1"/"P1"/"P2"),
/// or 0 when the system/band is not modelled.
double code_frequency_hz(Sys sys, const char *code);

/// GPS Klobuchar model (IS-GPS-200 20.3.3.5.2.5): slant L1 delay [m] for a receiver at g
/// looking at (az, el), at GPS seconds of week tow_s. Scale to another frequency f by
/// (f_L1/f)^2. Returns 0 when the parameters are not valid.
double klobuchar_gps_m(const KlobucharParams &p, const Geodetic &g, const LookAngles &look,
                       double tow_s);
double klobuchar_gps_m(const KlobucharParams &p, const Geodetic &g, double az_rad, double el_rad,
                       double tow_s);

/// BeiDou Klobuchar variant (BDS-SIS-ICD B1I 3.0, 5.2.4.7): geographic latitude of the pierce
/// point at 375 km, BDT seconds of day, 5 ns night-time floor. Slant B1I delay [m].
double klobuchar_bds_m(const KlobucharParams &p, const Geodetic &g, const LookAngles &look,
                       double bdt_sow_s);
double klobuchar_bds_m(const KlobucharParams &p, const Geodetic &g, double az_rad, double el_rad,
                       double bdt_sow_s);

/// Saastamoinen zenith delays (hydrostatic + wet) from surface meteorology, mapped with
/// 1/cos(z) as in RTKLIB's tropmodel so that results compare like for like. When pressure or
/// temperature are NaN the standard atmosphere at the station height is used (rel. humidity
/// rel_humidity, default 0.7). Returns slant delay [m]; 0 outside -100 m .. 10 km height.
double saastamoinen_m(const Geodetic &g, double el_rad, double pressure_pa = kNaN,
                      double temperature_k = kNaN, double rel_humidity = 0.7);
/// The same model split at the receiver: the zenith delays depend only on the station and
/// its weather, so a solver computes them once per position and maps each line of sight.
/// saastamoinen_m(g, el, ...) == saastamoinen_slant_m(saastamoinen_zenith(g, ...), sin(el)):
/// the slant takes the elevation's sine, which a solver has from the line of sight.
struct SaastamoinenZenith {
  bool in_range = false;  ///< station height within -100 m .. 10 km
  double dry_m = 0, wet_m = 0;
  /// d(dry_m + wet_m)/d(height) [m/m], analytic: the standard atmosphere's pressure and
  /// temperature fall with height (measured ones are the sensor's and do not); 0 below 0 m,
  /// where the model holds the sea-level values.
  double per_up_m = 0;
};
SaastamoinenZenith saastamoinen_zenith(const Geodetic &g, double pressure_pa = kNaN,
                                       double temperature_k = kNaN, double rel_humidity = 0.7);
double saastamoinen_slant_m(const SaastamoinenZenith &z, double sin_el);

/// Earth rotation during signal flight (Sagnac): rotates a satellite position computed in
/// the ECEF frame of transmission time into the frame of reception, tau seconds later.
Eigen::Vector3d rotate_earth(const Eigen::Vector3d &sat_ecef_m, double tau_s);

}  // namespace apvt
