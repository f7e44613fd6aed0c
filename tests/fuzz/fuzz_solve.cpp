// The engine through the C API with arbitrary epoch structs: an engine loaded with the real
// ephemerides of the USNO golden input is given a sequence of records read from the input,
// each copied byte for byte into the C struct it stands for (apvt_obs_epoch, its
// apvt_observation array and count included, a barometer sample, surface meteorology, a
// Klobuchar set). Whatever the values, the calls must return a status and, for a fix, a finite
// position. Input layout (make_corpus.cpp writes real epochs in it):
//   byte 0: configuration (bit 0 filter estimator, bit 1 no aiding, bit 2 GPS+BDS,
//           bit 3 no carrier smoothing)
//   then records, a tag byte each: 0 epoch (int32 week, double tow_s, uint32 n_obs, then
//   min(n_obs, APVT_MAX_OBS) raw apvt_observation), 1 baro (int32 week, double tow_s,
//   double pressure_pa, double temperature_k), 2 surface met (3 doubles), 3 Klobuchar
//   (uint8 system, 8 doubles).
#include <cmath>
#include <cstring>
#include <memory>

#include "harness.hpp"

namespace {

struct Bytes {
  const uint8_t *p;
  size_t n;
  template <class T>
  bool take(T &v) {
    if (n < sizeof v) return false;
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    n -= sizeof v;
    return true;
  }
};

constexpr int kMaxRecords = 64;

void check_solution(apvt_status st, const apvt_solution &sol, apvt_engine *engine) {
  if (st < APVT_OK || st >= APVT_STATUS_COUNT)
    apvt_fuzz::finding("apvt_solve: status out of range");
  if (st != APVT_OK) return;
  if (sol.mode > APVT_MODE_CLOCK_BARO) apvt_fuzz::finding("apvt_solve: mode out of range");
  if (sol.mode != APVT_MODE_NONE &&
      !(std::isfinite(sol.ecef_m[0]) && std::isfinite(sol.ecef_m[1]) &&
        std::isfinite(sol.ecef_m[2])))
    apvt_fuzz::finding("apvt_solve: a fix with a non-finite position");
  apvt_sat sats[APVT_MAX_OBS];
  apvt_sat_info view[APVT_MAX_OBS];
  apvt_last_sats_used(engine, sats, APVT_MAX_OBS);
  apvt_last_sat_info(engine, view, APVT_MAX_OBS);
  apvt_aiding_info info;
  apvt_aiding_status(engine, &info);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  Bytes in{data, size};
  uint8_t conf = 0;
  if (!in.take(conf)) return 0;
  apvt_config cfg;
  apvt_config_default(&cfg);
  apvt_config_set(&cfg, "PVT.estimator", (conf & 1) ? "filter" : "snapshot");
  if (conf & 2) apvt_config_set(&cfg, "PVT.aiding", "false");
  apvt_config_set(&cfg, "PVT.systems", (conf & 4) ? "G,C" : "G");
  if (conf & 8) apvt_config_set(&cfg, "PVT.carrier_smoothing_s", "0");
  apvt_engine *engine = nullptr;
  if (apvt_create(&cfg, &engine) != APVT_OK) apvt_fuzz::finding("apvt_create refuses its settings");
  for (const apvt_ephemeris &e : apvt_fuzz::golden_ephemerides())
    if (apvt_add_ephemeris(engine, &e) != APVT_OK)
      apvt_fuzz::finding("apvt_add_ephemeris refuses a golden ephemeris");

  for (int r = 0; r < kMaxRecords; ++r) {
    uint8_t tag = 0;
    if (!in.take(tag)) break;
    switch (tag % 4) {
      case 0: {
        // On the heap with nothing after it, so that a read past obs[APVT_MAX_OBS - 1] is one.
        auto ep = std::make_unique<apvt_obs_epoch>();
        if (!in.take(ep->week) || !in.take(ep->tow_s) || !in.take(ep->n_obs)) break;
        for (uint32_t i = 0; i < ep->n_obs && i < APVT_MAX_OBS; ++i)
          if (!in.take(ep->obs[i])) break;
        apvt_solution sol;
        const apvt_status st = apvt_solve(engine, ep.get(), &sol);
        check_solution(st, sol, engine);
        break;
      }
      case 1: {
        int32_t week;
        double tow_s, p_pa, t_k;
        if (in.take(week) && in.take(tow_s) && in.take(p_pa) && in.take(t_k))
          apvt_add_baro_sample(engine, week, tow_s, p_pa, t_k);
        break;
      }
      case 2: {
        double p_pa, t_k, h_pct;
        if (in.take(p_pa) && in.take(t_k) && in.take(h_pct))
          apvt_set_surface_met(engine, p_pa, t_k, h_pct);
        break;
      }
      case 3: {
        uint8_t sys;
        double a[4], b[4];
        if (in.take(sys) && in.take(a) && in.take(b)) apvt_set_klobuchar(engine, sys, a, b);
        break;
      }
    }
  }
  apvt_destroy(engine);
  return 0;
}
