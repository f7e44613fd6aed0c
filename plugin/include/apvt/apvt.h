/*
 * apvt: aided position/velocity/time engine for software GNSS receivers.
 *
 * The whole public interface of the library, in plain C so any receiver (C, C++, Python via
 * ctypes, Rust via bindgen) can link it. One opaque engine handle; plain structs whose fields
 * carry their unit in the name (_m, _s, _pa, _k) or comment; every call returns an
 * apvt_status with a message from apvt_status_str(). SI units throughout; GPS time (week,
 * seconds of week) for every epoch, BeiDou values converted at the edges. No call lets a C++
 * exception out: an allocation failure is APVT_ERR_NO_MEMORY, anything else APVT_ERR_INTERNAL.
 *
 * The engine knows nothing about LCM or files: receivers push ephemerides, ionosphere
 * parameters and observation epochs, and get one apvt_solution per epoch back.
 */
#ifndef APVT_APVT_H
#define APVT_APVT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define APVT_MAX_OBS 96 /* observations per epoch: (satellite, signal) pairs, each once */

typedef enum {
  APVT_OK = 0,
  APVT_ERR_ARGUMENT,        /* a bad call: null pointer, unknown system, time tag outside its
                               week, malformed record (NaN or out-of-range field) */
  APVT_ERR_CONFIG,          /* unknown configuration key or bad value */
  APVT_ERR_FILE,            /* file cannot be opened or read */
  APVT_ERR_TOO_FEW_SATS,    /* fewer usable satellites than unknowns */
  APVT_ERR_NOT_CONVERGED,   /* iteration did not converge */
  APVT_ERR_GEOMETRY,        /* GDOP above PVT.max_gdop: geometry too weak */
  APVT_ERR_RESIDUALS,       /* residual test failed and no single exclusion fixed it */
  APVT_ERR_OUT_OF_ORDER,    /* epoch older than or equal to the previous one */
  APVT_ERR_NO_MEMORY,       /* an allocation failed: the call's work is lost, the handle stays
                               valid */
  APVT_ERR_REJECTED,        /* well-formed data the engine declined (a barometer spike, stale,
                               out-of-range or out-of-order sample): normal life, not misuse */
  APVT_ERR_INTERNAL,        /* an unexpected error inside the engine (a bug): the handle may
                               be in any state; destroy and recreate it */
  APVT_STATUS_COUNT
} apvt_status;

/* Human-readable text for a status; never NULL. */
const char *apvt_status_str(apvt_status status);

typedef enum {
  APVT_SYS_GPS = 0,
  APVT_SYS_BDS = 1,
  APVT_SYS_GAL = 2,
  APVT_SYS_GLO = 3,
  APVT_SYS_QZS = 4,
  APVT_SYS_SBS = 5,
  APVT_SYS_IRN = 6
} apvt_system;

typedef enum {
  APVT_MODE_NONE = 0,       /* no solution */
  APVT_MODE_FULL = 1,       /* x, y, z, clock (+ inter-system bias) from >= 4 satellites */
  APVT_MODE_BARO = 2,       /* height constrained, clock solved: >= 3 satellites */
  APVT_MODE_CLOCK = 3,      /* clock predicted: >= 3 satellites */
  APVT_MODE_CLOCK_BARO = 4  /* clock predicted and height constrained: >= 2 satellites */
} apvt_mode;

const char *apvt_mode_str(apvt_mode mode);

