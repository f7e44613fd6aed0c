/* A C consumer of libapvt: compiled as C, including nothing of the project but <apvt/apvt.h>,
 * linked against the shared library. It does real work through the C API only: configuration
 * (defaults, keys, file errors), status texts, input validation, and a solve of real USNO
 * epochs whose positions must equal the offline path's (the fixture's full-precision
 * solutions, 1e-6 m) and apvt-solve's CSV (to its 0.1 mm print resolution). The fixture is
 * written at test time by make_capi_fixture from the real files. */
#include <apvt/apvt.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
/* After setjmp.h, stdarg.h and stddef.h, which it needs. */
#include <cmocka.h>

/* Same layout as in make_capi_fixture.cpp (fixture format "APVTFIX2"). Each ephemeris comes
 * with the GPS time from which a receiver has it (its transmission), in that order. */
typedef struct {
  char magic[8];
  uint32_t n_ephemerides, n_epochs;
  double alpha[4], beta[4];
} fixture_header;
typedef struct {
  int32_t week, reserved;
  double tow_s;
} known_at;
typedef struct {
  int32_t week, mode, n_sats, reserved;
  double tow_s, ecef_m[3];
} ref_solution;

static void assert_close(double a, double b, double tol, const char *what, int line) {
  if (!(fabs(a - b) <= tol)) {
    print_error("%s = %.9f, expected %.9f +- %g\n", what, a, b, tol);
    _fail(__FILE__, line);
  }
}
#define assert_close(a, b, tol) assert_close((a), (b), (tol), #a, __LINE__)

static const char *env_or(const char *name, const char *fallback) {
  const char *v = getenv(name);
  return v ? v : fallback;
}

