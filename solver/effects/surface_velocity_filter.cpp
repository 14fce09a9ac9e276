#include "solver/effects/surface_velocity_filter.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace jetsph {

namespace {
constexpr double kMinRcond = 1e-3;  // the fit's bound on the reciprocal condition number (1-norm)

template <int N>
using Square = Eigen::Matrix<double, N, N>;
template <int N>
using Column = Eigen::Matrix<double, N, 1>;

// A = L L^T for a symmetric A, written out for the fixed size (Eigen's LLT and LDLT go through
// their dynamic-size kernels); false, as for Eigen's LLT, where a pivot is not positive.
template <int N>
bool cholesky(const Square<N>& A, Square<N>& L) {
  for (int c = 0; c < N; ++c) {
    double d = A(c, c);
    for (int k = 0; k < c; ++k) d -= L(c, k) * L(c, k);
    if (!(d > 0)) return false;
    L(c, c) = std::sqrt(d);
    for (int r = c + 1; r < N; ++r) {
      double e = A(r, c);
      for (int k = 0; k < c; ++k) e -= L(r, k) * L(c, k);
      L(r, c) = e / L(c, c);
    }
  }
  return true;
}

// y = A^-1 e_0 from A = L L^T: L z = e_0, then L^T y = z.
template <int N>
Column<N> first_column_of_inverse(const Square<N>& L) {
  Column<N> y = Column<N>::Zero();
  y[0] = 1 / L(0, 0);
  for (int r = 1; r < N; ++r) {
    double e = 0;
    for (int c = 0; c < r; ++c) e -= L(r, c) * y[c];
    y[r] = e / L(r, r);
  }
  for (int r = N - 1; r >= 0; --r) {
    for (int c = r + 1; c < N; ++c) y[r] -= L(c, r) * y[c];
    y[r] /= L(r, r);
  }
  return y;
}

// True where rcond_1(A) > kMinRcond certainly, without the estimate's solves: A - sigma I positive
// definite (a Cholesky factorisation succeeds) means lambda_min(A) > sigma, and |A^-1|_1 <= sqrt(N) /
// lambda_min, so sigma = sqrt(N) kMinRcond |A|_1 (1 % above, for the factorisation's rounding) is
// enough. The estimate (Higham 1988) is a lower bound of |A^-1|_1: where this holds, it accepts too.
template <int N>
bool certainly_well_conditioned(const Square<N>& A) {
  const double sigma = 1.01 * std::sqrt(static_cast<double>(N)) * kMinRcond * A.cwiseAbs().colwise().sum().maxCoeff();
  Square<N> L;
  return cholesky<N>(A - sigma * Square<N>::Identity(), L);
}

// Least-squares fit at x_i of the block of the first N monomials: true and v_fit where the
// neighbourhood fixes it (not an isolated particle, a pair, a thin filament): rcond_1 > kMinRcond.
// v_fit = e_0^T M^-1 B = (M^-1 e_0)^T B (M symmetric): one solve for the one row needed, by
// Cholesky where the certificate holds (M is then positive definite and well conditioned), else by
// Eigen's LDLT, whose condition estimate decides.
template <int N>
bool solve_fit(const Eigen::Matrix<double, 10, 10>& M, const Eigen::Matrix<double, 10, 3>& B, Vec3& v_fit) {
  const Square<N> A = M.topLeftCorner<N, N>();
  Column<N> y;
  Square<N> L;
  if (certainly_well_conditioned(A) && cholesky<N>(A, L)) {
    y = first_column_of_inverse<N>(L);
  } else {
    const Eigen::LDLT<Square<N>> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > kMinRcond)) return false;
    y = ldlt.solve(Column<N>::Unit(0));
  }
  v_fit = B.topRows<N>().transpose() * y;
  return true;
}
}  // namespace

namespace {
// The exponents of the monomials p = (1, d, d_x^2, d_y^2, d_z^2, d_x d_y, d_x d_z, d_y d_z).
constexpr int kPower[10][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 0},
                               {0, 2, 0}, {0, 0, 2}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};

// M(r, c) = sum w p_r p_c is the moment of the product monomial: of the 55 entries of the lower
// triangle only 35 differ. first[r][c]: the earlier entry (r', c') with the same product, or (r, c).
struct SameMoment {
  int r[10][10], c[10][10];
  constexpr SameMoment() : r{}, c{} {
    for (int a = 0; a < 10; ++a)
      for (int b = 0; b <= a; ++b) {
        r[a][b] = a, c[a][b] = b;
        for (int a2 = 0; a2 <= a; ++a2)
          for (int b2 = 0; b2 <= a2 && (a2 < a || b2 < b); ++b2) {
            bool same = true;
            for (int k = 0; k < 3; ++k) same = same && kPower[a][k] + kPower[b][k] == kPower[a2][k] + kPower[b2][k];
            if (same && r[a][b] == a && c[a][b] == b) r[a][b] = a2, c[a][b] = b2;
          }
      }
  }
};
constexpr SameMoment kSame;