/* Integrity flag bits of apvt_solution.flags. */
#define APVT_FLAG_PDOP_HIGH (1u << 0)       /* PDOP above PVT.max_pdop */
#define APVT_FLAG_VDOP_HIGH (1u << 1)       /* VDOP above PVT.max_vdop */
#define APVT_FLAG_CLOCK_PREDICTED (1u << 2) /* receiver clock predicted, not solved */
#define APVT_FLAG_CLOCK_STALE (1u << 3)     /* clock prediction older than its limit */
#define APVT_FLAG_BARO_AIDED (1u << 4)      /* height constrained by the barometer */
#define APVT_FLAG_BARO_STALE (1u << 5)      /* barometer calibration older than its limit */
#define APVT_FLAG_NO_RAIM (1u << 6)         /* no redundancy: residuals cannot be tested */
#define APVT_FLAG_SAT_EXCLUDED (1u << 7)    /* a satellite was excluded by RAIM */
#define APVT_FLAG_RESIDUAL_FAILED (1u << 8) /* residual (chi-square) test failed */
#define APVT_FLAG_MIRROR_POSSIBLE (1u << 9) /* 2-satellite mirror solution is plausible */
#define APVT_FLAG_TOO_FEW_SATS (1u << 10)   /* fewer satellites than the mode needs */
#define APVT_FLAG_NOT_CONVERGED (1u << 11)  /* iteration limit reached */
#define APVT_FLAG_PL_ABOVE_ALERT (1u << 12) /* HPL above PVT.hal_m or VPL above PVT.val_m */
#define APVT_FLAG_STANDSTILL (1u << 13)     /* filter: receiver found not to have moved */

/* Engine configuration. Fill with apvt_config_default(), then change fields directly or by
 * INI key with apvt_config_set() / apvt_config_load() (keys documented in README.md). */
typedef struct {
  double elevation_mask_deg;   /* PVT.elevation_mask [deg], 0-90, default 10 */
  int use_gps;                 /* PVT.systems contains G */
  int use_bds;                 /* PVT.systems contains C */
  char gps_signals[64];        /* PVT.signal_G: code priority, comma separated */
  char bds_signals[64];        /* PVT.signal_C */
  int iono_klobuchar;          /* PVT.iono_model = klobuchar (1) | none (0) */
  int tropo_saastamoinen;      /* PVT.tropo_model = saastamoinen (1) | none (0) */
  double code_sigma_a_m;       /* PVT.code_sigma_a_m: sigma^2 = a^2 + b^2/sin(el) */
  double code_sigma_b_m;       /* PVT.code_sigma_b_m */
  double max_pdop;             /* PVT.max_pdop, default 6 (the paper's threshold) */
  double max_vdop;             /* PVT.max_vdop, default 6 */
  double max_gdop;             /* PVT.max_gdop, default 30: FULL above it is no solution */
  double chi2_alpha;           /* PVT.chi2_alpha: residual test false-alarm rate, 1e-3 */
  int raim_fde;                /* PVT.raim_fde: single-satellite exclusion, default 1 */
  /* Aiding (clock prediction and barometric altimeter). */
  int aiding;                  /* PVT.aiding: 1 = use clock and barometer aiding (default) */
  int mode;                    /* PVT.mode: apvt_mode to force, or -1 = auto (default) */
  int height_paper_ellipsoid;  /* PVT.height_constraint: geodetic (0, default) | ellipsoid (1) */
  double integrity_risk;       /* PVT.integrity_risk: per fix, default 1e-7 */
  double max_speed_mps;        /* PVT.max_speed_mps: bound for mirror plausibility, 100 */
  char clock_predictor[16];    /* PVT.clock_predictor: auto | endpoint | mean | linear */
  double clock_window_s;       /* PVT.clock_window_s: history of mean / linear, 120 */
  double clock_max_age_s;      /* PVT.clock_max_age_s: older predictions are stale, 3600 */
  char baro_calibration[16];   /* PVT.baro_calibration: follow | last | average */
  double baro_window_s;        /* PVT.baro_window_s: averaging window (average only), 120 */
  double baro_max_age_s;       /* PVT.baro_max_age_s: older calibrations are stale, 3600 */
  double baro_max_sample_age_s; /* PVT.baro_max_sample_age_s: older: no baro; 0: 2 intervals */
  double baro_sensor_above_antenna_m; /* PVT.baro_sensor_above_antenna_m, 0 */
  int range_bias_carry;        /* PVT.range_bias_carry: carry each satellite's residual from the
                                  calibration fixes into aided fixes (default 1) */
  double carrier_smoothing_s;  /* PVT.carrier_smoothing_s: Hatch filter length [s], 600; 0 = off */
  double baro_drift_window_s;  /* PVT.baro_drift_window_s: history of the barometer's weather
                                  drift fit [s], 3600; 0 = off (the paper's constant P0) */
  int clock_aiding;            /* PVT.clock_aiding: predict the receiver clock (default 1); 0 for
                                  a receiver without a stable oscillator */
  int baro_aiding;             /* PVT.baro_aiding: constrain the height by the barometer
                                  (default 1); 0 for a receiver without one */
  double clock_max_sigma_m;    /* PVT.clock_max_sigma_m: predictions less certain (1 sigma,
                                  c x time) are stale, 30: ten pseudorange sigmas */
  double doppler_sigma_mps;    /* PVT.doppler_sigma_mps: range-rate sigma at 45 dB-Hz, 0.1 */
  double missed_detection;     /* PVT.missed_detection: of a single fault, 1e-3 */
  double hal_m;                /* PVT.hal_m: horizontal alert limit, 40 (APV-I) */
  double val_m;                /* PVT.val_m: vertical alert limit, 50 (APV-I) */
  char estimator[16];          /* PVT.estimator: snapshot (default) | filter */
  char dynamics[16];           /* PVT.dynamics (filter): static | pedestrian | vehicle (default) */
  double clock_h0;             /* PVT.clock_h0 (filter): white FM h0 [s]; NaN (default): measured */
  double clock_h_2;            /* PVT.clock_h_2 (filter): random-walk FM h_-2 [1/s]; NaN: measured */
  int standstill;              /* PVT.standstill (filter, pedestrian / vehicle): first try "not
                                  moved since the last epoch" each epoch (default 1) */
} apvt_config;

