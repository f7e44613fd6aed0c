// Clock stability statistics and noise identification (NIST SP 1065, W. J. Riley,
// "Handbook of Frequency Stability Analysis", 2008, cited by equation number where the
// equation is one of its numbered ones, otherwise by topic): overlapping and modified Allan
// deviation, time deviation, Barnes' B1 and R(n) noise identification, EDF. The paper (Li Bo
// et al., JEIT 2018, sec. 3.2, eq. 6) identifies the receiver clock's dominant noise with B1 to
// choose its predictor (aiding/clock_predictor). The statistics take the time error x in
// seconds (the NIST convention).
#pragma once

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "gnss/types.hpp"

namespace apvt {

// ---------------------------------------------------------------------------------------------
// Stability statistics (NIST SP 1065 sec. 5.2, "variances")

/// Deviations at one averaging time tau = m * tau0.
struct StabilityPoint {
  int m = 0;
  double tau_s = 0.0;
  double adev = kNaN;    ///< overlapping Allan deviation (SP 1065 eq. 14)
  long n_adev = 0;       ///< number of second differences that entered the sum
  double mdev = kNaN;    ///< modified Allan deviation (SP 1065 eq. 16)
  long n_mdev = 0;       ///< number of (m-sample averaged) second differences in the sum
  double tdev_s = kNaN;  ///< time deviation tau / sqrt(3) * MDEV (SP 1065 eq. 17), s
};

struct StabilityTable {
  double tau0_s = 0.0;
  size_t n_samples = 0;  ///< phase samples including gaps
  size_t n_valid = 0;    ///< finite phase samples
  std::vector<StabilityPoint> points;
  /// The point with the given m, or nullptr.
  const StabilityPoint *at_m(int m) const;
};

/// Overlapping Allan deviation from phase (time-error) data x [s] sampled every tau0 [s]
/// (SP 1065 eq. 14, phase form):
///   AVAR(tau) = 1 / (2 m^2 tau0^2 (N - 2m)) * sum_{i=1}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2.
/// Gaps are NaN samples; a second difference that touches one is left out and the divisor is
/// the number of terms actually summed (returned in n_terms). NaN when no term is left.
double overlapping_adev(const std::vector<double> &x_s, double tau0_s, int m,
                        long *n_terms = nullptr);

/// Modified Allan deviation (SP 1065 eq. 16):
///   MVAR(tau) = 1 / (2 m^4 tau0^2 (N - 3m + 1)) *
///               sum_{j=1}^{N-3m+1} ( sum_{i=j}^{j+m-1} (x_{i+2m} - 2 x_{i+m} + x_i) )^2.
/// The inner average over m phase points suppresses white PM (MDEV ~ tau^-1.5 there, against
/// ADEV ~ tau^-1), which is what lets MVAR/AVAR separate white from flicker PM. An outer term
/// whose inner sum touches a NaN is left out.
double modified_adev(const std::vector<double> &x_s, double tau0_s, int m, long *n_terms = nullptr);

/// Averaging factors 1, 2, 4, 8, ... up to n_samples / 4 (at least four tau-intervals in the
/// data, SP 1065's usual limit for the octave table).
std::vector<int> octave_factors(size_t n_samples);

/// ADEV, MDEV and TDEV at the octave factors (or at the given ones).
StabilityTable stability_table(const std::vector<double> &x_s, double tau0_s,
                               const std::vector<int> &factors = {});

// ---------------------------------------------------------------------------------------------
// Noise identification (SP 1065: power-law noise model; noise identification by B1 and R(n))

/// Power-law noise types. S_y(f) ~ f^alpha; the Allan variance goes as tau^mu with
/// mu = -alpha - 1 for -3 < alpha < 1 and mu = -2 for alpha >= 1 (SP 1065, power-law noise table):
///   white PM alpha=2, mu=-2; flicker PM alpha=1, mu=-2; white FM alpha=0, mu=-1;
///   flicker FM alpha=-1, mu=0; random-walk FM alpha=-2, mu=1; random-run FM alpha=-3, mu=2
///   (the last also stands for a linear frequency drift, which B1 sees the same way).
enum class NoiseType {
  Unknown,
  WhitePM,
  FlickerPM,
  WhiteOrFlickerPM,  ///< mu = -2 but R(n) could not be evaluated
  WhiteFM,
  FlickerFM,
  RandomWalkFM,
  RandomRunFM,
};

const char *noise_name(NoiseType t);
/// The Allan-variance exponent mu of a noise type (NaN for Unknown).
double noise_mu(NoiseType t);

/// Barnes' first bias function B1(N, r=1, mu): the expected ratio of the N-sample (classical)
/// variance of N adjacent frequency averages to the two-sample (Allan) variance (Barnes 1969,
/// NBS TN 375; SP 1065, bias functions; Howe et al. 2000, Table 3; the paper's eq. 6):
///   B1 = N (1 - N^mu) / (2 (N - 1) (1 - 2^mu))            mu != 0,
///   B1 = N ln N / (2 (N - 1) ln 2)                         mu = 0 (the limit mu -> 0).
/// Closed forms: mu=-2: 2(N+1)/(3N); mu=-1: 1; mu=1: N/2; mu=2: N(N+1)/6 (derivation in
/// clock.cpp). B1(2, mu) = 1 for every mu.
double b1_theory(long n, double mu);

/// Measured B1 at tau = m tau0 (the paper's eq. 6): N non-overlapping frequency averages
/// y_k = (x_{(k+1)m} - x_{km}) / (m tau0), their classical variance (divisor N-1) over the
/// overlapping Allan variance at the same tau (the better estimate of the two-sample
/// variance's expectation). Averages that touch a gap are left out.
struct B1Measurement {
  double b1 = kNaN;
  long n = 0;  ///< number of frequency averages used
  double classical_var = kNaN;
  double allan_var = kNaN;
};
/// known: a stability_table of the same x_s, whose deviations are used where it has them
/// (the identification runs beside the table and would otherwise compute them again).
B1Measurement b1_measured(const std::vector<double> &x_s, double tau0_s, int m,
                          const StabilityTable *known = nullptr);

/// Expected R(n) = MVAR/AVAR at tau = n tau0 for the two mu = -2 noises (SP 1065, R(n) noise
/// identification, after its AVAR and MVAR tables; NIST TN 1337 Fig. 2): white PM 1/n; flicker PM
/// 3.37 / (1.038 + 3 ln(2 pi f_h tau)) with the measurement bandwidth f_h = 1/(2 tau0), the
/// Nyquist frequency of sampled data (an assumption: SP 1065 leaves f_h to the user).
double rn_theory(NoiseType t, int n);

struct NoiseId {
  NoiseType type = NoiseType::Unknown;
  double mu = kNaN;
  double tau_s = 0.0;
  int m = 0;
  long n = 0;  ///< N of the B1 measurement
  double b1_measured = kNaN;
  /// B1(N, mu) for mu = -2, -1, 0, 1, 2 with the noise each stands for (-2: white/flicker PM).
  std::vector<std::pair<double, double>> b1_table;  ///< (mu, B1)
  // R(n) separation of white from flicker PM, when B1 says mu = -2:
  int rn_n = 0;  ///< averaging factor where R was measured (0: not measured)
  double rn_measured = kNaN;
  double rn_white_pm = kNaN, rn_flicker_pm = kNaN;
};

/// Dominant noise at tau = m tau0: the measured B1 is compared with B1(N, mu) for the same N and
/// the nearest on a log scale wins (so the decision boundaries are the geometric means of
/// neighbouring theoretical values, as in allantools and Howe et al. 2000). For mu = -2,
/// R(n) = MVAR/AVAR decides between white and flicker PM (SP 1065, R(n) method). R(1) = 1
/// for every noise, and at n = 2 the two theoretical values are within 3 %, so R is measured
/// at n = max(m, rn_min_n) (default 8, where white PM gives 0.125 and flicker PM 0.31): this
/// assumes the PM noise type does not change between tau and n tau0.
/// known as for b1_measured.
NoiseId identify_noise(const std::vector<double> &x_s, double tau0_s, int m,
                       const StabilityTable *known = nullptr, int rn_min_n = 8);

// ---------------------------------------------------------------------------------------------
// Confidence of the ADEV estimate (SP 1065, confidence intervals)

/// Equivalent degrees of freedom of the overlapping ADEV for N phase points at factor m, the
/// simple fitting formulas given in SP 1065 (Howe, Allan & Barnes 1981, "Properties of signal
/// sources and measurement methods", Proc. 35th FCS):
///   white PM    (N+1)(N-2m) / (2(N-m))
///   flicker PM  exp( sqrt( ln((N-1)/(2m)) ln((2m+1)(N-1)/4) ) )
///   white FM    (3(N-1)/(2m) - 2(N-2)/N) * 4m^2/(4m^2+5)
///   flicker FM  m=1: 2(N-2)/(2.3N-4.9);  m>=2: 5N^2/(4m(N+3m))
///   RW FM       (N-2)/m * ((N-1)^2 - 3m(N-1) + 4m^2) / (N-3)^2
/// The variance estimate is then chi-square with that many degrees of freedom: its relative
/// standard deviation is sqrt(2/edf), the deviation's about 1/sqrt(2 edf). NaN for other types.
double oadev_edf(NoiseType t, size_t n, int m);


}  // namespace apvt