static void config_default_set_load(void **state) {
  (void)state;
  apvt_config c;
  char err[256] = "";
  char path[512];
  FILE *f;
  assert_int_equal(apvt_config_default(&c), APVT_OK);
  assert_close(c.elevation_mask_deg, 10.0, 0);
  assert_close(c.max_pdop, 6.0, 0);
  assert_int_equal(c.use_gps && c.use_bds, 1);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "15"), APVT_OK);
  assert_close(c.elevation_mask_deg, 15.0, 0);
  assert_int_equal(apvt_config_set(&c, "PVT.systems", "G"), APVT_OK);
  assert_int_equal(c.use_bds, 0);
  assert_int_equal(apvt_config_set(&c, "PVT.no_such_key", "1"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "ninety"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.systems", "X"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(NULL, "PVT.systems", "G"), APVT_ERR_ARGUMENT);
  assert_close(c.elevation_mask_deg, 15.0, 0); /* a refused value changes nothing */

  assert_int_equal(apvt_config_load(&c, "/nonexistent/receiver.ini", err, sizeof err),
                   APVT_ERR_FILE);
  assert_non_null(strstr(err, "/nonexistent/receiver.ini:0:"));
  snprintf(path, sizeof path, "%s/capi_test.ini", env_or("APVT_CAPI_DIR", "."));
  f = fopen(path, "w");
  assert_non_null(f);
  fputs("# receiver\nPVT.elevation_mask=5\nPVT.max_pdop=banana\n", f);
  fclose(f);
  assert_int_equal(apvt_config_load(&c, path, err, sizeof err), APVT_ERR_CONFIG);
  assert_non_null(strstr(err, ":3: "));
  assert_non_null(strstr(err, "PVT.max_pdop=banana"));
}

static void status_and_mode_strings(void **state) {
  int s;
  (void)state;
  for (s = 0; s < APVT_STATUS_COUNT; ++s) {
    const char *t = apvt_status_str((apvt_status)s);
    assert_non_null(t);
    assert_true(strlen(t) > 0);
  }
  assert_string_equal(apvt_status_str(APVT_OK), "ok");
  assert_string_equal(apvt_status_str((apvt_status)999), "unknown status");
  assert_string_equal(apvt_mode_str(APVT_MODE_FULL), "FULL");
  assert_string_equal(apvt_mode_str(APVT_MODE_CLOCK_BARO), "CLOCK_BARO");
}

static apvt_ephemeris good_ephemeris(void) {
  apvt_ephemeris e;
  memset(&e, 0, sizeof e);
  e.system = APVT_SYS_GPS;
  e.prn = 5;
  e.week = 2111;
  e.toc_week = 2111;
  e.toe_s = e.toc_s = 345600.0;
  e.sqrt_a_sqrtm = 5153.6;
  e.e = 0.01;
  e.i0_rad = 0.96;
  e.ura_m = 2.0;
  return e;
}

static void input_validation(void **state) {
  apvt_engine *eng = NULL;
  apvt_ephemeris e = good_ephemeris();
  const double alpha[4] = {1e-8, 0, 0, 0}, beta[4] = {9e4, 0, 0, 0};
  double bad_alpha[4] = {1e-8, 0, 0, 0};
  static apvt_obs_epoch ep;
  apvt_solution sol;
  (void)state;
  assert_int_equal(apvt_create(NULL, NULL), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_create(NULL, &eng), APVT_OK); /* NULL config: defaults */
  assert_non_null(eng);

  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_OK);
  e.sqrt_a_sqrtm = NAN;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e = good_ephemeris();
  e.prn = 0;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e = good_ephemeris();
  e.e = 1.5;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e = good_ephemeris();
  e.transmit_s = INFINITY; /* NaN means unknown; infinity is an error */
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e.transmit_s = NAN;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_OK);
  /* Finite but outside any week near the record's (found by fuzz_lcm_ephemeris: the week
   * number overflowed), and weeks no receiver will see. */
  e.transmit_s = 1e260;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e.transmit_s = -2.0 * 604800.0;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e = good_ephemeris();
  e.week = 2147483647;
  e.toc_week = 2147483647;
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  e = good_ephemeris();
  {
    /* Every number of the record: NaN or infinity is refused, except where NaN has a meaning
     * (transmission time and URA unknown, fit interval default), and there infinity is. */
    static const size_t fields[] = {
        offsetof(apvt_ephemeris, toe_s),        offsetof(apvt_ephemeris, toc_s),
        offsetof(apvt_ephemeris, af0_s),        offsetof(apvt_ephemeris, af1_sps),
        offsetof(apvt_ephemeris, af2_sps2),     offsetof(apvt_ephemeris, crs_m),
        offsetof(apvt_ephemeris, crc_m),        offsetof(apvt_ephemeris, cus_rad),
        offsetof(apvt_ephemeris, cuc_rad),      offsetof(apvt_ephemeris, cis_rad),
        offsetof(apvt_ephemeris, cic_rad),      offsetof(apvt_ephemeris, delta_n_radps),
        offsetof(apvt_ephemeris, m0_rad),       offsetof(apvt_ephemeris, e),
        offsetof(apvt_ephemeris, sqrt_a_sqrtm), offsetof(apvt_ephemeris, omega0_rad),
        offsetof(apvt_ephemeris, i0_rad),       offsetof(apvt_ephemeris, omega_rad),
        offsetof(apvt_ephemeris, omega_dot_radps), offsetof(apvt_ephemeris, idot_radps),
        offsetof(apvt_ephemeris, tgd1_s),       offsetof(apvt_ephemeris, tgd2_s)};
    static const size_t nan_ok[] = {offsetof(apvt_ephemeris, transmit_s),
                                    offsetof(apvt_ephemeris, ura_m),
                                    offsetof(apvt_ephemeris, fit_interval_h)};
    size_t i;
    for (i = 0; i < sizeof fields / sizeof fields[0]; ++i) {
      e = good_ephemeris();
      *(double *)((char *)&e + fields[i]) = NAN;
      assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
      *(double *)((char *)&e + fields[i]) = -INFINITY;
      assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
    }
    for (i = 0; i < sizeof nan_ok / sizeof nan_ok[0]; ++i) {
      e = good_ephemeris();
      *(double *)((char *)&e + nan_ok[i]) = NAN;
      assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_OK);
      *(double *)((char *)&e + nan_ok[i]) = INFINITY;
      assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
    }
    e = good_ephemeris();
    e.fit_interval_h = -4.0;
    assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
    e = good_ephemeris();
    e.week = e.toc_week = -1;
    assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
    e = good_ephemeris();
    e.toc_week = e.week + 3; /* clock and orbit of one upload, three weeks apart */
    assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  }
  e = good_ephemeris();
  e.system = APVT_SYS_GAL; /* not solved yet: refused, not misread */
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_add_ephemeris(eng, NULL), APVT_ERR_ARGUMENT);

  assert_int_equal(apvt_set_klobuchar(eng, APVT_SYS_GPS, alpha, beta), APVT_OK);
  bad_alpha[2] = INFINITY;
  assert_int_equal(apvt_set_klobuchar(eng, APVT_SYS_GPS, bad_alpha, beta), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_set_klobuchar(eng, APVT_SYS_GLO, alpha, beta), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_set_klobuchar(eng, 200, alpha, beta), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_set_klobuchar(eng, -1, alpha, beta), APVT_ERR_ARGUMENT);

  /* Samples the conditioner declines are data (REJECTED); a bad time tag is a bad call. */
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345600.0, NAN, 288.0), APVT_ERR_REJECTED);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345600.0, 5.0, 288.0), APVT_ERR_REJECTED);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, NAN, 101325.0, 288.0), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345600.0, 101325.0, NAN), APVT_OK);
  /* Weeks no receiver will see (found by fuzz_solve: the week difference overflowed). */
  assert_int_equal(apvt_add_baro_sample(eng, INT32_MIN, 345601.0, 101325.0, 288.0),
                   APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_add_baro_sample(eng, -1, 345601.0, 101325.0, 288.0), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_add_baro_sample(eng, 65536, 345601.0, 101325.0, 288.0),
                   APVT_ERR_ARGUMENT);

  memset(&ep, 0, sizeof ep);
  ep.week = 2111;
  ep.tow_s = NAN;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_ARGUMENT);
  ep.tow_s = 604800.0;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_ARGUMENT);
  ep.tow_s = 345600.0;
  ep.week = INT32_MIN;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_ARGUMENT);
  ep.week = 65536;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_ARGUMENT);
  ep.week = 2111;
  ep.n_obs = APVT_MAX_OBS + 1;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_solve(eng, NULL, &sol), APVT_ERR_ARGUMENT);
  /* No satellites: a solver failure, reported and filled, not an argument error. */
  ep.n_obs = 0;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_TOO_FEW_SATS);
  assert_int_equal(sol.mode, APVT_MODE_NONE);
  assert_true((sol.flags & APVT_FLAG_TOO_FEW_SATS) != 0);
  assert_int_equal(apvt_last_sats_used(eng, NULL, 0), 0);
  {
    apvt_aiding_info ai;
    assert_int_equal(apvt_aiding_status(NULL, &ai), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_aiding_status(eng, NULL), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_aiding_status(eng, &ai), APVT_OK);
    assert_int_equal(ai.calibrations, 0); /* nothing solved yet */
  }
  /* The same time again: out of order. */
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_OUT_OF_ORDER);
  apvt_destroy(eng);
  apvt_destroy(NULL);
}