apvt_status apvt_config_default(apvt_config *cfg);
/* Sets one key ("PVT.elevation_mask") from its text value. */
apvt_status apvt_config_set(apvt_config *cfg, const char *key, const char *value);
/* Loads an INI file of "Role.key=value" lines ('#' and ';' comments, [sections] ignored).
 * On error, err receives "file:line: problem" (may be NULL). */
apvt_status apvt_config_load(apvt_config *cfg, const char *path, char *err, size_t err_len);
/* The check apvt_create applies (and apvt_config_set / _load after each key): every field,
 * text fields NUL-terminated within their arrays, switches 0 or 1, names and modes known,
 * numbers finite and in range. APVT_ERR_CONFIG with err receiving which field and why
 * ("PVT.elevation_mask: -5 is outside 0..90"; err may be NULL). */
apvt_status apvt_config_check(const apvt_config *cfg, char *err, size_t err_len);

/* Broadcast ephemeris as transmitted (GPS LNAV, BDS D1/D2). Times in the system's own time
 * scale and week numbering (GPS or BDT) exactly as broadcast; the engine converts. */
typedef struct {
  uint8_t system; /* apvt_system */
  uint8_t prn;
  uint8_t health;       /* 0 = healthy */
  uint8_t reserved;
  int32_t week;         /* GPS week or BDT week, no rollover */
  double toe_s;         /* seconds of week */
  double toc_s;         /* seconds of week (same week numbering as toe) */
  int32_t toc_week;
  double af0_s, af1_sps, af2_sps2;
  double crs_m, crc_m, cus_rad, cuc_rad, cis_rad, cic_rad;
  double delta_n_radps, m0_rad, e, sqrt_a_sqrtm;
  double omega0_rad, i0_rad, omega_rad, omega_dot_radps, idot_radps;
  double tgd1_s;        /* GPS TGD; BDS TGD1 (B1I) */
  double tgd2_s;        /* BDS TGD2 (B2I); 0 for GPS */
  int32_t iode, iodc;
  double ura_m;
  double fit_interval_h; /* 0 = default (4 h GPS) */
  double transmit_s;     /* transmission time of the message, seconds of `week` (negative:
                            before the week starts); NaN = unknown. Ties between records as
                            close to an epoch prefer the latest one already transmitted. */
} apvt_ephemeris;

