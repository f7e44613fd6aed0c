// C API facade over apvt::Engine: converts the plain structs, validates input, and lets no
// exception out (api/guard.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#include "apvt/apvt.h"
#include "api/config.hpp"
#include "api/guard.hpp"
#include "gnss/geodesy.hpp"
#include "solver/engine.hpp"

struct apvt_engine {
  explicit apvt_engine(const apvt::EngineConfig &c) : engine(c) {}
  apvt::Engine engine;
  std::vector<apvt::SatId> last_used;  // of the last solve, for apvt_last_sats_used()
  std::vector<apvt_sat_info> last_info;  // ... and apvt_last_sat_info()
  // The epoch handed to the engine, kept between calls so that its per-satellite buffers are
  // reused (a receiver calls apvt_solve at its epoch rate for months).
  apvt::ObsEpoch epoch;
  apvt::Solution solution;  // and the engine's answer, for the same reason
};

namespace {

const char *const kStatusText[APVT_STATUS_COUNT] = {
    "ok",
    "invalid argument (null pointer, out-of-range or NaN field)",
    "invalid configuration key or value",
    "file cannot be opened or read",
    "too few usable satellites for the unknowns",
    "position iteration did not converge",
    "geometry too weak (GDOP above PVT.max_gdop)",
    "residual test failed and no single-satellite exclusion repaired it",
    "epoch is not newer than the previous one",
    "out of memory",
    "data rejected (spike, stale, out-of-range or out-of-order sample)",
    "internal error (a bug; destroy and recreate the engine)",
};

// Week numbers past 2^16 are no receiver's (GPS counts 1024, 8192 with CNAV; BDS 8192):
// bounding every week a caller gives keeps the engine's week arithmetic from overflowing.
bool valid_week(int32_t week) { return week >= 0 && week <= 65535; }

apvt::Sys to_sys(uint8_t s) {
  switch (s) {
    case APVT_SYS_GPS:
      return apvt::Sys::GPS;
    case APVT_SYS_BDS:
      return apvt::Sys::BDS;
    case APVT_SYS_GAL:
      return apvt::Sys::GAL;
    case APVT_SYS_GLO:
      return apvt::Sys::GLO;
    case APVT_SYS_QZS:
      return apvt::Sys::QZS;
    case APVT_SYS_SBS:
      return apvt::Sys::SBS;
    case APVT_SYS_IRN:
      return apvt::Sys::IRN;
    default:
      return apvt::Sys::Unknown;
  }
}

apvt_status api_status(apvt::SolveStatus s) {
  switch (s) {
    case apvt::SolveStatus::Ok:
      return APVT_OK;
    case apvt::SolveStatus::OutOfOrder:
      return APVT_ERR_OUT_OF_ORDER;
    case apvt::SolveStatus::TooFewSats:
      return APVT_ERR_TOO_FEW_SATS;
    case apvt::SolveStatus::NotConverged:
      return APVT_ERR_NOT_CONVERGED;
    case apvt::SolveStatus::Residuals:
      return APVT_ERR_RESIDUALS;
    default:
      return APVT_ERR_GEOMETRY;
  }
}

}  // namespace

namespace apvt {
void (*api_fault_hook)(const char *) = nullptr;
}  // namespace apvt

