// Plain data shared by the readers, the models and the solver. No behaviour here: the
// readers fill these, the models consume them, and nothing depends on where they came from
// (RINEX today, the LCM bus later).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "gnss/constants.hpp"
#include "gnss/time.hpp"

namespace apvt {

/// Satellite systems, letters as in RINEX 3.
enum class Sys : uint8_t { GPS, BDS, GAL, GLO, QZS, SBS, IRN, Unknown };

Sys sys_from_letter(char c);
char sys_letter(Sys s);

/// Satellite id: system + PRN ("G05", "C14").
struct SatId {
  Sys sys = Sys::Unknown;
  int prn = 0;
  bool operator==(const SatId &o) const { return sys == o.sys && prn == o.prn; }
  bool operator<(const SatId &o) const {
    return sys != o.sys ? sys < o.sys : prn < o.prn;
  }
};
std::string sat_name(const SatId &s);  // "G05"

/// BeiDou GEO satellites (PRN 1-5 and 59-63, BDS ICD) use a different orbit formula.
inline bool is_bds_geo(const SatId &s) {
  return s.sys == Sys::BDS && (s.prn <= 5 || (s.prn >= 59 && s.prn <= 63));
}

/// One broadcast ephemeris record (GPS LNAV, BDS D1/D2), as transmitted. Times toe/toc are
/// held in GPST (BDS values converted with gps_from_bdt) so that differences against the
/// engine's GPST epochs are direct; the native week and seconds are kept for output.
struct Ephemeris {
  SatId sat;
  GpsTime toc;  ///< clock reference time, GPST
  GpsTime toe;  ///< ephemeris reference time, GPST
  GpsTime ttr;  ///< transmission time of message, GPST (NaN tow_s when unknown)
  double toe_sow_s = 0;  ///< toe in the system's own seconds of week (GPS or BDT)
  int week = 0;          ///< week in the system's own numbering (GPS or BDT), no rollover
  double af0_s = 0, af1_sps = 0, af2_sps2 = 0;
  double crs_m = 0, crc_m = 0, cus_rad = 0, cuc_rad = 0, cis_rad = 0, cic_rad = 0;
  double delta_n_radps = 0, m0_rad = 0, e = 0, sqrt_a_sqrtm = 0;
  double omega0_rad = 0, i0_rad = 0, omega_rad = 0, omega_dot_radps = 0, idot_radps = 0;
  /// GPS: tgd[0] = TGD (L1 C/A, P(Y)). BDS: tgd[0] = TGD1 (B1I), tgd[1] = TGD2 (B2I), both
  /// relative to the B3I clock the broadcast af0 refers to.
  std::array<double, 2> tgd_s{0.0, 0.0};
  int iode = 0, iodc = 0;  ///< GPS IODE/IODC; BDS AODE/AODC
  int health = 0;          ///< 0 = healthy (GPS SV health word; BDS SatH1)
  double ura_m = 0;        ///< user range accuracy (GPS URA metres; BDS URA index converted)
  double fit_interval_h = 4;  ///< GPS fit interval; BDS uses 1 h validity by convention
};

/// Klobuchar coefficients as broadcast (alpha s, s/semicircle...; beta s, s/semicircle...).
struct KlobucharParams {
  std::array<double, 4> alpha{0, 0, 0, 0};
  std::array<double, 4> beta{0, 0, 0, 0};
  bool valid = false;
};

/// One observation value of one signal (RINEX 3 observation code "C1C", "C2I"; RINEX 2 codes are renamed when read).
struct ObsValue {
  std::array<char, 4> code{0, 0, 0, 0};  ///< NUL-terminated 2- or 3-char code
  double value = kNaN;                   ///< metres (C), cycles (L), Hz (D), dB-Hz (S)
  uint8_t lli = 0;                       ///< loss-of-lock indicator
  uint8_t ssi = 0;                       ///< signal strength indicator
};

/// strcmp(v.code.data(), code) == 0 without the library call: a code is at most three
/// characters, and this comparison runs for every value of every satellite each epoch.
inline bool has_code(const ObsValue &v, const char *code) {
  const std::array<char, 4> &c = v.code;
  return c[0] == code[0] &&
         (!code[0] || (c[1] == code[1] &&
                       (!code[1] || (c[2] == code[2] && (!code[2] || c[3] == code[3])))));
}

struct SatObs {
  SatId sat;
  std::vector<ObsValue> values;
  /// The value for a code, or NaN if absent or blank.
  double get(const char *code) const;
};

/// One receiver epoch.
struct ObsEpoch {
  GpsTime time;          ///< receiver time tag, GPST (RINEX "TIME OF FIRST OBS" system)
  int flag = 0;          ///< RINEX epoch flag (0 ok, 1 power failure, >1 events)
  double rcv_clock_offset_s = kNaN;  ///< optional receiver clock offset from the file
  std::vector<SatObs> sats;
};

/// Finds satellites' observations in an epoch, asked for in the epoch's order as a solver's
/// report lists them: each search goes on from the last one found, so a whole report costs
/// one pass over the epoch (a satellite asked for out of order is searched from the start).
class SatObsCursor {
 public:
  explicit SatObsCursor(const ObsEpoch &epoch) : epoch_(epoch) {}
  /// The satellite's observations, or nullptr when the epoch has none.
  const SatObs *find(const SatId &sat);

 private:
  const ObsEpoch &epoch_;
  size_t next_ = 0;
};

/// The first entry of a vector of (key, value) pairs sorted by key whose key is not below key.
template <class V, class K>
auto lower_bound_key(V &v, const K &key) {
  return std::lower_bound(v.begin(), v.end(), key,
                          [](const auto &e, const K &k) { return e.first < k; });
}

/// The entry of a vector of (key, value) pairs sorted by key, or end(). Per-satellite state
/// kept across epochs is held so: it is searched for every satellite of every epoch and
/// changes only when an arc starts or ends (a map allocated a node per entry and chased
/// pointers per search).
template <class V, class K>
auto find_sorted(V &v, const K &key) {
  const auto it = lower_bound_key(v, key);
  return it != v.end() && it->first == key ? it : v.end();
}

/// The value stored under key in such a vector, inserted in order if there was none.
template <class V, class K>
auto &insert_sorted(V &v, const K &key) {
  auto it = lower_bound_key(v, key);
  if (it == v.end() || !(it->first == key)) it = v.insert(it, {key, {}});
  return it->second;
}

/// One meteorological sample. SI units: the RINEX hPa / degC are converted when read.
struct MetSample {
  GpsTime time;
  double pressure_pa = kNaN;
  double temperature_k = kNaN;
  double humidity_pct = kNaN;
};

/// Where a reader or model reports problems. Every entry names file and line; a bad record
/// is skipped and counted, never fatal on its own.
struct Diagnostic {
  std::string file;
  long line = 0;
  std::string message;
};

struct Diagnostics {
  std::vector<Diagnostic> entries;
  long skipped_records = 0;
  void add(const std::string &file, long line, const std::string &msg) {
    entries.push_back({file, line, msg});
  }
};

}  // namespace apvt