typedef struct {
  uint8_t system; /* apvt_system */
  uint8_t prn;
  char code[4];           /* RINEX code, NUL terminated: "C1C", "C2I", "C6I" */
  double pseudorange_m;   /* NaN = absent */
  double carrier_cycles;  /* NaN = absent; smooths the code and tells the barometer the
                             receiver is still (PVT.carrier_smoothing_s, baro_drift_window_s) */
  double doppler_hz;      /* NaN = absent */
  double cn0_dbhz;        /* NaN = absent */
  uint8_t lli;
} apvt_observation;

typedef struct {
  int32_t week;  /* GPS week of the receiver time tag, no rollover (0-65535) */
  double tow_s;  /* GPS seconds of week */
  uint32_t n_obs;
  apvt_observation obs[APVT_MAX_OBS];
} apvt_obs_epoch;

typedef struct {
  int32_t week;
  double tow_s;
  uint8_t mode;   /* apvt_mode */
  uint8_t valid;  /* 1 only when nothing in flags says the fix should not be trusted */
  uint16_t n_sats;
  uint32_t flags; /* APVT_FLAG_* */
  double ecef_m[3];
  double lat_deg, lon_deg, height_m; /* WGS-84, ellipsoidal height */
  double clock_bias_m;               /* receiver clock x c against the first system used */
  double isb_m;                      /* BDS - GPS receiver clock x c (both systems used) */
  double gdop, pdop, hdop, vdop, tdop;
  double covariance_ecef_m2[9];      /* row-major 3x3 position covariance */
  double chi2;                       /* weighted residual sum of squares */
  int32_t dof;                       /* redundancy: rows (satellites, aiding) minus unknowns */
  double hpl_m, vpl_m;               /* protection levels at PVT.integrity_risk */
  double clock_age_s;                /* age of the clock prediction used (NaN: clock solved) */
  double baro_age_s;                 /* age of the barometer calibration used (NaN: unused) */
  double baro_height_m;              /* barometric antenna height used (NaN: unused) */
  double velocity_ecef_mps[3];       /* antenna velocity, ECEF [m/s] (NaN: not solved) */
  double clock_drift_mps;            /* receiver clock drift x c [m/s] (NaN: not solved) */
  double velocity_covariance_ecef_m2ps2[9]; /* row-major 3x3 ECEF [m^2/s^2] */
  double clock_drift_sigma_mps;      /* 1-sigma of clock_drift_mps */
} apvt_solution;

typedef struct apvt_engine apvt_engine;

/* cfg may be NULL for defaults. A configuration apvt_config_check() refuses is
 * APVT_ERR_CONFIG (no engine); that call says which field and why. */
apvt_status apvt_create(const apvt_config *cfg, apvt_engine **out);
void apvt_destroy(apvt_engine *engine);

apvt_status apvt_add_ephemeris(apvt_engine *engine, const apvt_ephemeris *eph);
/* Klobuchar parameters for a system (APVT_SYS_GPS or APVT_SYS_BDS), as broadcast. The system
 * is an int holding an apvt_system value, as the structs' uint8_t fields hold it: any other
 * value is APVT_ERR_ARGUMENT (an enum parameter would make such a value undefined behaviour
 * on the C++ side before it could be checked). */
apvt_status apvt_set_klobuchar(apvt_engine *engine, int32_t system, const double alpha[4],
                               const double beta[4]);

/* One barometer sample (time in GPS week / seconds of week, pressure [Pa], temperature [K];
 * NaN temperature: 288.15 K is assumed by the altimeter's conditioner). Samples must be in
 * time order; the conditioner's rejections (NaN or out-of-range values, spikes, stale or
 * out-of-order samples) return APVT_ERR_REJECTED and leave the accepted ones untouched.
 * APVT_ERR_ARGUMENT is a bad call: NULL engine, a time tag outside its week or a week outside
 * 0-65535. */
