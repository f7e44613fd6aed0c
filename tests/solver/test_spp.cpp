// The SPP solver on a synthetic constellation: pseudoranges generated from a known receiver
// position and clock by an independent forward model (light-time iteration and Earth
// rotation written out here), so the solver must recover the truth to millimetres.
#include "synthetic.hpp"

using namespace apvt;

using namespace synthetic;

static void test_recovers_truth(void **) {
  Scenario sc = make(false);
  assert_true(sc.epoch.sats.size() >= 6);
  const Solution s = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
  assert_true(s.valid);
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  assert_near(s.clock_bias_m, kClock_m, 1e-3);
  assert_int_equal(s.n_sats, static_cast<int>(sc.epoch.sats.size()));
  assert_int_equal(s.dof, s.n_sats - 4);
  assert_near(s.dop.hdop * s.dop.hdop + s.dop.vdop * s.dop.vdop, s.dop.pdop * s.dop.pdop, 1e-9);
  assert_near(s.dop.pdop * s.dop.pdop + s.dop.tdop * s.dop.tdop, s.dop.gdop * s.dop.gdop, 1e-9);
  assert_true(s.chi2 < 1e-6);
  assert_int_equal(s.flags & (kFlagResidualFailed | kFlagSatExcluded | kFlagNoRaim), 0);
}

// An engine solves into the Solution it kept from the last epoch (its per-satellite buffer is
// reused): nothing of a larger, faulted epoch before may show in the next one's answer.
static void test_solve_into_reused_solution(void **) {
  Scenario big = make(false);
  big.epoch.sats[2].values[0].value += 60.0;  // excluded by RAIM, flagged
  Scenario small = make(false);
  small.epoch.sats.resize(5);
  Solution kept;
  solve_spp_into(big.epoch, big.nav, big.cfg, Eigen::Vector3d::Zero(), nullptr, nullptr, kept);
  assert_true(kept.flags & kFlagSatExcluded);
  solve_spp_into(small.epoch, small.nav, small.cfg, Eigen::Vector3d::Zero(), nullptr, nullptr,
                 kept);
  const Solution fresh = solve_spp(small.epoch, small.nav, small.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(kept.sats.size(), fresh.sats.size());
  assert_int_equal(kept.flags, fresh.flags);
  assert_int_equal(static_cast<int>(kept.mode), static_cast<int>(fresh.mode));
  assert_true(kept.position_m == fresh.position_m && kept.chi2 == fresh.chi2);
  assert_true(kept.hpl_m == fresh.hpl_m && kept.dop.gdop == fresh.dop.gdop);
  for (size_t i = 0; i < fresh.sats.size(); ++i) {
    assert_true(kept.sats[i].sat == fresh.sats[i].sat && kept.sats[i].used == fresh.sats[i].used);
    assert_string_equal(kept.sats[i].reject, fresh.sats[i].reject);
    assert_true(kept.sats[i].residual_m == fresh.sats[i].residual_m);
  }
}

static void test_excludes_single_fault(void **) {
  Scenario sc = make(false);
  sc.epoch.sats[2].values[0].value += 60.0;  // a 60 m multipath-like fault
  const Solution s = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_true(s.flags & kFlagSatExcluded);
  assert_false(s.flags & kFlagResidualFailed);
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  assert_false(s.sats[2].used);
  assert_string_equal(s.sats[2].reject, "excluded by RAIM");
  // Without FDE the same epoch fails the residual test and yields no solution.
  sc.cfg.raim_fde = false;
  const Solution n = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_true(n.flags & kFlagResidualFailed);
  assert_int_equal(static_cast<int>(n.mode), static_cast<int>(SolutionMode::None));
}

static void test_too_few_and_bad_values(void **) {
  Scenario sc = make(false);
  sc.epoch.sats.resize(3);
  Solution s = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::None));
  assert_true(s.flags & kFlagTooFewSats);
  // NaN and absurd pseudoranges are rejected per satellite, the rest still solve.
  Scenario sc2 = make(false);
  sc2.epoch.sats[0].values[0].value = kNaN;
  sc2.epoch.sats[1].values[0].value = 3.0;
  s = solve_spp(sc2.epoch, sc2.nav, sc2.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
  assert_string_equal(s.sats[0].reject, "no selected signal");
  assert_string_equal(s.sats[1].reject, "pseudorange out of range");
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  // A satellite without ephemeris is reported, not fatal.
  Scenario sc3 = make(false);
  sc3.epoch.sats[0].sat.prn = 32;
  s = solve_spp(sc3.epoch, sc3.nav, sc3.cfg, Eigen::Vector3d::Zero());
  assert_string_equal(s.sats[0].reject, "no ephemeris");
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
}

