#include "solver/incompressibility/constraint_jacobian.hpp"

#include "solver/core/support_pairs.hpp"

namespace jetsph {

namespace {
// The pair sums of one row i over its support pairs (g_ij = g_k x_ij) in local scalars: the
// accumulators must stay in registers (as Eigen vectors, or sums the compiler kept on the stack,
// every pair waited on a store-to-load round trip).

// sum_j lambda_j L_j g_ij (corrected) or sum_j lambda_j g_ij.
template <bool Corrected>
Vec3 transposed_row(const SupportPairs& P, std::size_t i, const double* lambda, const Eigen::Matrix3d* L) {
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  double d0 = 0, d1 = 0, d2 = 0;
#pragma omp simd reduction(+ : d0, d1, d2)
  for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
    const std::uint32_t j = js[k];
    const double w = lambda[j] * gk[k];
    const double g0 = w * x0[k], g1 = w * x1[k], g2 = w * x2[k];
    if constexpr (Corrected) {
      const double* Lj = L[j].data();  // column-major
      d0 += Lj[0] * g0 + Lj[3] * g1 + Lj[6] * g2;
      d1 += Lj[1] * g0 + Lj[4] * g1 + Lj[7] * g2;
      d2 += Lj[2] * g0 + Lj[5] * g1 + Lj[8] * g2;
    } else {
      d0 += g0;
      d1 += g1;
      d2 += g2;
    }
  }
  return {d0, d1, d2};
}

// Corrected: tr(L_i^T Q), Q = sum_j y_j g_ij^T, i.e. sum_j (L_i g_ij) . y_j; else sum_j g_ij . y_j.
template <bool Corrected>
double row_product(const SupportPairs& P, std::size_t i, const Vec3* y, const Eigen::Matrix3d* L) {
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  if constexpr (Corrected) {
    double q00 = 0, q01 = 0, q02 = 0, q10 = 0, q11 = 0, q12 = 0, q20 = 0, q21 = 0, q22 = 0;
#pragma omp simd reduction(+ : q00, q01, q02, q10, q11, q12, q20, q21, q22)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double* yj = y[js[k]].data();
      const double g0 = gk[k] * x0[k], g1 = gk[k] * x1[k], g2 = gk[k] * x2[k];
      q00 += yj[0] * g0, q01 += yj[0] * g1, q02 += yj[0] * g2;
      q10 += yj[1] * g0, q11 += yj[1] * g1, q12 += yj[1] * g2;
      q20 += yj[2] * g0, q21 += yj[2] * g1, q22 += yj[2] * g2;
    }
    const double* Li = L[i].data();  // column-major: L(r, q) = Li[r + 3 q]
    return Li[0] * q00 + Li[3] * q01 + Li[6] * q02 + Li[1] * q10 + Li[4] * q11 + Li[7] * q12 + Li[2] * q20 +
           Li[5] * q21 + Li[8] * q22;
  } else {
    double sum = 0;
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double* yj = y[js[k]].data();
      sum += gk[k] * (x0[k] * yj[0] + x1[k] * yj[1] + x2[k] * yj[2]);
    }
    return sum;
  }
}
}  // namespace

void ConstraintJacobian::prepare(const State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>* L) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  L_ = L;
  G_.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 G = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) G += P.g(k) * P.x(k);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) G += P.wall_g(k) * P.wall_x(k);
    G_[i] = G;
  }
}

void ConstraintJacobian::transpose_product(const State& s, const SupportPairs& P, const std::vector<double>& lambda,
                                           std::vector<Vec3>& y) const {
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
  y.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) {  // prescribed motion: a moving wall for the others
      y[i] = Vec3::Zero();
      continue;
    }
    const Vec3 d = L_ ? Vec3(transposed_row<true>(P, i, lambda.data(), L_->data()) + lambda[i] * ((*L_)[i] * G_[i]))
                      : Vec3(transposed_row<false>(P, i, lambda.data(), nullptr) + lambda[i] * G_[i]);
    y[i] = c * d;
  }
}

void ConstraintJacobian::normal_product(const State& s, const SupportPairs& P, const std::vector<std::uint8_t>& active,
                                        const std::vector<double>& p, std::vector<double>& Ap) {
  transpose_product(s, P, p, y_);
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
  const double eps = regularisation(s);
  Ap.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!active[i]) {
      Ap[i] = 0;
      continue;
    }
    const double sum = L_ ? ((*L_)[i] * G_[i]).dot(y_[i]) - row_product<true>(P, i, y_.data(), L_->data())
                          : G_[i].dot(y_[i]) - row_product<false>(P, i, y_.data(), nullptr);
    Ap[i] = c * sum + eps * p[i];
  }
}

}  // namespace jetsph
