// Thin wrappers over GeographicLib (WGS-84): ECEF <-> geodetic, ENU frames, azimuth and
// elevation. Kept in one place so the solver never hand-rolls geodesy.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace apvt {

struct Geodetic {
  double lat_rad = 0, lon_rad = 0, height_m = 0;  ///< ellipsoidal height
};

Geodetic geodetic_from_ecef(const Eigen::Vector3d &ecef_m);
Eigen::Vector3d ecef_from_geodetic(const Geodetic &g);

/// WGS-84 semi-axes (GeographicLib's ellipsoid): for the paper's (a+h, b+h) height constraint.
double wgs84_semi_major_m();
double wgs84_semi_minor_m();

/// Rotation whose rows are the east, north and up unit vectors at g: enu = R * d_ecef.
Eigen::Matrix3d enu_rotation(const Geodetic &g);

/// A position's geodetic coordinates and ENU rotation from one conversion (GeographicLib's
/// Reverse returns the rotation with the coordinates): for code that needs both, once per
/// position rather than once per satellite. No heap allocation.
struct EnuFrame {
  Geodetic geo;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< rows east, north, up
};
EnuFrame enu_frame(const Eigen::Vector3d &ecef_m);

/// Azimuth (rad, from north, clockwise) and elevation (rad) of a line-of-sight vector.
void azimuth_elevation(const Geodetic &g, const Eigen::Vector3d &los_ecef, double &az_rad,
                       double &el_rad);
/// The same in a frame already computed (the solver's per-satellite loop).
void azimuth_elevation(const EnuFrame &f, const Eigen::Vector3d &los_ecef, double &az_rad,
                       double &el_rad);

/// Azimuth and elevation with their sines and cosines as the line of sight's ENU components
/// give them (the ionosphere models and the variance model need those, not the angles).
struct LookAngles {
  double az_rad = 0, el_rad = M_PI / 2;
  double sin_az = 0, cos_az = 1, sin_el = 1;
};
LookAngles look_angles(const EnuFrame &f, const Eigen::Vector3d &los_ecef);
/// From the angles alone (callers that have no line of sight).
LookAngles look_angles(double az_rad, double el_rad);

}  // namespace apvt
