#include "gnss/geodesy.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <cmath>
#include <vector>

#include "gnss/constants.hpp"

namespace apvt {

namespace {
const GeographicLib::Geocentric &wgs84() {
  return GeographicLib::Geocentric::WGS84();
}

// GeographicLib hands its rotation out through a std::vector only: one per thread, sized once,
// so the per-satellite path never allocates.
std::vector<double> &rotation_buffer() {
  thread_local std::vector<double> m(9);
  return m;
}

// Its matrix maps ENU to ECEF (row-major, columns east, north, up): the transpose is ours.
Eigen::Matrix3d ecef_to_enu(const std::vector<double> &m) {
  Eigen::Matrix3d r;
  r << m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8];
  return r;
}
}  // namespace

Geodetic geodetic_from_ecef(const Eigen::Vector3d &p) {
  double lat, lon, h;
  wgs84().Reverse(p.x(), p.y(), p.z(), lat, lon, h);
  return {lat * kDegToRad, lon * kDegToRad, h};
}

Eigen::Vector3d ecef_from_geodetic(const Geodetic &g) {
  Eigen::Vector3d p;
  wgs84().Forward(g.lat_rad / kDegToRad, g.lon_rad / kDegToRad, g.height_m, p.x(), p.y(), p.z());
  return p;
}

double wgs84_semi_major_m() {
  return wgs84().EquatorialRadius();
}

double wgs84_semi_minor_m() {
  return wgs84().EquatorialRadius() * (1.0 - wgs84().Flattening());
}

Eigen::Matrix3d enu_rotation(const Geodetic &g) {
  std::vector<double> &m = rotation_buffer();
  double x, y, z;
  wgs84().Forward(g.lat_rad / kDegToRad, g.lon_rad / kDegToRad, g.height_m, x, y, z, m);
  return ecef_to_enu(m);
}

EnuFrame enu_frame(const Eigen::Vector3d &p) {
  // The last conversion is remembered (per thread): an epoch's solve starts from the last
  // fix, whose frame the previous epoch's solve converted last, so the first iteration's
  // frame is that one, bit for bit, without another inversion.
  thread_local Eigen::Vector3d last_p = Eigen::Vector3d::Constant(kNaN);
  thread_local EnuFrame last;
  if (p == last_p) return last;
  std::vector<double> &m = rotation_buffer();
  double lat, lon, h;
  wgs84().Reverse(p.x(), p.y(), p.z(), lat, lon, h, m);
  EnuFrame f;
  f.geo = {lat * kDegToRad, lon * kDegToRad, h};
  f.rotation = ecef_to_enu(m);
  last_p = p;
  last = f;
  return f;
}

namespace {
void az_el_of_enu(const Eigen::Vector3d &enu, double &az, double &el) {
  az = std::atan2(enu.x(), enu.y());
  if (az < 0) az += 2 * M_PI;
  el = std::asin(std::max(-1.0, std::min(1.0, enu.z())));
}
}  // namespace

void azimuth_elevation(const Geodetic &g, const Eigen::Vector3d &los, double &az, double &el) {
  az_el_of_enu(enu_rotation(g) * los.normalized(), az, el);
}

void azimuth_elevation(const EnuFrame &f, const Eigen::Vector3d &los, double &az, double &el) {
  az_el_of_enu(f.rotation * los.normalized(), az, el);
}

LookAngles look_angles(const EnuFrame &f, const Eigen::Vector3d &los) {
  const Eigen::Vector3d enu = f.rotation * los.normalized();
  LookAngles a;
  az_el_of_enu(enu, a.az_rad, a.el_rad);
  a.sin_el = std::max(-1.0, std::min(1.0, enu.z()));
  // A unit vector's components: no overflow for hypot to guard against.
  const double horizontal = std::sqrt(enu.x() * enu.x() + enu.y() * enu.y());
  if (horizontal > 0) {  // at the zenith the azimuth is atan2(0, 0) = 0
    a.sin_az = enu.x() / horizontal;
    a.cos_az = enu.y() / horizontal;
  }
  return a;
}

LookAngles look_angles(double az_rad, double el_rad) {
  return {az_rad, el_rad, std::sin(az_rad), std::cos(az_rad), std::sin(el_rad)};
}

}  // namespace apvt