extern "C" {

const char *apvt_status_str(apvt_status s) {
  if (s < 0 || s >= APVT_STATUS_COUNT) return "unknown status";
  return kStatusText[s];
}

const char *apvt_mode_str(apvt_mode m) {
  return apvt::mode_name(static_cast<apvt::SolutionMode>(m));
}

apvt_status apvt_create(const apvt_config *cfg, apvt_engine **out) {
  return apvt::guarded("apvt_create", [&]() -> apvt_status {
    if (!out) return APVT_ERR_ARGUMENT;
    *out = nullptr;
    apvt::EngineConfig c;
    std::string why;
    if (cfg && !apvt::engine_config_from(*cfg, c, why)) return APVT_ERR_CONFIG;
    *out = new apvt_engine(c);  // bad_alloc here or in the Engine: APVT_ERR_NO_MEMORY
    return APVT_OK;
  });
}

void apvt_destroy(apvt_engine *e) {
  delete e;
}

apvt_status apvt_add_ephemeris(apvt_engine *e, const apvt_ephemeris *in) {
  return apvt::guarded("apvt_add_ephemeris", [&]() -> apvt_status {
    if (!e || !in) return APVT_ERR_ARGUMENT;
    const apvt::Sys sys = to_sys(in->system);
    if (sys != apvt::Sys::GPS && sys != apvt::Sys::BDS) return APVT_ERR_ARGUMENT;
    // Times are converted before the record is checked: seconds of week outside the week (NaN
    // included) have no week to belong to.
    const auto in_week = [](double sow_s) { return sow_s >= 0 && sow_s < apvt::kSecondsPerWeek; };
    if (!in_week(in->toe_s) || !in_week(in->toc_s)) return APVT_ERR_ARGUMENT;
    if (!valid_week(in->week) || !valid_week(in->toc_week)) return APVT_ERR_ARGUMENT;
    // The transmission time may run a week either side of the week given (RINEX writes it
    // relative to the toe's week), no further.
    if (std::isfinite(in->transmit_s) && !(std::fabs(in->transmit_s) < 2.0 * apvt::kSecondsPerWeek))
      return APVT_ERR_ARGUMENT;
    apvt::Ephemeris eph;
    eph.sat = {sys, in->prn};
    eph.week = in->week;
    eph.toe_sow_s = in->toe_s;
    if (sys == apvt::Sys::BDS) {
      eph.toe = apvt::gps_from_bdt(in->week, in->toe_s);
      eph.toc = apvt::gps_from_bdt(in->toc_week, in->toc_s);
    } else {
      eph.toe = apvt::GpsTime{in->week, in->toe_s};
      eph.toc = apvt::GpsTime{in->toc_week, in->toc_s};
    }
    eph.ttr.tow_s = in->transmit_s;  // NaN: unknown; an infinite value is refused below
    if (std::isfinite(in->transmit_s))
      eph.ttr = sys == apvt::Sys::BDS ? apvt::gps_from_bdt(in->week, in->transmit_s)
                                      : apvt::GpsTime{in->week, 0.0} + in->transmit_s;
    eph.af0_s = in->af0_s;
    eph.af1_sps = in->af1_sps;
    eph.af2_sps2 = in->af2_sps2;
    eph.crs_m = in->crs_m;
    eph.crc_m = in->crc_m;
    eph.cus_rad = in->cus_rad;
    eph.cuc_rad = in->cuc_rad;
    eph.cis_rad = in->cis_rad;
    eph.cic_rad = in->cic_rad;
    eph.delta_n_radps = in->delta_n_radps;
    eph.m0_rad = in->m0_rad;
    eph.e = in->e;
    eph.sqrt_a_sqrtm = in->sqrt_a_sqrtm;
    eph.omega0_rad = in->omega0_rad;
    eph.i0_rad = in->i0_rad;
    eph.omega_rad = in->omega_rad;
    eph.omega_dot_radps = in->omega_dot_radps;
    eph.idot_radps = in->idot_radps;
    eph.tgd_s = {in->tgd1_s, in->tgd2_s};
    eph.iode = in->iode;
    eph.iodc = in->iodc;
    eph.health = in->health;
    eph.ura_m = in->ura_m;
    // 0 and NaN: the default; a negative or infinite one is refused with the record.
    eph.fit_interval_h =
        in->fit_interval_h == 0 || std::isnan(in->fit_interval_h) ? 4.0 : in->fit_interval_h;
    return e->engine.nav().ephemerides.add(eph) ? APVT_ERR_ARGUMENT : APVT_OK;
  });
}

apvt_status apvt_set_klobuchar(apvt_engine *e, int32_t sys, const double alpha[4],
                               const double beta[4]) {
  return apvt::guarded("apvt_set_klobuchar", [&]() -> apvt_status {
    if (!e || !alpha || !beta) return APVT_ERR_ARGUMENT;
    apvt::KlobucharParams p;
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(alpha[i]) || !std::isfinite(beta[i])) return APVT_ERR_ARGUMENT;
      p.alpha[i] = alpha[i];
      p.beta[i] = beta[i];
    }
    p.valid = true;
    if (sys == APVT_SYS_GPS)
      e->engine.nav().gps_iono = p;
    else if (sys == APVT_SYS_BDS)
      e->engine.nav().bds_iono = p;
    else
      return APVT_ERR_ARGUMENT;
    return APVT_OK;
  });
}

