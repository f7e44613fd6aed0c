#include "experiment/orbit_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace apvt {

namespace {
// Two SP3 epochs closer than this are the same epoch.
constexpr double kSameEpoch_s = 1e-6;
}  // namespace

const char *bds_orbit_class(const Ephemeris &eph) {
  if (is_bds_geo(eph.sat)) return "GEO";
  const double a = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  return a > 35.0e6 ? "IGSO" : "MEO";
}

namespace {

void accumulate(OrbitDiffStats &s, double d, const Eigen::Vector3d &rac, const SatId &sat,
                const GpsTime &t) {
  ++s.n;
  s.sum_d2 += d * d;
  s.sum_r += rac.x();
  s.sum_r2 += rac.x() * rac.x();
  s.sum_a2 += rac.y() * rac.y();
  s.sum_c2 += rac.z() * rac.z();
  if (d > s.max_d) {
    s.max_d = d;
    s.max_sat = sat;
    s.max_t = t;
  }
}

}  // namespace

OrbitCheckResult compare_broadcast_to_sp3(const EphemerisStore &nav, const Sp3 &sp3,
                                          const std::vector<Sys> &systems, double step_s) {
  // Earth rotation rate for the inertial velocity of the RAC frame: a 1e-9 relative
  // difference between the GPS and BDS values is irrelevant for a unit vector.
    constexpr double kC2 = kSpeedOfLight_mps * kSpeedOfLight_mps;
  OrbitCheckResult res;
  std::vector<GpsTime> times = sp3.epochs();
  if (times.empty()) return res;
  if (step_s > 0) {
    const GpsTime t0 = times.front(), t1 = times.back();
    times.clear();
    for (double dt = 0; dt <= t1 - t0 + kSameEpoch_s; dt += step_s) times.push_back(t0 + dt);
  }
  std::vector<SatId> sats;
  for (const SatId &s : sp3.satellites())
    if (std::find(systems.begin(), systems.end(), s.sys) != systems.end()) sats.push_back(s);

  struct ClockSample {
    std::string group;
    SatId sat;
    double d;
  };
  for (const GpsTime &t : times) {
    ++res.epochs;
    std::map<Sys, std::vector<ClockSample>> clocks;
    for (const SatId &sat : sats) {
      Sp3State ref;
      if (!sp3.interpolate(sat, t, ref)) continue;
      const StoredEphemeris *eph = nav.select(sat, t);
      SatState bc;
      if (!eph || !sat_state(*eph, t, bc)) {
        ++res.no_ephemeris;
        continue;
      }
      const Eigen::Vector3d dp = bc.position_m - ref.position_m;
      const Eigen::Vector3d vi =
          ref.velocity_mps + Eigen::Vector3d(0, 0, kEarthRotation_radps).cross(ref.position_m);
      const Eigen::Vector3d er = ref.position_m.normalized();
      const Eigen::Vector3d ec = ref.position_m.cross(vi).normalized();
      const Eigen::Vector3d ea = ec.cross(er);
      const Eigen::Vector3d rac(dp.dot(er), dp.dot(ea), dp.dot(ec));
      const double d = dp.norm();
      std::string group(1, sys_letter(sat.sys));
      accumulate(res.groups[group], d, rac, sat, t);
      if (sat.sys == Sys::BDS) {
        group = std::string("C-") + bds_orbit_class(*eph);
        accumulate(res.groups[group], d, rac, sat, t);
      }
      accumulate(res.per_sat[sat], d, rac, sat, t);
      if (std::isfinite(ref.clock_s)) {
        const double rel = -2.0 * ref.position_m.dot(ref.velocity_mps) / kC2;
        clocks[sat.sys].push_back({group, sat, bc.clock_s - (ref.clock_s + rel)});
      }
    }
    for (const auto &kv : clocks) {
      const std::vector<ClockSample> &v = kv.second;
      if (v.size() < 2) continue;
      double mean = 0;
      for (const ClockSample &c : v) mean += c.d;
      mean /= v.size();
      for (const ClockSample &c : v) {
        const double r = c.d - mean;
        for (OrbitDiffStats *s :
             {&res.groups[std::string(1, sys_letter(c.sat.sys))], &res.per_sat[c.sat]}) {
          ++s->n_clk;
          s->sum_clk2 += r * r;
        }
        if (c.sat.sys == Sys::BDS) {
          ++res.groups[c.group].n_clk;
          res.groups[c.group].sum_clk2 += r * r;
        }
      }
    }
  }
  return res;
}


}  // namespace apvt