apvt_status apvt_add_baro_sample(apvt_engine *engine, int32_t week, double tow_s,
                                 double pressure_pa, double temperature_k);

/* Surface meteorology at the antenna for the troposphere model (Saastamoinen) from now on:
 * a barometer at the antenna, or a met station beside it. NaN = the standard atmosphere for
 * that quantity (all NaN: back to it entirely). Values outside 30-110 kPa, 180-340 K or
 * 0-100 % return APVT_ERR_ARGUMENT and change nothing. */
apvt_status apvt_set_surface_met(apvt_engine *engine, double pressure_pa, double temperature_k,
                                 double humidity_pct);

/* Solves one epoch. Epochs must arrive in time order (APVT_ERR_OUT_OF_ORDER otherwise, and
 * the engine state is unchanged). Several signals of one satellite are welcome (the code
 * priority of PVT.signal_* picks one); the same (satellite, signal) twice is
 * APVT_ERR_ARGUMENT, state unchanged. The solution is filled on success and on a solver
 * failure (mode NONE, flags saying why). */
apvt_status apvt_solve(apvt_engine *engine, const apvt_obs_epoch *epoch, apvt_solution *sol);

/* A satellite: system (apvt_system) and number. */
typedef struct {
  uint8_t system;
  uint8_t prn;
} apvt_sat;

/* The satellites the last apvt_solve() on this engine used (after the mask and any RAIM
 * exclusion): apvt_solution has only their count, to stay fixed-size. Writes at most max
 * entries to out (may be NULL when max is 0) and returns the number used, which may exceed
 * max. 0 before the first solve. */
uint32_t apvt_last_sats_used(const apvt_engine *engine, apvt_sat *out, uint32_t max);

/* A satellite of the last epoch as the solver saw it: every satellite of a system in use that
 * the epoch had a signal for, used or not (NMEA GSV, sky plots). */
typedef struct {
  uint8_t system;
  uint8_t prn;
  uint8_t used;          /* in the fix */
  uint8_t reserved;
  double azimuth_deg;    /* from north, clockwise; NaN without an ephemeris */
  double elevation_deg;  /* NaN without an ephemeris */
  double cn0_dbhz;       /* of the signal used; NaN when not measured */
  double residual_m;     /* post-fit; NaN when not used */
} apvt_sat_info;

/* The satellites of the last apvt_solve(): writes at most max entries (out may be NULL when
 * max is 0) and returns how many there are. */
uint32_t apvt_last_sat_info(const apvt_engine *engine, apvt_sat_info *out, uint32_t max);

/* What the aiding is doing, for logs and status messages: which clock predictor the noise
 * identification chose and why, how much open-sky history calibrated it, and what the
 * barometer and the carrier smoothing have seen. Counters are since apvt_create. */
typedef struct {
  char clock_predictor[16]; /* in use: "endpoint", "mean", "linear" */
  char clock_noise[24];     /* identified noise type ("white PM", ...; "unknown" before) */
  double clock_b1;          /* Barnes B1 it was identified from (NaN before) */
  int64_t clock_jumps;      /* receiver clock steps detected and re-anchored */
  int64_t calibrations;     /* trusted fixes that fed the clock and the barometer */
  int64_t baro_accepted;    /* barometer samples accepted */
  int64_t baro_rejected;    /* ... and rejected (spike, stale, NaN, range, order) */
  double baro_drift_mps;    /* weather drift of the barometric height in use [m/s]; 0 none */
  int64_t smoothing_restarts; /* carrier-smoothing filters restarted on a slip or gap */
} apvt_aiding_info;

apvt_status apvt_aiding_status(const apvt_engine *engine, apvt_aiding_info *out);

#ifdef __cplusplus
}
#endif

#endif /* APVT_APVT_H */