apvt_status apvt_solve(apvt_engine *e, const apvt_obs_epoch *in, apvt_solution *out) {
  return apvt::guarded("apvt_solve", [&]() -> apvt_status {
    if (!e || !in || !out || in->n_obs > APVT_MAX_OBS || !valid_week(in->week) ||
        !std::isfinite(in->tow_s) || in->tow_s < 0 || in->tow_s >= apvt::kSecondsPerWeek)
      return APVT_ERR_ARGUMENT;
    apvt::ObsEpoch &ep = e->epoch;
    ep.time = apvt::GpsTime{in->week, in->tow_s};
    // The last epoch's entries are reused with their buffers; any beyond this one's are dropped.
    size_t n_sats = 0;
    for (uint32_t i = 0; i < in->n_obs; ++i) {
      const apvt_observation &o = in->obs[i];
      const apvt::SatId sat{to_sys(o.system), o.prn};
      // One SatObs per satellite with every signal given for it, as the RINEX reader builds.
      auto so = std::find_if(ep.sats.begin(), ep.sats.begin() + n_sats,
                             [&](const apvt::SatObs &x) { return x.sat == sat; });
      if (so == ep.sats.begin() + n_sats) {
        if (n_sats == ep.sats.size()) ep.sats.emplace_back();
        so = ep.sats.begin() + n_sats++;
        so->sat = sat;
        so->values.clear();
        so->values.reserve(4);  // a code and its carrier, Doppler and C/N0: one allocation
      }
      apvt::ObsValue v;
      std::memcpy(v.code.data(), o.code, 3);
      v.code[3] = 0;
      v.value = o.pseudorange_m;  // NaN or absurd values are rejected per satellite by the solver
      // The same signal twice is contradictory input: which one to believe is not ours to guess.
      for (const apvt::ObsValue &x : so->values)
        if (!std::strcmp(x.code.data(), v.code.data())) return APVT_ERR_ARGUMENT;
      so->values.push_back(v);
      // The carrier, Doppler and C/N0 of the same signal ("L1C", "D1C", "S1C" for "C1C"), as a
      // RINEX epoch holds them; the loss-of-lock bits belong to the carrier.
      const struct {
        char type;
        double value;
      } also[] = {{'L', o.carrier_cycles}, {'D', o.doppler_hz}, {'S', o.cn0_dbhz}};
      for (const auto &a : also) {
        if (!std::isfinite(a.value) || v.code[1] == 0) continue;
        apvt::ObsValue x = v;
        x.code[0] = a.type;
        x.value = a.value;
        x.lli = a.type == 'L' ? o.lli : 0;
        so->values.push_back(x);
      }
    }
    ep.sats.resize(n_sats);
    apvt::Solution &s = e->solution;
    const apvt_status st = api_status(e->engine.solve(ep, s));
    if (st == APVT_ERR_OUT_OF_ORDER) return st;
    e->last_used.clear();
    e->last_info.clear();
    apvt::SatObsCursor obs(ep);  // one entry per satellite (merged above), in the report's order
    for (const apvt::SatUse &u : s.sats) {
      if (u.used) e->last_used.push_back(u.sat);
      apvt_sat_info i;
      std::memset(&i, 0, sizeof i);
      i.system = static_cast<uint8_t>(u.sat.sys);
      i.prn = static_cast<uint8_t>(u.sat.prn);
      i.used = u.used ? 1 : 0;
      i.azimuth_deg = u.azimuth_rad * apvt::kRadToDeg;
      i.elevation_deg = u.elevation_rad * apvt::kRadToDeg;
      i.residual_m = u.used ? u.residual_m : apvt::kNaN;
      i.cn0_dbhz = apvt::kNaN;
      const char cn0_code[4] = {'S', u.code[1], u.code[2], 0};
      const apvt::SatObs *so = obs.find(u.sat);
      if (so && u.code[0]) i.cn0_dbhz = so->get(cn0_code);
      e->last_info.push_back(i);
    }
    std::memset(out, 0, sizeof *out);
    out->week = s.time.week;
    out->tow_s = s.time.tow_s;
    out->mode = static_cast<uint8_t>(s.mode);
    out->valid = s.valid ? 1 : 0;
    out->n_sats = static_cast<uint16_t>(s.n_sats);
    out->flags = s.flags;
    for (int i = 0; i < 3; ++i) out->ecef_m[i] = s.position_m[i];
    if (s.position_m.allFinite()) {
      // The solve's last conversion was the fix's own frame: enu_frame returns it remembered.
      const apvt::Geodetic g = apvt::enu_frame(s.position_m).geo;
      out->lat_deg = g.lat_rad * 180.0 / M_PI;
      out->lon_deg = g.lon_rad * 180.0 / M_PI;
      out->height_m = g.height_m;
    } else {
      out->lat_deg = out->lon_deg = out->height_m = apvt::kNaN;
    }
    out->clock_bias_m = s.clock_bias_m;
    out->isb_m = s.isb_m;
    out->gdop = s.dop.gdop;
    out->pdop = s.dop.pdop;
    out->hdop = s.dop.hdop;
    out->vdop = s.dop.vdop;
    out->tdop = s.dop.tdop;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out->covariance_ecef_m2[r * 3 + c] = s.covariance_m2(r, c);
    out->chi2 = s.chi2;
    out->dof = s.dof;
    out->hpl_m = s.hpl_m;
    out->vpl_m = s.vpl_m;
    out->clock_age_s = s.clock_age_s;
    out->baro_age_s = s.baro_age_s;
    out->baro_height_m = s.baro_height_m;
    for (int k = 0; k < 3; ++k) out->velocity_ecef_mps[k] = s.velocity_mps[k];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        out->velocity_covariance_ecef_m2ps2[r * 3 + c] = s.velocity_covariance_m2ps2(r, c);
    out->clock_drift_mps = s.clock_drift_mps;
    out->clock_drift_sigma_mps = s.clock_drift_sigma_mps;
    return st;
  });
}