static void test_two_systems_isb(void **) {
  Scenario sc = make(true, 17.25);
  const Solution s = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_true(s.valid);
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  assert_near(s.isb_m, 17.25, 1e-3);
  assert_int_equal(s.dof, s.n_sats - 5);
  // BDS only: the clock is the BDS one (truth + bias).
  sc.cfg.use_gps = false;
  const Solution b = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_near(b.clock_bias_m, kClock_m + 17.25, 1e-3);
}

static void test_engine_order_and_seed(void **) {
  Scenario sc = make(false);
  EngineConfig c;
  c.spp.iono = IonoModel::None;
  c.spp.tropo = TropoModel::None;
  Engine eng(c);
  eng.nav() = sc.nav;
  Solution s;
  assert_true(eng.solve(sc.epoch, s) == SolveStatus::Ok);
  const int cold_iterations = s.iterations;
  assert_true(eng.solve(sc.epoch, s) == SolveStatus::OutOfOrder);  // same epoch again
  ObsEpoch later = sc.epoch;
  later.time = kT + 1e-3;  // 1 ms later: nearly the same ranges, seeded from the last fix
  assert_true(eng.solve(later, s) == SolveStatus::Ok);
  assert_true(s.iterations < cold_iterations);
}

// The synthetic sky with the broadcast ionosphere and the standard troposphere on (the
// pseudoranges stay model-free: the models then move the fix by metres).
static Scenario with_models() {
  Scenario sc = make(false);
  sc.cfg.iono = IonoModel::Klobuchar;
  sc.cfg.tropo = TropoModel::Saastamoinen;
  sc.nav.gps_iono.alpha = {1.2e-8, 1.5e-8, -6.0e-8, -1.2e-7};
  sc.nav.gps_iono.beta = {1.0e5, 1.2e5, -6.6e4, -5.2e5};
  sc.nav.gps_iono.valid = true;
  return sc;
}

// The pointing and atmosphere are reused within kPointingReuse_m (1 m) of where they were
// computed, the troposphere's height dependence carried to first order. With the models on
// (standard atmosphere: 3e-4 m of zenith delay per metre of height), fixes seeded 0.9 m away
// (reused to the end), 40 m away (computed again near the fix) and at the Earth's centre (a
// cold start) must agree as the reuse claims: each row's model within 2e-5 m, so the fix
// within 2e-5 m x sqrt(n) x GDOP, times 3 for the elevation weights' spread. Reusing the
// slant delay as it was, without its height rate, moves the 0.9 m seed's fix by 0.8 mm.
static void test_pointing_reuse_is_invisible(void **) {
  const Scenario sc = with_models();
  const Solution cold = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  // FULL and converged; not valid: the broadcast ionosphere's sigma puts the HPL above 40 m.
  assert_int_equal(static_cast<int>(cold.mode), static_cast<int>(SolutionMode::Full));
  // The models move the fix by metres: a reuse that kept the seed's models would show.
  assert_true((cold.position_m - kTruth).norm() > 1.0);
  const double bound_m = 2e-5 * std::sqrt(static_cast<double>(cold.n_sats)) * cold.dop.gdop * 3.0;
  const Eigen::Vector3d dir = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  for (double offset_m : {0.9, 40.0}) {
    const Solution s = solve_spp(sc.epoch, sc.nav, sc.cfg, cold.position_m + offset_m * dir);
    assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
    const double d = (s.position_m - cold.position_m).norm();
    if (!(d <= bound_m))
      fail_msg("seed %.1f m away: %.3g m from the cold start (bound %.3g m)", offset_m, d, bound_m);
  }
}

