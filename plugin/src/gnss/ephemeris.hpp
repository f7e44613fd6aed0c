// Broadcast orbit and clock: GPS LNAV (IS-GPS-200 20.3.3.4.3) and BeiDou D1/D2 (BDS-SIS-ICD
// B1I 3.0, 5.2.4.12), BDS GEO included; ephemeris selection by validity and health.
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "gnss/types.hpp"

namespace apvt {

struct SatState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< ECEF at t (frame of epoch t)
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  /// Satellite clock offset [s] incl. the relativistic eccentricity term, referred to the
  /// broadcast reference signal (GPS: L1/L2 P(Y) iono-free; BDS: B3I). Group delays are
  /// applied per signal by the caller (see group_delay_s).
  double clock_s = 0;
  double clock_drift_sps = 0;
  double variance_m2 = 0;  ///< from URA
};

/// A root of Kepler's equation with its sine and cosine: a start for the same orbit a moment
/// later, which then needs no trigonometry of its own (its first Newton step is below 1e-3
/// rad, where the carried sine and cosine are advanced by series exact in double).
struct KeplerRoot {
  double ecc_rad = kNaN;  ///< NaN: none (the record has no orbit)
  double sin_e = 0, cos_e = 1;
};

/// What the orbit and clock derive from a record alone: computed once when the store takes
/// the record instead of at every evaluation (two sine/cosine pairs and two square roots).
struct OrbitTerms {
  double a_m = 0;                       ///< semi-major axis
  double n_radps = 0;                   ///< corrected mean motion
  double sqrt_1me2 = 0;                 ///< sqrt(1 - e^2)
  double sin_omega = 0, cos_omega = 1;  ///< argument of perigee
  double sin_i0 = 0, cos_i0 = 1;        ///< inclination at toe
};
/// The terms of a record sat_state can evaluate (its orbit an ellipse).
OrbitTerms orbit_terms(const Ephemeris &eph);

/// A record as the store keeps it: with its orbit terms, which sat_state and sat_clock_s
/// then use (the overloads below) instead of deriving them again.
struct StoredEphemeris : Ephemeris {
  OrbitTerms terms;
};

/// Satellite position, velocity and clock at GPST t (signal transmission time).
/// Returns false when the record cannot be evaluated (e.g. sqrt(A) = 0). start: a root near
/// the answer (sat_clock_s's, a millisecond earlier) to start Kepler's equation from; none
/// (or a NaN one) starts from the mean anomaly.
bool sat_state(const Ephemeris &eph, const GpsTime &t, SatState &out,
               const KeplerRoot *start = nullptr);
bool sat_state(const StoredEphemeris &eph, const GpsTime &t, SatState &out,
               const KeplerRoot *start = nullptr);

/// Eccentric anomaly E [rad] solving Kepler's equation E - e sin(E) = M to 1e-13 rad, from
/// guess_rad when it is finite, else from M.
double kepler_eccentric_anomaly(double mean_anomaly_rad, double e, double guess_rad = kNaN);

/// Satellite clock offset only (cheap, used to correct the transmission time); the root of
/// Kepler's equation it solved goes to *root when given (NaN for a record that has no orbit).
double sat_clock_s(const Ephemeris &eph, const GpsTime &t, KeplerRoot *root = nullptr);
double sat_clock_s(const StoredEphemeris &eph, const GpsTime &t, KeplerRoot *root = nullptr);

/// Group delay [s] to subtract from the satellite clock for a code ("C1C", "C1", "P1",
/// "C2I", "C2Q", "C2X", "C1I", "C7I", "C6I" ...): GPS L1 -> TGD, L2 -> gamma*TGD; BDS B1I any
/// tracking mode -> TGD1, B2I -> TGD2, B3I -> 0. Unknown codes -> 0.
double group_delay_s(const Ephemeris &eph, const char *code);

/// What makes a record unusable, or nullptr when it is fine: the one rule every way in (RINEX,
/// the C API, the bus) goes through. Every orbit and clock field must be finite, the orbit
/// an ellipse (sqrt(A) > 0, 0 <= e < 1), the reference times finite, the weeks not negative,
/// toc within a week of toe; a transmission time may be unknown (NaN) but not infinite. An
/// unknown accuracy (NaN URA) makes the satellite unusable through the solver's URA gate, an
/// unknown fit interval (NaN, 0) is the 4 h default; neither may be infinite, nor the fit
/// interval negative.
const char *ephemeris_problem(const Ephemeris &eph);

/// The URA of a broadcast URA index [m]: the upper bound of its bin (IS-GPS-200 20.3.3.3.1.3;
/// BDS uses the same table); index 15 ("no accuracy prediction") and beyond: 6144 m.
double ura_m_from_index(int index);

/// When a receiver has the record: from its transmission time on (the few seconds it takes
/// to decode the subframes are neglected), or from `start` when the time is unknown or
/// earlier. Replays and offline runs add each record to the engine then, as a live receiver
/// would, so that no epoch is solved with an ephemeris that was not yet broadcast.
GpsTime known_from(const Ephemeris &eph, const GpsTime &start);

/// Holds all records and picks one per satellite and epoch: healthy, within its validity
/// (GPS: half the fit interval, default 4 h -> +-2 h; BDS: +-2 h, measured, see .cpp), closest
/// toe; ties go to the latest message already transmitted at t.
class EphemerisStore {
 public:
  /// Stores a record; one with ephemeris_problem() is refused (returns the problem, else
  /// nullptr) and changes nothing.
  const char *add(const Ephemeris &eph);
  /// Best record for sat at t, or nullptr ("missing ephemeris" is normal life).
  const StoredEphemeris *select(const SatId &sat, const GpsTime &t) const;
  size_t size() const;

  /// For a store that is asked in time order (the engine's): drops every record no epoch from
  /// t on can select (t - toe beyond its validity), so a node running for months keeps only
  /// the records of the hours around now. Offline stores holding a whole file never call it.
  void forget_before(const GpsTime &t);
  /// At most this many records per satellite once forget_before() has been called (a live
  /// store): a decoder sending ever new records with future reference times cannot grow it
  /// without bound (in normal life a satellite has 2-4 records within a validity window). The
  /// one farthest from the last forget_before() time goes first. Offline stores are not capped.
  static constexpr size_t kMaxPerSatellite = 32;

 private:
  struct Records {
    std::vector<StoredEphemeris> by_toe;  ///< sorted by toe
    double max_validity_s = 0;      ///< of any record stored: bounds the scan in select()
  };
  std::map<SatId, Records> by_sat_;
  GpsTime now_;                                     ///< of the last forget_before()
  bool have_now_ = false;
  // No record expires before this (toe + validity, the earliest stored): forget_before() is
  // asked every epoch and sweeps only once one may have (records expire hours apart).
  GpsTime first_expiry_;
  bool have_expiry_ = false;
  void note_expiry(const Ephemeris &e);
};

}  // namespace apvt