double dot(const double* a, const double* b, int m) {
  double sum = 0;
#pragma omp simd reduction(+ : sum)
  for (int k = 0; k < m; ++k) sum += a[k] * b[k];
  return sum;
}
}  // namespace

void surface_velocity_change(const State& s, const Neighbours& nb, const VelocityFilter& eps,
                             std::vector<Vec3>& dv_out) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const std::vector<Vec3>& vel = f.v;  // every fit reads the unfiltered velocities: independent of the order
  dv_out.assign(f.size(), Vec3::Zero());
  const double w0 = s.kernel.W(0.0), inv_d0 = 1.0 / s.d0;
#pragma omp parallel
  {
    // The row's samples (i itself, then its support pairs) by column: the 10 monomials, the weight
    // times each, and the velocity components. The normal equations are then dot products over the
    // samples (vector loops). Double precision throughout, the offsets from the positions: the
    // filter leaves fields of degree two unchanged to round-off.
    std::vector<double> buffer;
#pragma omp for schedule(static, kPairChunk)
    for (std::size_t i = 0; i < f.size(); ++i) {
      if ((!f.surface[i] && !f.near_surface[i]) || f.driven[i]) continue;
      const int m = 1 + static_cast<int>(P.end(i) - P.begin(i));
      buffer.resize(static_cast<std::size_t>(24 * m));
      double* p[10];
      double* wp[10];
      double* v[3];
      for (int c = 0; c < 10; ++c) p[c] = buffer.data() + c * m, wp[c] = buffer.data() + (10 + c) * m;
      for (int q = 0; q < 3; ++q) v[q] = buffer.data() + (20 + q) * m;
      double* w = buffer.data() + 23 * m;
      // Monomials p = (1, d, d_x^2, d_y^2, d_z^2, d_x d_y, d_x d_z, d_y d_z), d = (x_j - x_i)/d0,
      // weights W_ij (W(0) for i itself): M = sum w p p^T, B = sum w p v^T; the linear fit is the
      // leading 4 x 4 block of the quadratic one.
      for (int c = 0; c < 10; ++c) p[c][0] = c == 0 ? 1.0 : 0.0;
      w[0] = w0;
      for (int q = 0; q < 3; ++q) v[q][0] = vel[i][q];
      int row = 1;
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k, ++row) {
        const std::uint32_t j = P.j(k);
        const Vec3 d = inv_d0 * s.box.minimum_image(f.x[j] - f.x[i]);
        const double dx = d.x(), dy = d.y(), dz = d.z();
        p[0][row] = 1.0, p[1][row] = dx, p[2][row] = dy, p[3][row] = dz;
        p[4][row] = dx * dx, p[5][row] = dy * dy, p[6][row] = dz * dz;
        p[7][row] = dx * dy, p[8][row] = dx * dz, p[9][row] = dy * dz;
        w[row] = P.W(k);
        for (int q = 0; q < 3; ++q) v[q][row] = vel[j][q];
      }
      for (int c = 0; c < 10; ++c)
#pragma omp simd
        for (int k = 0; k < m; ++k) wp[c][k] = w[k] * p[c][k];
      Eigen::Matrix<double, 10, 10> M;
      Eigen::Matrix<double, 10, 3> B;
      for (int r = 0; r < 10; ++r) {
        for (int c = 0; c <= r; ++c) {
          const int r0 = kSame.r[r][c], c0 = kSame.c[r][c];
          M(r, c) = M(c, r) = r0 == r && c0 == c ? dot(wp[r], p[c], m) : M(r0, c0);
        }
        for (int q = 0; q < 3; ++q) B(r, q) = dot(wp[r], v[q], m);
      }
      // The linear fit is solved only where it is used: for its own part, or in place of a quadratic
      // fit that the neighbourhood cannot fix.
      Vec3 v1, v2;
      const bool quadratic = eps.quadratic > 0 && solve_fit<10>(M, B, v2);
      const bool in_place = eps.quadratic > 0 && !quadratic;  // too few neighbours for a quadratic
      Vec3 dv = quadratic ? Vec3(eps.quadratic * (v2 - vel[i])) : Vec3::Zero();
      if ((eps.linear > 0 || in_place) && solve_fit<4>(M, B, v1)) {
        dv += eps.linear * (v1 - vel[i]);
        if (in_place) dv += eps.quadratic * (v1 - vel[i]);
      }
      dv_out[i] = dv;
    }
  }
}

}  // namespace jetsph