// Within the pointing's metre the solver carries its rows along a step instead of
// linearising again. Carried and relinearised fits must agree to the second-order terms the
// carrying leaves out (|dx|^2 / (2 x range) per row, 2e-8 m for a 0.9 m step): leaving out
// the troposphere's height rate (up to 3e-3 m per metre along a low slant) or the Earth's turn
// with the range (6.5e-6 m per metre) shows far above that.
static void test_carried_rows_match_relinearisation(void **) {
  const Scenario sc = with_models();
  const Solution cold = solve_spp(sc.epoch, sc.nav, sc.cfg, Eigen::Vector3d::Zero());
  for (const Eigen::Vector3d &dir :
       {Eigen::Vector3d(0.3, -0.8, 0.5), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0)}) {
    const Eigen::Vector3d seed = cold.position_m + 0.9 * dir.normalized();
    const Solution carried = solve_spp(sc.epoch, sc.nav, sc.cfg, seed);
    always_relinearise = true;
    const Solution fresh = solve_spp(sc.epoch, sc.nav, sc.cfg, seed);
    always_relinearise = false;
    assert_int_equal(carried.iterations, fresh.iterations);
    assert_int_equal(carried.n_sats, fresh.n_sats);
    const double d = (carried.position_m - fresh.position_m).norm();
    if (!(d < 1e-7)) fail_msg("carried fit %.3g m from the relinearised one", d);
    assert_near(carried.clock_bias_m, fresh.clock_bias_m, 1e-7);
    // chi2 moves by 2 sum v dv / var: sqrt(chi2 n) x 2e-7 m / sigma (metres) at most.
    assert_near(carried.chi2, fresh.chi2, 1e-6);
    assert_near(carried.dop.gdop, fresh.dop.gdop, 1e-9);
    assert_near(carried.hpl_m, fresh.hpl_m, 1e-7);
    for (size_t i = 0; i < fresh.sats.size(); ++i) {
      assert_near(carried.sats[i].residual_m, fresh.sats[i].residual_m, 1e-7);
      assert_near(carried.sats[i].tropo_m, fresh.sats[i].tropo_m, 1e-7);
    }
  }
}

// The epoch's ephemerides with one satellite's record changed: finite fields (the store takes
// them) whose orbit nonetheless evaluates to NaN or infinity.
static NavContext nav_with(const Scenario &sc, size_t index, void (*poison)(Ephemeris &)) {
  NavContext nav;
  for (size_t i = 0; i < sc.epoch.sats.size(); ++i) {
    Ephemeris e = *sc.nav.ephemerides.select(sc.epoch.sats[i].sat, sc.epoch.time);
    if (i == index) poison(e);
    assert_null(nav.ephemerides.add(e));
  }
  return nav;
}