/* One row of apvt-solve's CSV: week, tow, x, y, z (empty without a fix), mode, n_sats. */
typedef struct {
  int week;
  double tow_s, x, y, z;
  char mode[16];
  int n_sats;
} csv_row;

static int read_csv_row(FILE *f, csv_row *r) {
  char line[4096];
  char *fields[32];
  int n = 0;
  char *p;
  if (!fgets(line, sizeof line, f)) return 0;
  p = line;
  while (n < 32) {
    char *comma = strchr(p, ',');
    fields[n++] = p;
    if (!comma) break;
    *comma = 0;
    p = comma + 1;
  }
  if (n < 11) return 0;
  r->week = atoi(fields[0]);
  r->tow_s = atof(fields[1]);
  r->x = *fields[2] ? atof(fields[2]) : NAN;
  r->y = *fields[3] ? atof(fields[3]) : NAN;
  r->z = *fields[4] ? atof(fields[4]) : NAN;
  snprintf(r->mode, sizeof r->mode, "%s", fields[9]);
  r->n_sats = atoi(fields[10]);
  return 1;
}

/* The fixture: header, ephemerides, then epochs each followed by its reference solution. */
typedef struct {
  fixture_header h;
  apvt_ephemeris *eph;
  known_at *known;
  apvt_obs_epoch *epochs;
  ref_solution *refs;
} fixture;

