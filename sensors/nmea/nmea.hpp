// The node's solutions (pvt_t) as NMEA 0183 sentences: how receiver pipelines hand a fix to
// gpsd, maps and loggers. Pure formatting, no I/O: apvt-nmea subscribes and writes them out.
//
// Where the aided mode and the integrity state show (README "NMEA out" has the table):
// - GGA fix quality: 1 a valid FULL fix, 6 ("estimated") a valid aided fix (BARO, CLOCK,
//   CLOCK_BARO), 0 no fix or a fix the integrity flags say not to trust (pvt_t.valid false);
//   satellites used and HDOP as solved (the aided DOP in aided modes).
// - GSA: fix type 3 when the height is solved from the satellites (FULL, CLOCK), 2 when it is
//   the barometer's (BARO, CLOCK_BARO: an altitude-aided fix), 1 none or not valid; PDOP,
//   HDOP, VDOP of the geometry solved; one sentence per system (NMEA 4.10 system id).
// - RMC: status A / V (valid / not), mode indicator A (FULL), E (aided), N (none), and the
//   NMEA 4.10 navigational status S (valid), U (a fix not to trust), V (none).
// - GST: the range residuals' RMS, the horizontal error ellipse and the 1-sigma errors of
//   latitude, longitude and height, from the solution's covariance.
// - ZDA: UTC time and date, whether or not the fix is to be trusted.
// - GSV: every satellite in view (pvt_t.view) with elevation, azimuth and C/N0.
// Times are UTC (GPS time minus the leap seconds of gnss/time's table, looked up at each
// solution's time, so a run through a leap second writes 23:59:60). The altitude field holds the
// ellipsoidal height and the geoid separation is written as 0 (no geoid model ships with
// Debian's GeographicLib; GNSS-SDR does the same), so altitude + separation is the WGS-84
// height a consumer expects.
#pragma once

#include <string>
#include <vector>

#include "apvt/pvt_t.hpp"

namespace apvt_nmea {

/// "$" + body + "*" + the XOR checksum in two hex digits + CR LF.
std::string sentence(const std::string &body);

/// GGA, RMC, GSA (one per system used), GST, ZDA and GSV (per system in view) of one solution, in
/// that order, each a complete sentence with checksum and CR LF.
std::vector<std::string> sentences(const apvt::pvt_t &p);

/// GGA fix quality, GSA fix type and RMC mode indicator of a solution (the mapping above).
int gga_quality(const apvt::pvt_t &p);
int gsa_fix_type(const apvt::pvt_t &p);
char rmc_mode(const apvt::pvt_t &p);

}  // namespace apvt_nmea