static void test_non_finite_satellite_is_dropped(void **) {
  // One satellite whose model is not finite is rejected with its reason; it must not poison
  // the solve of the others (it once made every epoch that tracked it TOO_FEW_SATS).
  const Scenario sc = make(false);
  // Mean motion 1e306 rad/s, 7000 s from toe: the mean anomaly overflows, the state is NaN.
  NavContext nav = nav_with(sc, 0, [](Ephemeris &e) {
    e.delta_n_radps = 1e306;
    e.toe = e.toc = e.toe - 7000.0;
    e.toe_sow_s -= 7000.0;
  });
  Solution s = solve_spp(sc.epoch, nav, sc.cfg, Eigen::Vector3d::Zero());
  assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
  assert_string_equal(s.sats[0].reject, "ephemeris not evaluable");
  assert_false(s.sats[0].used);
  assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  assert_int_equal(s.n_sats, static_cast<int>(sc.epoch.sats.size()) - 1);
  // An orbit of 1e200 m: a finite state whose range overflows, so its line of sight and its
  // elevation are NaN (a NaN elevation passes a mask test written el < mask).
  nav = nav_with(sc, 1, [](Ephemeris &e) { e.sqrt_a_sqrtm = 1e100; });
  for (const Eigen::Vector3d &seed : {Eigen::Vector3d(Eigen::Vector3d::Zero()), kTruth}) {
    s = solve_spp(sc.epoch, nav, sc.cfg, seed);
    assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
    assert_string_equal(s.sats[1].reject, "satellite geometry not finite");
    assert_false(s.sats[1].used);
    assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
    assert_true(s.covariance_m2.allFinite());
  }
  // A clock polynomial that overflows (af2 1e300 s/s^2, every field finite): the clock is
  // not a number, and the transmission time taken from it was undefined behaviour (a NaN week
  // count, found by fuzz_lcm_ephemeris).
  {
    const NavContext bad_clock = nav_with(sc, 2, [](Ephemeris &e) {
      e.af2_sps2 = 1e300;
      e.toc = e.toc - 7000.0;
    });
    s = solve_spp(sc.epoch, bad_clock, sc.cfg, kTruth);
    assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
    assert_string_equal(s.sats[2].reject, "satellite clock not plausible");
    assert_near((s.position_m - kTruth).norm(), 0.0, 1e-3);
  }
  // Through the engine, epoch after epoch.
  EngineConfig c;
  c.spp.iono = IonoModel::None;
  c.spp.tropo = TropoModel::None;
  Engine eng(c);
  eng.nav() = nav;
  ObsEpoch ep = sc.epoch;
  for (int k = 0; k < 3; ++k) {
    ep.time = kT + 1e-6 * k;  // the ranges are kT's: a microsecond changes them by < 1 mm
    assert_true(eng.solve(ep, s) == SolveStatus::Ok);
    assert_near((s.position_m - kTruth).norm(), 0.0, 1e-2);
  }
}

static void test_engine_seeds_from_trusted_only(void **) {
  // A fix the engine does not trust (here every FULL fix is PDOP_HIGH) may be the wrong one
  // of two solutions: it must not become the next epoch's starting point.
  Scenario sc = make(false);
  EngineConfig c;
  c.spp.iono = IonoModel::None;
  c.spp.tropo = TropoModel::None;
  c.spp.max_pdop = 0.5;
  Engine eng(c);
  eng.nav() = sc.nav;
  Solution s;
  assert_true(eng.solve(sc.epoch, s) == SolveStatus::Ok);
  assert_int_equal(static_cast<int>(s.mode), static_cast<int>(SolutionMode::Full));
  assert_true(s.flags & kFlagPdopHigh);
  assert_false(s.trusted);
  assert_near(eng.last_position().norm(), 0.0, 0);
  // A trusted one does.
  c.spp.max_pdop = 6.0;
  Engine ok(c);
  ok.nav() = sc.nav;
  assert_true(ok.solve(sc.epoch, s) == SolveStatus::Ok);
  assert_true(s.trusted);
  assert_near((ok.last_position() - s.position_m).norm(), 0.0, 0);
}