static void read_fixture(const char *path, fixture *fx) {
  FILE *f = fopen(path, "rb");
  uint32_t i;
  assert_non_null(f);
  assert_int_equal(fread(&fx->h, sizeof fx->h, 1, f), 1);
  assert_memory_equal(fx->h.magic, "APVTFIX2", 8);
  fx->eph = malloc(fx->h.n_ephemerides * sizeof *fx->eph);
  fx->known = malloc(fx->h.n_ephemerides * sizeof *fx->known);
  fx->epochs = malloc(fx->h.n_epochs * sizeof *fx->epochs);
  fx->refs = malloc(fx->h.n_epochs * sizeof *fx->refs);
  assert_true(fx->eph && fx->known && fx->epochs && fx->refs);
  for (i = 0; i < fx->h.n_ephemerides; ++i) {
    assert_int_equal(fread(&fx->eph[i], sizeof fx->eph[i], 1, f), 1);
    assert_int_equal(fread(&fx->known[i], sizeof fx->known[i], 1, f), 1);
  }
  for (i = 0; i < fx->h.n_epochs; ++i) {
    assert_int_equal(fread(&fx->epochs[i], sizeof fx->epochs[i], 1, f), 1);
    assert_int_equal(fread(&fx->refs[i], sizeof fx->refs[i], 1, f), 1);
  }
  fclose(f);
}

/* Adds the ephemerides known by (week, tow_s) from *next on; returns the new *next. */
static uint32_t add_known(apvt_engine *eng, const fixture *fx, uint32_t next, int32_t week,
                          double tow_s) {
  for (; next < fx->h.n_ephemerides; ++next) {
    const known_at *k = &fx->known[next];
    if ((k->week - week) * 604800.0 + (k->tow_s - tow_s) > 0) break;
    assert_int_equal(apvt_add_ephemeris(eng, &fx->eph[next]), APVT_OK);
  }
  return next;
}

/* An engine with the day's ionosphere and every ephemeris (all = 1) or none yet. */
static apvt_engine *engine_with(const fixture *fx, int all) {
  apvt_config cfg;
  apvt_engine *eng = NULL;
  apvt_config_default(&cfg);
  assert_int_equal(apvt_config_set(&cfg, "PVT.systems", "G"), APVT_OK);
  assert_int_equal(apvt_create(&cfg, &eng), APVT_OK);
  assert_int_equal(apvt_set_klobuchar(eng, APVT_SYS_GPS, fx->h.alpha, fx->h.beta), APVT_OK);
  if (all) add_known(eng, fx, 0, 1 << 30, 0.0);
  return eng;
}
#define engine_from(fx) engine_with((fx), 1)

