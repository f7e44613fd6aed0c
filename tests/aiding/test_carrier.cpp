// Carrier-phase helpers of the aiding: the Hatch filter (noise reduction against the theory of
// an exponential filter, restarts on loss of lock, slips and gaps, ionospheric divergence)
// and the time-differenced carrier displacement (a known receiver motion recovered from
// synthetic satellites, slips excluded, too few satellites refused).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>

#include "cmocka_wrap.hpp"
#include "aiding/displacement.hpp"
#include "normal.hpp"
#include "aiding/smoothing.hpp"
#include "solver/spp.hpp"

using namespace apvt;

namespace {

const GpsTime kT0{2300, 200000.0};
const double kLambdaL1_m = 299792458.0 / 1575.42e6;

ObsValue value(const char *code, double v, uint8_t lli = 0) {
  ObsValue o;
  // At most 3 characters; code[3] stays the NUL of the zero-initialised array.
  std::memcpy(o.code.data(), code, std::min(std::strlen(code), o.code.size() - 1));
  o.value = v;
  o.lli = lli;
  return o;
}

ObsEpoch one_sat(double t_s, double code_m, double carrier_m, uint8_t lli = 0,
                 bool carrier = true) {
  ObsEpoch e;
  e.time = kT0 + t_s;
  SatObs so;
  so.sat = {Sys::GPS, 7};
  so.values.push_back(value("C1C", code_m));
  if (carrier) so.values.push_back(value("L1C", carrier_m / kLambdaL1_m, lli));
  e.sats.push_back(so);
  return e;
}

SppConfig gps_only() {
  SppConfig c;
  c.use_bds = false;
  return c;
}

double range_m(double t_s) {
  return 2.2e7 + 480.0 * t_s;
}
constexpr double kAmbiguity_m = 12345.0 * 0.1902936728;

// ---------------------------------------------------------------------------------------------
// Hatch filter

void test_hatch_noise(void **) {
  // 1 Hz, 1 m white code noise, window 100 s: an exponential filter with gain 1/N has a
  // steady-state variance sigma^2 / (2N - 1), i.e. 0.0709 m here.
  CarrierSmoother sm(SmootherConfig{100.0});
  const SppConfig cfg = gps_only();
  Normal noise(7);
  double s2 = 0;
  int n = 0;
  // 40000 epochs: the error is correlated over ~100 s, so ~400 independent looks, which
  // puts the measured rms within a few per cent of the theory.
  for (int i = 0; i < 41000; ++i) {
    ObsEpoch e = one_sat(i, range_m(i) + noise(), range_m(i) + kAmbiguity_m);
    sm.apply(e, cfg);
    if (i >= 1000) {
      const double err = e.sats[0].get("C1C") - range_m(i);
      s2 += err * err;
      ++n;
    }
  }
  const double rms = std::sqrt(s2 / n);
  std::printf("Hatch 100 s on 1 m noise: rms %.4f m (theory %.4f)\n", rms, 1.0 / std::sqrt(199.0));
  assert_true(rms > 0.9 / std::sqrt(199.0) && rms < 1.1 / std::sqrt(199.0));
  assert_int_equal(sm.restarts(), 0);
}

void test_hatch_restarts(void **) {
  CarrierSmoother sm(SmootherConfig{100.0});
  const SppConfig cfg = gps_only();
  auto code_at = [](int i) { return range_m(i) + (i % 2 ? 1.0 : -1.0); };  // +-1 m
  for (int i = 0; i < 200; ++i) {
    ObsEpoch e = one_sat(i, code_at(i), range_m(i) + kAmbiguity_m);
    sm.apply(e, cfg);
    if (i > 150) assert_near(e.sats[0].get("C1C"), range_m(i), 0.05);
  }
  // Loss of lock flagged: the raw code stands for this epoch, the filter starts again.
  ObsEpoch lli = one_sat(200, code_at(200), range_m(200) + kAmbiguity_m, 1);
  sm.apply(lli, cfg);
  assert_near(lli.sats[0].get("C1C"), code_at(200), 1e-9);
  assert_int_equal(sm.restarts(), 1);
  // An unflagged slip of 100 cycles (19 m) is seen in code minus carrier.
  for (int i = 201; i < 300; ++i) {
    ObsEpoch e = one_sat(i, code_at(i), range_m(i) + kAmbiguity_m);
    sm.apply(e, cfg);
  }
  const long before = sm.restarts();
  ObsEpoch slip = one_sat(300, code_at(300), range_m(300) + kAmbiguity_m + 100 * kLambdaL1_m);
  sm.apply(slip, cfg);
  assert_int_equal(sm.restarts(), before + 1);
  assert_near(slip.sats[0].get("C1C"), code_at(300), 1e-9);
  // A gap longer than max_gap_s (120 s) restarts too.
  ObsEpoch late = one_sat(500, code_at(500), range_m(500) + kAmbiguity_m + 100 * kLambdaL1_m);
  sm.apply(late, cfg);
  assert_near(late.sats[0].get("C1C"), code_at(500), 1e-9);
  assert_int_equal(sm.restarts(), before + 2);
  // One epoch without carrier ends the arc: what comes back may have slipped unseen.
  for (int i = 501; i < 700; ++i) {
    ObsEpoch e = one_sat(i, code_at(i), range_m(i) + kAmbiguity_m + 100 * kLambdaL1_m, 0, i != 650);
    sm.apply(e, cfg);
    if (i == 650 || i == 651) assert_near(e.sats[0].get("C1C"), code_at(i), 1e-9);  // raw
    if (i > 660) assert_near(e.sats[0].get("C1C"), range_m(i), 0.15);
  }
  assert_int_equal(sm.restarts(), before + 3);
  // A slip reported by the carrier-displacement test restarts that satellite's filter.
  sm.restart(SatId{Sys::GPS, 7});
  ObsEpoch told = one_sat(700, code_at(700), range_m(700) + kAmbiguity_m + 100 * kLambdaL1_m);
  sm.apply(told, cfg);
  assert_near(told.sats[0].get("C1C"), code_at(700), 1e-9);
  assert_int_equal(sm.restarts(), before + 4);
  // Without a carrier the code passes through untouched.
  ObsEpoch bare = one_sat(701, code_at(701), 0, 0, false);
  sm.apply(bare, cfg);
  assert_near(bare.sats[0].get("C1C"), code_at(701), 1e-9);
  // Off (window 0): nothing changes.
  CarrierSmoother off(SmootherConfig{0.0});
  ObsEpoch e = one_sat(600, code_at(600), range_m(600));
  off.apply(e, cfg);
  assert_near(e.sats[0].get("C1C"), code_at(600), 0.0);
}

// Filters are per satellite and signal: three satellites (two with PRN 7, of GPS and BDS),
// listed in a different order every epoch and one of them with a second signal, each smooth
// their own range; a slip on one restarts that filter alone, and an arc that ends takes only
// its own filter.
void test_hatch_filters_apart(void **) {
  CarrierSmoother sm(SmootherConfig{100.0});
  SppConfig cfg = gps_only();
  cfg.use_bds = true;
  const SatId sats[3] = {{Sys::GPS, 7}, {Sys::BDS, 7}, {Sys::GPS, 8}};
  auto range_of = [](int k, int i) { return range_m(i) + 1.0e6 * (k + 1); };
  auto noisy = [&](int k, int i) { return range_of(k, i) + (i % 2 ? 1.0 : -1.0); };
  auto epoch = [&](int i) {
    ObsEpoch e;
    e.time = kT0 + static_cast<double>(i);
    for (int j = 0; j < 3; ++j) {
      const int k = (j + i) % 3;  // the order rotates
      SatObs so;
      so.sat = sats[k];
      const double slip_m = k == 1 && i >= 200 ? 100 * kLambdaL1_m : 0.0;  // BDS 7 slips at 200
      const double carrier_cycles = (range_of(k, i) + kAmbiguity_m + slip_m) / kLambdaL1_m;
      if (sats[k].sys == Sys::BDS) {
        so.values.push_back(value("C2I", noisy(k, i)));
        so.values.push_back(value("L2I", carrier_cycles * kLambdaL1_m * 1561.098e6 / 299792458.0));
      } else {
        so.values.push_back(value("C1C", noisy(k, i)));
        so.values.push_back(value("L1C", carrier_cycles));
      }
      e.sats.push_back(so);
    }
    return e;
  };
  auto smoothed = [](const ObsEpoch &e, const SatId &sat) {
    for (const SatObs &so : e.sats)
      if (so.sat == sat) return so.get(sat.sys == Sys::BDS ? "C2I" : "C1C");
    return kNaN;
  };
  for (int i = 0; i < 200; ++i) {
    ObsEpoch e = epoch(i);
    sm.apply(e, cfg);
    if (i > 150)
      for (int k = 0; k < 3; ++k) assert_near(smoothed(e, sats[k]), range_of(k, i), 0.05);
  }
  assert_int_equal(sm.restarts(), 0);
  assert_int_equal(sm.entries(), 3);
  ObsEpoch slip = epoch(200);
  sm.apply(slip, cfg);
  assert_int_equal(sm.restarts(), 1);
  assert_near(smoothed(slip, sats[1]), noisy(1, 200), 1e-9);  // raw again
  assert_near(smoothed(slip, sats[0]), range_of(0, 200), 0.05);
  assert_near(smoothed(slip, sats[2]), range_of(2, 200), 0.05);
  // GPS 8 is not seen for longer than kForget_s while the others go on every 60 s: its filter
  // goes, the others stay (a 100 s window at 60 s is two epochs: the code's +-1 m noise
  // halved at best, each within it of its own range, 1e6 m from the others').
  for (int i = 260; i <= 200 + static_cast<int>(CarrierSmoother::kForget_s) + 60; i += 60) {
    ObsEpoch e = epoch(i);
    e.sats.erase(std::remove_if(e.sats.begin(), e.sats.end(),
                                [&](const SatObs &so) { return so.sat == sats[2]; }),
                 e.sats.end());
    sm.forget_unseen(e.time);
    sm.apply(e, cfg);
    assert_near(smoothed(e, sats[0]), range_of(0, i), 1.0);
    assert_near(smoothed(e, sats[1]), range_of(1, i), 1.0);
  }
  assert_int_equal(sm.restarts(), 1);
  assert_int_equal(sm.entries(), 2);
}

void test_hatch_divergence(void **) {
  // The ionosphere grows at 1 mm/s: code delayed, carrier advanced. An exponential filter with
  // gain 1/N lags a ramp of the code-carrier difference (2 r per second) by (N - 1) s:
  // bias -2 r (N - 1) = -0.198 m at N = 100. With the model's rate fed back it is gone.
  const double rate = 0.001;
  const SppConfig cfg = gps_only();
  for (int model = 0; model < 2; ++model) {
    SmootherConfig sc{100.0};
    sc.model_divergence = model == 1;
    CarrierSmoother sm(sc);
    double err = 0;
    for (int i = 0; i < 2000; ++i) {
      const double iono = 2.0 + rate * i;
      ObsEpoch e = one_sat(i, range_m(i) + iono, range_m(i) - iono + kAmbiguity_m);
      sm.apply(e, cfg);
      err = e.sats[0].get("C1C") - (range_m(i) + iono);
      Solution sol;
      sol.time = e.time;
      SatUse u;
      u.sat = e.sats[0].sat;
      u.used = true;
      u.iono_m = iono;  // a perfect model
      sol.sats.push_back(u);
      sm.observe(sol.time, sol.sats);
    }
    std::printf("divergence bias, model %d: %.4f m\n", model, err);
    if (model == 0) assert_near(err, -2.0 * rate * 99.0, 0.005);
    if (model == 1) assert_near(err, 0.0, 1e-6);
  }
}

void test_hatch_model_change(void **) {
  // The broadcast model arrives (or changes) while the filter runs: its delay jumps by metres
  // in one epoch. That is no ionospheric rate; taking it for one would add twice the jump to
  // the smoothed code. The true ionosphere here is constant, so the smoothed code must stay
  // on the range.
  const SppConfig cfg = gps_only();
  CarrierSmoother sm(SmootherConfig{100.0});
  double worst = 0;
  for (int i = 0; i < 400; ++i) {
    const double iono = 3.0;
    ObsEpoch e = one_sat(i, range_m(i) + iono, range_m(i) - iono + kAmbiguity_m);
    sm.apply(e, cfg);
    if (i > 200) worst = std::max(worst, std::fabs(e.sats[0].get("C1C") - (range_m(i) + iono)));
    Solution sol;
    sol.time = e.time;
    SatUse u;
    u.sat = e.sats[0].sat;
    u.used = true;
    u.iono_m = i < 200 ? 0.0 : 5.0;  // no model, then one
    sol.sats.push_back(u);
    sm.observe(sol.time, sol.sats);
  }
  std::printf("largest smoothed-code error after the model arrived: %.4f m\n", worst);
  assert_true(worst < 0.01);
}

// ---------------------------------------------------------------------------------------------
// Time-differenced carrier displacement

struct Sky {
  std::vector<Eigen::Vector3d> sats0, sats1;  // ECEF at the two epochs
};

const Eigen::Vector3d kRx(1112189.9031, -4842955.0319, 3985352.2376);

Sky sky(int n) {
  // Satellites 20 200 km up in several directions, moving 3.9 km/s for 30 s between epochs.
  Sky s;
  const Eigen::Vector3d up = kRx.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
  const Eigen::Vector3d north = up.cross(east);
  for (int i = 0; i < n; ++i) {
    const double az = 2.0 * M_PI * i / n, el = (20.0 + 60.0 * (i % 3) / 2.0) * M_PI / 180.0;
    const Eigen::Vector3d los =
        std::cos(el) * (std::sin(az) * east + std::cos(az) * north) + std::sin(el) * up;
    const Eigen::Vector3d p = kRx + 2.2e7 * los;
    const Eigen::Vector3d v = 3900.0 * (std::cos(az) * east - std::sin(az) * north);
    s.sats0.push_back(p);
    s.sats1.push_back(p + 30.0 * v);
  }
  return s;
}

// The epoch and the solver's report for it: carrier = range + receiver clock - satellite
// clock - ionosphere + troposphere + ambiguity (every term changing between epochs).
void make_epoch(const Sky &s, int k, const Eigen::Vector3d &rx, double clock_m,
                const Eigen::Vector3d &reported_rx, ObsEpoch &e, Solution &sol, int slip_sat = -1) {
  e = ObsEpoch();
  sol = Solution();
  e.time = sol.time = kT0 + 30.0 * k;
  sol.position_m = reported_rx;
  const std::vector<Eigen::Vector3d> &pos = k == 0 ? s.sats0 : s.sats1;
  for (size_t i = 0; i < pos.size(); ++i) {
    const double sat_clock = 100.0 * i + 0.3 * k * i;
    const double iono = 3.0 + 0.05 * k * i, tropo = 2.5 + 0.01 * k * i;
    double carrier = (pos[i] - rx).norm() + clock_m - sat_clock - iono + tropo + 1000.0 * i;
    if (static_cast<int>(i) == slip_sat && k == 1) carrier += kLambdaL1_m;
    SatObs so;
    so.sat = {Sys::GPS, static_cast<uint8_t>(i + 1)};
    so.values.push_back(value("C1C", carrier + 2 * iono));
    so.values.push_back(value("L1C", carrier / kLambdaL1_m));
    e.sats.push_back(so);
    SatUse u;
    u.sat = so.sat;
    u.code = {'C', '1', 'C', 0};  // the signal the solver selected
    u.used = true;
    u.sat_position_m = pos[i];
    u.sat_clock_m = sat_clock;
    u.iono_m = iono;
    u.tropo_m = tropo;
    sol.sats.push_back(u);
  }
}

void test_displacement_recovers_motion(void **) {
  const Eigen::Vector3d move(0.31, -0.22, 0.57);
  for (double position_error_m : {0.0, 3.0}) {
    const Sky s = sky(7);
    CarrierDisplacement d;
    ObsEpoch e;
    Solution sol;
    Eigen::Vector3d delta;
    const Eigen::Vector3d err = position_error_m * Eigen::Vector3d(0.3, 0.5, 0.81).normalized();
    make_epoch(s, 0, kRx, 50.0, kRx + err, e, sol);
    assert_false(d.update(e, sol.position_m, sol.sats, delta));  // nothing to difference with yet
    make_epoch(s, 1, kRx + move, 53.0, kRx + move + err, e, sol);
    assert_true(d.update(e, sol.position_m, sol.sats, delta));
    std::printf("displacement error with %.0f m position error: %.2e m\n", position_error_m,
                (delta - move).norm());
    // Exact geometry: the linearisation only (|move|^2 / range). With the SPP's metres of
    // error the lines of sight are that wrong; over 30 s of satellite motion (5e-3 rad) that
    // is centimetres at most.
    assert_true((delta - move).norm() < (position_error_m == 0 ? 1e-6 : 0.05));
  }
}

// The two epochs of a still-or-moving test: the first fed as is, the second after `noted`
// (an epoch seen in between but not fed: loss-of-lock marks, power failure) with a slip of
// one cycle on satellite index slip_sat (-1: none). Returns what the second update says.
bool two_epochs(CarrierDisplacement &d, const Sky &s, const Eigen::Vector3d &move,
                Eigen::Vector3d &delta, int slip_sat = -1, std::vector<SatId> *slipped = nullptr,
                int lli_between = 0, bool power_failure_between = false) {
  ObsEpoch e;
  Solution sol;
  make_epoch(s, 0, kRx, 0.0, kRx, e, sol);
  d.update(e, sol.position_m, sol.sats, delta);
  ObsEpoch between = e;
  for (int i = 0; i < lli_between; ++i) between.sats[i].values[1].lli = 1;
  if (power_failure_between) between.flag = 1;
  d.note(between);
  make_epoch(s, 1, kRx + move, 0.0, kRx + move, e, sol, slip_sat);
  return d.update(e, sol.position_m, sol.sats, delta, slipped);
}

void test_displacement_slip_and_limits(void **) {
  const Eigen::Vector3d move(0.0, 0.0, 0.4);
  const Sky s = sky(7);
  Eigen::Vector3d delta;
  {
    // One cycle slipped on satellite 2: excluded, the motion is still right.
    CarrierDisplacement d;
    std::vector<SatId> slipped;
    assert_true(two_epochs(d, s, move, delta, 2, &slipped));
    assert_true((delta - move).norm() < 1e-6);
    assert_int_equal(slipped.size(), 1);
    assert_int_equal(slipped[0].prn, 3);  // the smoother is told which one
  }
  {
    // Four satellites: no redundancy to see a slip with, refused.
    CarrierDisplacement d;
    assert_false(two_epochs(d, sky(4), move, delta));
  }
  {
    // A gap longer than max_gap_s breaks the chain.
    DisplacementConfig dc;
    dc.max_gap_s = 20.0;
    CarrierDisplacement d(dc);
    assert_false(two_epochs(d, s, move, delta));
  }
  {
    // Loss of lock flagged on three satellites at an epoch in between that is not fed (an
    // untrusted fix): note() drops them, four are left, refused. Likewise a power failure.
    CarrierDisplacement d;
    assert_false(two_epochs(d, s, move, delta, -1, nullptr, 3));
    CarrierDisplacement p;
    assert_false(two_epochs(p, s, move, delta, -1, nullptr, 0, true));
    CarrierDisplacement ok;  // and with nothing in between the same epochs do chain
    assert_true(two_epochs(ok, s, move, delta));
  }
  {
    // Loss of lock flagged at the second epoch itself on three of seven: refused.
    CarrierDisplacement d;
    ObsEpoch e;
    Solution sol;
    make_epoch(s, 0, kRx, 0.0, kRx, e, sol);
    d.update(e, sol.position_m, sol.sats, delta);
    make_epoch(s, 1, kRx + move, 0.0, kRx + move, e, sol);
    for (int i = 0; i < 3; ++i) e.sats[i].values[1].lli = 1;
    assert_false(d.update(e, sol.position_m, sol.sats, delta));
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_hatch_noise),
      cmocka_unit_test(test_hatch_restarts),
      cmocka_unit_test(test_hatch_filters_apart),
      cmocka_unit_test(test_hatch_divergence),
      cmocka_unit_test(test_hatch_model_change),
      cmocka_unit_test(test_displacement_recovers_motion),
      cmocka_unit_test(test_displacement_slip_and_limits),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
