// The C API's exception boundary: allocation failures and internal exceptions come back as
// status codes from every entry, never as an exception through the C caller (which would
// terminate this program). Allocation failures are real ones, from an operator new that
// fails on request; other exceptions come from the API's fault hook.
#include <atomic>
#include <cstdlib>
#include <new>
#include <stdexcept>

#include "api/guard.hpp"
#include "cmocka_wrap.hpp"

// Armed with n >= 0: the allocation after n more succeeds fails with std::bad_alloc.
static std::atomic<long> g_fail_after{-1};

void *operator new(std::size_t n) {
  if (g_fail_after.load() >= 0 && g_fail_after.fetch_sub(1) == 0) throw std::bad_alloc();
  if (void *p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void *p) noexcept { std::free(p); }
void operator delete(void *p, std::size_t) noexcept { std::free(p); }

static apvt_ephemeris good_ephemeris() {
  apvt_ephemeris e;
  std::memset(&e, 0, sizeof e);
  e.system = APVT_SYS_GPS;
  e.prn = 5;
  e.week = e.toc_week = 2111;
  e.toe_s = e.toc_s = 345600.0;
  e.sqrt_a_sqrtm = 5153.6;
  e.e = 0.01;
  e.i0_rad = 0.96;
  e.ura_m = 2.0;
  e.transmit_s = NAN;
  return e;
}

static void test_create_out_of_memory(void **) {
  // Every allocation apvt_create makes, failed in turn: each gives NO_MEMORY and no engine,
  // until there are enough to succeed.
  apvt_config cfg;
  assert_int_equal(apvt_config_default(&cfg), APVT_OK);
  bool created = false;
  for (long k = 0; k < 100000 && !created; ++k) {
    apvt_engine *eng = reinterpret_cast<apvt_engine *>(&cfg);  // must be overwritten
    g_fail_after = k;
    const apvt_status st = apvt_create(&cfg, &eng);
    g_fail_after = -1;
    if (st == APVT_OK) {
      assert_non_null(eng);
      apvt_destroy(eng);
      created = true;
    } else {
      assert_int_equal(st, APVT_ERR_NO_MEMORY);
      assert_null(eng);
    }
  }
  assert_true(created);
}

static void test_calls_out_of_memory(void **) {
  apvt_engine *eng = nullptr;
  assert_int_equal(apvt_create(nullptr, &eng), APVT_OK);
  const apvt_ephemeris e = good_ephemeris();
  g_fail_after = 0;
  const apvt_status st = apvt_add_ephemeris(eng, &e);
  g_fail_after = -1;
  assert_int_equal(st, APVT_ERR_NO_MEMORY);
  // The handle stays usable.
  assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_OK);
  static apvt_obs_epoch ep;
  std::memset(&ep, 0, sizeof ep);
  ep.week = 2111;
  ep.tow_s = 345600.0;
  ep.n_obs = 1;
  ep.obs[0].system = APVT_SYS_GPS;
  ep.obs[0].prn = 5;
  std::strcpy(ep.obs[0].code, "C1C");
  ep.obs[0].pseudorange_m = 2.1e7;
  ep.obs[0].carrier_cycles = ep.obs[0].doppler_hz = ep.obs[0].cn0_dbhz = NAN;
  apvt_solution sol;
  g_fail_after = 0;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_NO_MEMORY);
  g_fail_after = -1;
  ep.tow_s += 1;
  assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_TOO_FEW_SATS);
  apvt_config c;
  apvt_config_default(&c);
  g_fail_after = 0;
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "15"), APVT_ERR_NO_MEMORY);
  g_fail_after = -1;
  apvt_destroy(eng);
}

static void throw_logic_error(const char *) { throw std::logic_error("injected"); }
static void throw_int(const char *) { throw 42; }

static void test_internal_errors(void **) {
  apvt_engine *eng = nullptr;
  assert_int_equal(apvt_create(nullptr, &eng), APVT_OK);
  const apvt_ephemeris e = good_ephemeris();
  const double alpha[4] = {1e-8, 0, 0, 0}, beta[4] = {9e4, 0, 0, 0};
  static apvt_obs_epoch ep;
  std::memset(&ep, 0, sizeof ep);
  ep.week = 2111;
  ep.tow_s = 345600.0;
  apvt_solution sol;
  apvt_aiding_info ai;
  apvt_config c;
  apvt_config_default(&c);
  for (void (*hook)(const char *) : {throw_logic_error, throw_int}) {
    apvt::api_fault_hook = hook;
    apvt_engine *other = nullptr;
    assert_int_equal(apvt_create(nullptr, &other), APVT_ERR_INTERNAL);
    assert_null(other);
    assert_int_equal(apvt_add_ephemeris(eng, &e), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_set_klobuchar(eng, APVT_SYS_GPS, alpha, beta), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_solve(eng, &ep, &sol), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_aiding_status(eng, &ai), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_add_baro_sample(eng, 2111, 345600.0, 101325.0, 288.0),
                     APVT_ERR_INTERNAL);
    assert_int_equal(apvt_set_surface_met(eng, 101325.0, 288.0, 50.0), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_config_default(&c), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "15"), APVT_ERR_INTERNAL);
    assert_int_equal(apvt_config_load(&c, "/nonexistent.ini", nullptr, 0), APVT_ERR_INTERNAL);
    apvt::api_fault_hook = nullptr;
  }
  assert_string_equal(apvt_status_str(APVT_ERR_INTERNAL),
                      "internal error (a bug; destroy and recreate the engine)");
  assert_string_equal(apvt_status_str(APVT_ERR_NO_MEMORY), "out of memory");
  apvt_destroy(eng);
}

static void test_rejected_is_not_argument(void **) {
  // A barometer sample the conditioner declines is data (REJECTED); a malformed call is
  // ARGUMENT.
  apvt_engine *eng = nullptr;
  assert_int_equal(apvt_create(nullptr, &eng), APVT_OK);
  for (int i = 0; i < 4; ++i)
    assert_int_equal(apvt_add_baro_sample(eng, 2111, 345600.0 + i, 101325.0 - i, 288.0), APVT_OK);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345604.0, NAN, 288.0), APVT_ERR_REJECTED);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345604.0, 5.0, 288.0), APVT_ERR_REJECTED);
  // 2 kPa (~170 m) in one second: a spike.
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345604.0, 99325.0, 288.0), APVT_ERR_REJECTED);
  // Older than the last accepted: out of order.
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345599.0, 101325.0, 288.0),
                   APVT_ERR_REJECTED);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, 345605.0, 101321.0, 288.0), APVT_OK);
  assert_int_equal(apvt_add_baro_sample(nullptr, 2111, 345606.0, 101321.0, 288.0),
                   APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_add_baro_sample(eng, 2111, NAN, 101321.0, 288.0), APVT_ERR_ARGUMENT);
  apvt_aiding_info ai;
  assert_int_equal(apvt_aiding_status(eng, &ai), APVT_OK);
  assert_int_equal(ai.baro_rejected, 4);
  assert_int_equal(ai.baro_accepted, 5);
  apvt_destroy(eng);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_create_out_of_memory),
      cmocka_unit_test(test_calls_out_of_memory),
      cmocka_unit_test(test_internal_errors),
      cmocka_unit_test(test_rejected_is_not_argument),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
