#include "aiding/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace apvt {

namespace {

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Stability statistics

const StabilityPoint *StabilityTable::at_m(int m) const {
  for (const StabilityPoint &p : points)
    if (p.m == m) return &p;
  return nullptr;
}

namespace {

struct Deviations {
  double adev = kNaN, mdev = kNaN;
  long n_adev = 0, n_mdev = 0;
};

// Both deviations at factor m in one pass over the second differences
// d_i = x[i+2m] - 2 x[i+m] + x[i] (i < N - 2m): the overlapping ADEV from their squares, the
// modified one from the squares of their sums over m consecutive i (a sliding window, so
// O(N) per factor, with a count of the differences in it that touch a gap: such windows are
// skipped). Nothing is stored: the identification runs every few minutes on hours of log.
// The sums are in double: a sum of N squares loses at most N x 1e-16 of itself (1e-12 for a
// day at 1 Hz), and a run of second differences telescopes to a difference of first
// differences, so the window stays near one phase step's size over m tau0.
Deviations deviations(const std::vector<double> &x, double tau0_s, int m) {
  Deviations out;
  const size_t mm = static_cast<size_t>(std::max(m, 0)), n = x.size();
  if (m < 1 || !(tau0_s > 0) || n <= 2 * mm) return out;
  const size_t L = n - 2 * mm;
  const auto d = [&](size_t i) { return x[i + 2 * mm] - 2.0 * x[i + mm] + x[i]; };
  const bool want_mdev = L >= mm + 1;  // N >= 3m + 1
  double a_sum = 0, m_sum = 0, window = 0;
  // A log without gaps (the usual case) needs no finiteness tests: a loop the compiler keeps
  // tight, with the same sums in the same order.
  if (std::all_of(x.begin(), x.end(), finite)) {
    for (size_t i = 0; i < L; ++i) {
      const double di = d(i);
      a_sum += di * di;
      if (!want_mdev) continue;
      window += di;
      if (i >= mm) window -= d(i - mm);
      if (i + 1 >= mm) m_sum += window * window;
    }
    out.n_adev = static_cast<long>(L);
    out.n_mdev = want_mdev ? static_cast<long>(L - mm + 1) : 0;
  } else {
    long bad = 0;
    for (size_t i = 0; i < L; ++i) {
      const double di = d(i);
      if (finite(di)) {
        a_sum += di * di;
        ++out.n_adev;
        window += di;
      } else {
        ++bad;
      }
      if (!want_mdev) continue;
      if (i >= mm) {
        const double old = d(i - mm);
        if (finite(old))
          window -= old;
        else
          --bad;
      }
      if (i + 1 >= mm && bad == 0) {
        m_sum += window * window;
        ++out.n_mdev;
      }
    }
  }
  const double m2 = static_cast<double>(m) * m, t2 = tau0_s * tau0_s;
  if (out.n_adev > 0) out.adev = std::sqrt(a_sum / out.n_adev / (2.0 * m2 * t2));
  if (out.n_mdev > 0) out.mdev = std::sqrt(m_sum / out.n_mdev / (2.0 * m2 * m2 * t2));
  return out;
}

}  // namespace

double overlapping_adev(const std::vector<double> &x, double tau0_s, int m, long *n_terms) {
  const Deviations d = deviations(x, tau0_s, m);
  if (n_terms) *n_terms = d.n_adev;
  return d.adev;
}

double modified_adev(const std::vector<double> &x, double tau0_s, int m, long *n_terms) {
  const Deviations d = deviations(x, tau0_s, m);
  if (n_terms) *n_terms = d.n_mdev;
  return d.mdev;
}

std::vector<int> octave_factors(size_t n_samples) {
  std::vector<int> f;
  for (size_t m = 1; m <= n_samples / 4; m *= 2) f.push_back(static_cast<int>(m));
  return f;
}

StabilityTable stability_table(const std::vector<double> &x_s, double tau0_s,
                               const std::vector<int> &factors) {
  StabilityTable t;
  t.tau0_s = tau0_s;
  t.n_samples = x_s.size();
  t.n_valid = static_cast<size_t>(std::count_if(x_s.begin(), x_s.end(), finite));
  const std::vector<int> ms = factors.empty() ? octave_factors(x_s.size()) : factors;
  for (int m : ms) {
    StabilityPoint p;
    p.m = m;
    p.tau_s = m * tau0_s;
    const Deviations d = deviations(x_s, tau0_s, m);
    p.adev = d.adev;
    p.n_adev = d.n_adev;
    p.mdev = d.mdev;
    p.n_mdev = d.n_mdev;
    p.tdev_s = p.tau_s / std::sqrt(3.0) * p.mdev;
    t.points.push_back(p);
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// Noise identification

const char *noise_name(NoiseType t) {
  switch (t) {
    case NoiseType::WhitePM:
      return "white PM";
    case NoiseType::FlickerPM:
      return "flicker PM";
    case NoiseType::WhiteOrFlickerPM:
      return "white/flicker PM";
    case NoiseType::WhiteFM:
      return "white FM";
    case NoiseType::FlickerFM:
      return "flicker FM";
    case NoiseType::RandomWalkFM:
      return "random-walk FM";
    case NoiseType::RandomRunFM:
      return "random-run FM / drift";
    default:
      return "unknown";
  }
}

double noise_mu(NoiseType t) {
  switch (t) {
    case NoiseType::WhitePM:
    case NoiseType::FlickerPM:
    case NoiseType::WhiteOrFlickerPM:
      return -2.0;
    case NoiseType::WhiteFM:
      return -1.0;
    case NoiseType::FlickerFM:
      return 0.0;
    case NoiseType::RandomWalkFM:
      return 1.0;
    case NoiseType::RandomRunFM:
      return 2.0;
    default:
      return kNaN;
  }
}

// Derivation of B1(N, r=1, mu). Model the phase by a process with stationary increments and
// structure function E[(x(t+s) - x(t))^2] = C |s|^(mu+2) (this is what makes AVAR ~ tau^mu).
// With unit tau, y_k = x_{k+1} - x_k, and for lag n >= 1
//   E[(y_j - y_{j+n})^2] = C (2 + 2 n^p - (n+1)^p - (n-1)^p),  p = mu + 2,
// (expand the four-point combination with E[ab] = (D(a) + D(b) - D(a-b)) / 2). The N-sample
// variance is sum_{j<k} (y_j - y_k)^2 / (N (N-1)), so its expectation is
//   C / (N (N-1)) * sum_{n=1}^{N-1} (N - n) (2 - Delta^2 f(n)),  f(n) = n^p,
// and summation by parts gives sum (N-n) Delta^2 f(n) = f(N) - N f(1) = N^p - N, hence
// E[s_N^2] = C (N^2 - N^p) / (N (N-1)). The two-sample variance is E[s_2^2] = C (4 - 2^p) / 2,
// and the ratio is N (1 - N^mu) / (2 (N-1) (1 - 2^mu)) (Barnes 1969). Special cases:
// mu = -1: 1; mu = -2: N (1 - 1/N^2) / (2 (N-1) 3/4) = 2 (N+1) / (3N); mu = 1:
// N (1 - N) / (2 (N-1) (-1)) = N/2; mu = 2: N (1 - N^2) / (2 (N-1) (-3)) = N (N+1) / 6;
// mu -> 0: (1 - N^mu) / (1 - 2^mu) -> ln N / ln 2.
double b1_theory(long n, double mu) {
  if (n < 2 || !finite(mu)) return kNaN;
  if (n == 2) return 1.0;
  const double N = static_cast<double>(n);
  if (std::fabs(mu) < 1e-9) return N * std::log(N) / (2.0 * (N - 1.0) * std::log(2.0));
  return N * (1.0 - std::pow(N, mu)) / (2.0 * (N - 1.0) * (1.0 - std::pow(2.0, mu)));
}

B1Measurement b1_measured(const std::vector<double> &x_s, double tau0_s, int m,
                          const StabilityTable *known) {
  B1Measurement r;
  if (m < 1 || tau0_s <= 0 || x_s.size() < 3) return r;
  const size_t mm = static_cast<size_t>(m);
  std::vector<double> y;
  for (size_t k = 0; (k + 1) * mm < x_s.size(); ++k) {
    const double v = (x_s[(k + 1) * mm] - x_s[k * mm]) / (m * tau0_s);
    if (finite(v)) y.push_back(v);
  }
  r.n = static_cast<long>(y.size());
  if (y.size() < 2) return r;
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double ss = 0.0;
  for (double v : y) ss += (v - mean) * (v - mean);
  r.classical_var = ss / static_cast<double>(y.size() - 1);
  const StabilityPoint *p = known ? known->at_m(m) : nullptr;
  const double adev = p ? p->adev : overlapping_adev(x_s, tau0_s, m);
  r.allan_var = adev * adev;
  if (finite(r.allan_var) && r.allan_var > 0) r.b1 = r.classical_var / r.allan_var;
  return r;
}

double rn_theory(NoiseType t, int n) {
  if (n < 1) return kNaN;
  if (t == NoiseType::WhitePM) return 1.0 / n;
  if (t == NoiseType::FlickerPM) {
    // AVAR = h1 (1.038 + 3 ln(2 pi f_h tau)) / (4 pi^2 tau^2), MVAR = 3.37 h1 / (4 pi^2 tau^2)
    // (= 3 ln(256/27) / (8 pi^2) h1 / tau^2), f_h tau = n / 2.
    return 3.37 / (1.038 + 3.0 * std::log(M_PI * n));
  }
  return kNaN;
}

NoiseId identify_noise(const std::vector<double> &x_s, double tau0_s, int m,
                       const StabilityTable *known, int rn_min_n) {
  NoiseId id;
  id.m = m;
  id.tau_s = m * tau0_s;
  const B1Measurement b = b1_measured(x_s, tau0_s, m, known);
  id.n = b.n;
  id.b1_measured = b.b1;
  static const double kMus[] = {-2.0, -1.0, 0.0, 1.0, 2.0};
  static const NoiseType kTypes[] = {NoiseType::WhiteOrFlickerPM, NoiseType::WhiteFM,
                                     NoiseType::FlickerFM, NoiseType::RandomWalkFM,
                                     NoiseType::RandomRunFM};
  if (b.n >= 2)
    for (double mu : kMus) id.b1_table.push_back({mu, b1_theory(b.n, mu)});
  if (b.n < 3 || !finite(b.b1) || b.b1 <= 0) return id;
  // Nearest on a log scale: the boundaries are the geometric means of neighbouring values.
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < id.b1_table.size(); ++k) {
    const double d = std::fabs(std::log(b.b1) - std::log(id.b1_table[k].second));
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  id.type = kTypes[best];
  id.mu = kMus[best];
  if (id.type != NoiseType::WhiteOrFlickerPM) return id;
  // R(n) = MVAR / AVAR separates the two mu = -2 noises.
  const int n = std::max(m, rn_min_n);
  if (x_s.size() < 3 * static_cast<size_t>(n) + 1) return id;
  const StabilityPoint *p = known ? known->at_m(n) : nullptr;
  const double a = p ? p->adev : overlapping_adev(x_s, tau0_s, n);
  const double md = p ? p->mdev : modified_adev(x_s, tau0_s, n);
  if (!finite(a) || !finite(md) || a <= 0 || md <= 0) return id;
  id.rn_n = n;
  id.rn_measured = (md / a) * (md / a);
  id.rn_white_pm = rn_theory(NoiseType::WhitePM, n);
  id.rn_flicker_pm = rn_theory(NoiseType::FlickerPM, n);
  const double lr = std::log(id.rn_measured);
  id.type = std::fabs(lr - std::log(id.rn_white_pm)) <= std::fabs(lr - std::log(id.rn_flicker_pm))
                ? NoiseType::WhitePM
                : NoiseType::FlickerPM;
  return id;
}

double oadev_edf(NoiseType t, size_t n_phase, int m) {
  const double N = static_cast<double>(n_phase), M = m;
  if (m < 1 || N < 2.0 * M + 1.0) return kNaN;
  double edf = kNaN;
  switch (t) {
    case NoiseType::WhitePM:
      edf = (N + 1.0) * (N - 2.0 * M) / (2.0 * (N - M));
      break;
    case NoiseType::FlickerPM: {
      const double a = std::log((N - 1.0) / (2.0 * M)),
                   b = std::log((2.0 * M + 1.0) * (N - 1.0) / 4.0);
      if (a > 0 && b > 0) edf = std::exp(std::sqrt(a * b));
      break;
    }
    case NoiseType::WhiteFM:
      edf = (3.0 * (N - 1.0) / (2.0 * M) - 2.0 * (N - 2.0) / N) * 4.0 * M * M / (4.0 * M * M + 5.0);
      break;
    case NoiseType::FlickerFM:
      // SP 1065 squares (N - 2) at m = 1; some libraries drop the square, which leaves an
      // EDF near 0.9 whatever N is.
      edf = m == 1 ? 2.0 * (N - 2.0) * (N - 2.0) / (2.3 * N - 4.9)
                   : 5.0 * N * N / (4.0 * M * (N + 3.0 * M));
      break;
    case NoiseType::RandomWalkFM:
      edf = (N - 2.0) / M * ((N - 1.0) * (N - 1.0) - 3.0 * M * (N - 1.0) + 4.0 * M * M) /
            ((N - 3.0) * (N - 3.0));
      break;
    default:
      break;
  }
  return edf > 0 ? edf : kNaN;
}

}  // namespace apvt