apvt_status apvt_aiding_status(const apvt_engine *e, apvt_aiding_info *out) {
  return apvt::guarded("apvt_aiding_status", [&]() -> apvt_status {
    if (!e || !out) return APVT_ERR_ARGUMENT;
    const apvt::AidingStatus &a = e->engine.aiding_status();
    std::memset(out, 0, sizeof *out);
    std::snprintf(out->clock_predictor, sizeof out->clock_predictor, "%s",
                  a.clock_predictor.c_str());
    std::snprintf(out->clock_noise, sizeof out->clock_noise, "%s", apvt::noise_name(a.noise.type));
    out->clock_b1 = a.noise.b1_measured;
    out->clock_jumps = a.clock_jumps;
    out->calibrations = a.calibrations;
    out->baro_accepted = a.baro_counters.accepted;
    out->baro_rejected = a.baro_counters.rejected();
    out->baro_drift_mps = a.baro_drift_mps;
    out->smoothing_restarts = a.smoothing_restarts;
    return APVT_OK;
  });
}

uint32_t apvt_last_sats_used(const apvt_engine *e, apvt_sat *out, uint32_t max) {
  if (!e) return 0;
  const uint32_t n = static_cast<uint32_t>(e->last_used.size());
  for (uint32_t i = 0; i < n && i < max && out; ++i) {
    out[i].system = static_cast<uint8_t>(e->last_used[i].sys);
    out[i].prn = static_cast<uint8_t>(e->last_used[i].prn);
  }
  return n;
}

uint32_t apvt_last_sat_info(const apvt_engine *e, apvt_sat_info *out, uint32_t max) {
  if (!e) return 0;
  const uint32_t n = static_cast<uint32_t>(e->last_info.size());
  for (uint32_t i = 0; i < n && i < max && out; ++i) out[i] = e->last_info[i];
  return n;
}

apvt_status apvt_add_baro_sample(apvt_engine *e, int32_t week, double tow_s, double pressure_pa,
                                 double temperature_k) {
  return apvt::guarded("apvt_add_baro_sample", [&]() -> apvt_status {
    if (!e || !valid_week(week) || !std::isfinite(tow_s) || tow_s < 0 ||
        tow_s >= apvt::kSecondsPerWeek)
      return APVT_ERR_ARGUMENT;
    apvt::MetSample m;
    m.time = apvt::GpsTime{week, tow_s};
    m.pressure_pa = pressure_pa;
    // A sensor without temperature: eq. 1 needs one; 15 C costs ~0.3 % of the height change.
    m.temperature_k = std::isfinite(temperature_k) ? temperature_k : 288.15;
    // A sample the conditioner declines is data, not a bad call: its own code.
    return e->engine.add_baro_sample(m) == apvt::BaroReject::None ? APVT_OK : APVT_ERR_REJECTED;
  });
}

apvt_status apvt_set_surface_met(apvt_engine *e, double pressure_pa, double temperature_k,
                                 double humidity_pct) {
  return apvt::guarded("apvt_set_surface_met", [&]() -> apvt_status {
    if (!e) return APVT_ERR_ARGUMENT;
    const auto in = [](double v, double lo, double hi) {
      return std::isnan(v) || (v >= lo && v <= hi);
    };
    if (!in(pressure_pa, 30e3, 110e3) || !in(temperature_k, 180.0, 340.0) ||
        !in(humidity_pct, 0.0, 100.0))
      return APVT_ERR_ARGUMENT;
    apvt::MetSample m;
    m.pressure_pa = pressure_pa;
    m.temperature_k = temperature_k;
    m.humidity_pct = humidity_pct;
    e->engine.set_surface_met(m);
    return APVT_OK;
  });
}

}  // extern "C"