static void solve_real_epochs(void **state) {
  const char *dir = env_or("APVT_CAPI_DIR", ".");
  char path[512], line[4096];
  FILE *fc;
  fixture fx;
  apvt_engine *eng;
  apvt_solution sol;
  apvt_sat sats[APVT_MAX_OBS];
  uint32_t i, next_eph = 0;
  int fixes = 0;
  double worst_ref = 0, worst_csv = 0;
  (void)state;

  snprintf(path, sizeof path, "%s/usno.fixture", dir);
  read_fixture(path, &fx);
  snprintf(path, sizeof path, "%s/usno_solve.csv", dir);
  fc = fopen(path, "r");
  assert_non_null(fc);
  assert_non_null(fgets(line, sizeof line, fc)); /* header */
  /* Each ephemeris reaches the engine from its transmission on, as apvt-solve feeds it. */
  eng = engine_with(&fx, 0);

  for (i = 0; i < fx.h.n_epochs; ++i) {
    csv_row row;
    apvt_status st;
    next_eph = add_known(eng, &fx, next_eph, fx.epochs[i].week, fx.epochs[i].tow_s);
    st = apvt_solve(eng, &fx.epochs[i], &sol);
    int k;
    assert_true(read_csv_row(fc, &row));
    assert_int_equal(row.week, sol.week);
    assert_close(row.tow_s, sol.tow_s, 1e-3);
    assert_int_equal(sol.mode, fx.refs[i].mode);
    assert_int_equal(sol.n_sats, fx.refs[i].n_sats);
    assert_string_equal(row.mode, apvt_mode_str((apvt_mode)sol.mode));
    assert_int_equal(row.n_sats, sol.n_sats);
    assert_int_equal(apvt_last_sats_used(eng, sats, APVT_MAX_OBS), sol.n_sats);
    if (sol.mode == APVT_MODE_NONE) continue;
    assert_int_equal(st, APVT_OK);
    assert_int_equal(sats[0].system, APVT_SYS_GPS);
    ++fixes;
    for (k = 0; k < 3; ++k) {
      const double d = fabs(sol.ecef_m[k] - fx.refs[i].ecef_m[k]);
      assert_close(sol.ecef_m[k], fx.refs[i].ecef_m[k], 1e-6);
      if (d > worst_ref) worst_ref = d;
    }
    /* apvt-solve prints 4 decimals: equal within half a unit of the last digit. */
    assert_close(sol.ecef_m[0], row.x, 0.51e-4);
    assert_close(sol.ecef_m[1], row.y, 0.51e-4);
    assert_close(sol.ecef_m[2], row.z, 0.51e-4);
    if (fabs(sol.ecef_m[2] - row.z) > worst_csv) worst_csv = fabs(sol.ecef_m[2] - row.z);
    assert_true(fabs(sol.lat_deg - 38.92) < 0.01 && fabs(sol.height_m) < 100);
    /* The station stands still: Doppler velocity within 0.2 m/s of zero (its noise here is
     * about 1 cm/s), with a drift and sigmas. */
    for (k = 0; k < 3; ++k) assert_true(fabs(sol.velocity_ecef_mps[k]) < 0.2);
    assert_true(isfinite(sol.clock_drift_mps) && sol.clock_drift_sigma_mps > 0);
    assert_true(sol.velocity_covariance_ecef_m2ps2[0] > 0 && sol.velocity_covariance_ecef_m2ps2[8] > 0);
    /* Out of order in the middle: refused, and the next epochs solve as if it never came. */
    if (i == 10) assert_int_equal(apvt_solve(eng, &fx.epochs[5], &sol), APVT_ERR_OUT_OF_ORDER);
  }
  fclose(fc);
  {
    /* Every FULL fix of open sky calibrated the aiding; a predictor was chosen. */
    apvt_aiding_info ai;
    assert_int_equal(apvt_aiding_status(eng, &ai), APVT_OK);
    assert_true(ai.calibrations > 0 && ai.calibrations <= fixes);
    assert_true(strcmp(ai.clock_predictor, "endpoint") == 0 ||
                strcmp(ai.clock_predictor, "mean") == 0 ||
                strcmp(ai.clock_predictor, "linear") == 0);
  }
  apvt_destroy(eng);
  assert_true(fixes > (int)fx.h.n_epochs * 9 / 10);
  print_message(
      "%d of %u epochs fixed through the C API; largest difference %.2g m to the "
      "offline path, %.2g m to apvt-solve's CSV (4 decimals)\n",
      fixes, fx.h.n_epochs, worst_ref, worst_csv);

  /* A NaN pseudorange is an absent measurement: that satellite is left out, the epoch solved. */
  {
    apvt_obs_epoch *ep = &fx.epochs[0];
    uint32_t j, n_first;
    eng = engine_from(&fx);
    assert_int_equal(apvt_last_sats_used(eng, NULL, 0), 0);
    assert_int_equal(apvt_solve(eng, ep, &sol), APVT_OK);
    n_first = apvt_last_sats_used(eng, sats, APVT_MAX_OBS);
    assert_true(n_first >= 5);
    apvt_destroy(eng);
    for (j = 0; j < ep->n_obs; ++j)
      if (ep->obs[j].system == sats[0].system && ep->obs[j].prn == sats[0].prn)
        ep->obs[j].pseudorange_m = NAN;
    eng = engine_from(&fx);
    assert_int_equal(apvt_solve(eng, ep, &sol), APVT_OK);
    assert_int_equal(sol.n_sats, n_first - 1);
    for (j = 0; j < apvt_last_sats_used(eng, sats + 1, APVT_MAX_OBS - 1); ++j)
      assert_false(sats[1 + j].system == sats[0].system && sats[1 + j].prn == sats[0].prn);
    apvt_destroy(eng);
  }
  /* The same satellite and signal twice: refused as a whole, and the engine still takes the
   * epoch once it is repaired. */
  {
    apvt_obs_epoch *ep = &fx.epochs[2];
    const uint32_t n = ep->n_obs;
    eng = engine_from(&fx);
    ep->obs[n] = ep->obs[0];
    ep->n_obs = n + 1;
    assert_int_equal(apvt_solve(eng, ep, &sol), APVT_ERR_ARGUMENT);
    ep->n_obs = n;
    assert_int_equal(apvt_solve(eng, ep, &sol), APVT_OK);
    apvt_destroy(eng);
  }
  /* Surface meteorology for the troposphere: checked, and it moves the fix by the change of
   * the Saastamoinen delay (USNO that morning: 1006.9 hPa, -5.9 C, 89 %, against the standard
   * atmosphere's 15 C and 70 %: some 8 cm less zenith wet delay, centimetres to decimetres in
   * height); all NaN is the standard atmosphere exactly. */
  {
    const apvt_obs_epoch *ep = &fx.epochs[1];
    apvt_solution s0, s1, s2;
    eng = engine_from(&fx);
    assert_int_equal(apvt_set_surface_met(NULL, 100e3, 280.0, 50.0), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_set_surface_met(eng, 5e3, 280.0, 50.0), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_set_surface_met(eng, 100e3, 400.0, 50.0), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_set_surface_met(eng, 100e3, 280.0, 120.0), APVT_ERR_ARGUMENT);
    assert_int_equal(apvt_solve(eng, ep, &s0), APVT_OK); /* rejected calls changed nothing */
    apvt_destroy(eng);
    eng = engine_from(&fx);
    assert_int_equal(apvt_set_surface_met(eng, 100690.0, 267.25, 89.0), APVT_OK);
    assert_int_equal(apvt_solve(eng, ep, &s1), APVT_OK);
    apvt_destroy(eng);
    eng = engine_from(&fx);
    assert_int_equal(apvt_set_surface_met(eng, NAN, NAN, NAN), APVT_OK);
    assert_int_equal(apvt_solve(eng, ep, &s2), APVT_OK);
    apvt_destroy(eng);
    assert_close(s2.height_m, s0.height_m, 1e-9); /* all NaN: the standard atmosphere */
    assert_true(fabs(s1.height_m - s0.height_m) > 0.01 && fabs(s1.height_m - s0.height_m) < 1.0);
    print_message("surface met moved the height by %.3f m\n", s1.height_m - s0.height_m);
  }
  free(fx.eph);
  free(fx.known);
  free(fx.epochs);
  free(fx.refs);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(config_default_set_load),
      cmocka_unit_test(status_and_mode_strings),
      cmocka_unit_test(input_validation),
      cmocka_unit_test(solve_real_epochs),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