static void test_mirror_prior_radius(void **) {
  // Where the receiver may be an hour after its last trusted fix (sigma 2 m): bounded by the
  // dynamics' speed (it was 100 m/s whatever the dynamics: 360 km for a static antenna).
  EngineConfig c;
  c.filter.dynamics = Dynamics::Static;
  assert_near(mirror_prior_radius_m(c, 2.0, 3600.0), 10.0 + 50.0 + 1.0 * 3600.0, 1e-9);
  c.filter.dynamics = Dynamics::Pedestrian;
  assert_near(mirror_prior_radius_m(c, 2.0, 3600.0), 60.0 + 10.0 * 3600.0, 1e-9);
  c.filter.dynamics = Dynamics::Vehicle;
  assert_near(mirror_prior_radius_m(c, 2.0, 3600.0), 60.0 + 100.0 * 3600.0, 1e-9);
  // The configured bound caps every model.
  c.spp.max_speed_mps = 5.0;
  c.filter.dynamics = Dynamics::Pedestrian;
  assert_near(mirror_prior_radius_m(c, 2.0, 3600.0), 60.0 + 5.0 * 3600.0, 1e-9);
  // Past 1000 km the last fix tells nothing: no prior (the mirror is then flagged).
  c.spp.max_speed_mps = 100.0;
  c.filter.dynamics = Dynamics::Vehicle;
  assert_true(std::isfinite(mirror_prior_radius_m(c, 2.0, 9000.0)));
  assert_true(std::isnan(mirror_prior_radius_m(c, 2.0, 12000.0)));
}

// P(chi'^2(1, lambda) <= x) in closed form: |Z + sqrt(lambda)| <= sqrt(x).
static double ncx2_cdf_1dof(double lambda, double x) {
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  return phi(std::sqrt(x) - std::sqrt(lambda)) - phi(-std::sqrt(x) - std::sqrt(lambda));
}

static void test_detectable_lambda_remembers_by_arguments(void **) {
  // The search is remembered per dof: a threshold or missed-detection probability that
  // changes must still give that argument's own root, whatever came before it.
  const struct {
    double x, p_md;
  } calls[] = {{3.841, 0.1}, {6.635, 0.1}, {3.841, 1e-3}, {3.841, 0.1}, {6.635, 1e-3}};
  double first = 0;
  for (const auto &c : calls) {
    const double lambda = apvt::detectable_lambda(1, c.x, c.p_md);
    assert_near(ncx2_cdf_1dof(lambda, c.x), c.p_md, 1e-6 * c.p_md + 1e-9);
    if (&c == &calls[0]) first = lambda;
  }
  assert_true(apvt::detectable_lambda(1, 3.841, 0.1) == first);
}

// Three degrees of freedom in closed form too (the noncentral chi's density integrated):
// F = Phi(s - mu) - Phi(-s - mu) - (phi(s - mu) - phi(s + mu)) / mu, s = sqrt(x), mu = sqrt(lambda).
static void test_detectable_lambda_three_dof(void **) {
  const auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  const auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  for (double x : {7.815, 11.345, 16.266})
    for (double p_md : {0.1, 1e-3, 1e-5}) {
      const double lambda = apvt::detectable_lambda(3, x, p_md);
      const double s = std::sqrt(x), mu = std::sqrt(lambda);
      const double cdf = Phi(s - mu) - Phi(-s - mu) - (phi(s - mu) - phi(s + mu)) / mu;
      assert_near(cdf, p_md, 1e-6 * p_md + 1e-12);
    }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_recovers_truth),
      cmocka_unit_test(test_excludes_single_fault),
      cmocka_unit_test(test_solve_into_reused_solution),
      cmocka_unit_test(test_too_few_and_bad_values),
      cmocka_unit_test(test_two_systems_isb),
      cmocka_unit_test(test_engine_order_and_seed),
      cmocka_unit_test(test_pointing_reuse_is_invisible),
      cmocka_unit_test(test_carried_rows_match_relinearisation),
      cmocka_unit_test(test_non_finite_satellite_is_dropped),
      cmocka_unit_test(test_engine_seeds_from_trusted_only),
      cmocka_unit_test(test_mirror_prior_radius),
      cmocka_unit_test(test_detectable_lambda_remembers_by_arguments),
      cmocka_unit_test(test_detectable_lambda_three_dof)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
