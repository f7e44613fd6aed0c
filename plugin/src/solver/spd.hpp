#pragma once
// Symmetric positive definite solves for the solvers' small normal equations (3 to 5
// unknowns), at compile-time size.
#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace apvt {

// Eigen's Cholesky factorisation (LLT) at compile-time size K: a runtime-sized pivoting LDLT
// and its solves were a tenth of a day's run, a fixed-size LDLT still about 2000
// instructions a call, LLT and a closed-form inverse well under half that. Without pivoting
// the squared diagonal of L holds the pivots of an unpivoted LDLT, which for a symmetric
// positive matrix lie between the extreme eigenvalues: their span is a lower bound of the
// condition number. Reads the top-left K x K block of A (both triangles). Solves A x = b (b
// and x may be null) and gives A^-1 (may be null). False where A is not positive definite or
// its pivots span more than 1 / min_pivot_ratio.
template <int K, class Mat, class Vec>
bool spd_solve(const Mat &A, double min_pivot_ratio, const Vec *b, Vec *x, Mat *inverse) {
  const Eigen::Matrix<double, K, K> a = A.template topLeftCorner<K, K>();
  const Eigen::LLT<Eigen::Matrix<double, K, K>> llt(a);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, K, 1> d = llt.matrixLLT().diagonal().array().square();
  if (!(d.minCoeff() > min_pivot_ratio * d.maxCoeff())) return false;
  if (b && x) *x = llt.solve(b->template head<K>());
  if (inverse) {
    // Up to 4 x 4 Eigen inverts in closed form (cofactors), several times cheaper than K
    // pairs of triangular solves; the factorisation has already vouched for the condition.
    if constexpr (K <= 4)
      *inverse = a.inverse();
    else
      *inverse = llt.solve(Eigen::Matrix<double, K, K>::Identity());
  }
  return true;
}

}  // namespace apvt
