#include "solver/incompressibility/pressure_operators.hpp"

#include <Eigen/LU>

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void PressureOperators::prepare(const State& s, const Neighbours& nb, double dt, double alpha) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  dt_ = dt;
  alpha_ = alpha;
  eta2_ = 0.01 * s.kernel.h * s.kernel.h;
  row_.resize(n);
  L_ = &nb.corrections(s);
  const std::vector<Eigen::Matrix3d>& L = *L_;
  diag_.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    const bool neighbours = P.end(i) > P.begin(i) || P.wall_end(i) > P.wall_begin(i);
    row_[i] = !f.driven[i] && !f.surface[i] && neighbours && 1.0 / L[i].determinant() >= kRowDeterminant;
  }
  // Jacobi diagonal: the neighbours' share of dt (D G)_ii, sum_j V^2 (L_j grad W_ij).(L_i grad W_ij),
  // with L_i for L_j (equal in the bulk; a preconditioner, not the operator): V^2 tr(L_i S L_i^T),
  // S = sum_j grad W_ij grad W_ij^T, and the stabiliser's, a positive scale of every row (the
  // extrapolations' share left out).
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    double dg = 0, sw = 0;
    if (row_[i]) {
      double s00 = 0, s01 = 0, s02 = 0, s11 = 0, s12 = 0, s22 = 0;  // S, symmetric
      const auto add = [&](const Vec3& e) {
        s00 += e[0] * e[0], s01 += e[0] * e[1], s02 += e[0] * e[2];
        s11 += e[1] * e[1], s12 += e[1] * e[2], s22 += e[2] * e[2];
      };
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
        const Vec3 x = P.x(k);
        if (!f.driven[P.j(k)]) add(P.g(k) * x);
        const double r2 = x.squaredNorm();
        sw += -2 * V * P.g(k) * r2 / (r2 + eta2_);
      }
      for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
        const Vec3 x = P.wall_x(k);
        add(P.wall_g(k) * x);
        const double r2 = x.squaredNorm();
        sw += -2 * V * P.wall_g(k) * r2 / (r2 + eta2_);
      }
      Eigen::Matrix3d S;
      S << s00, s01, s02, s01, s11, s12, s02, s12, s22;
      dg = V * V * (L[i] * S * L[i].transpose()).trace();
    }
    const double d = dt * (dg + alpha * sw);
    diag_[i] = d > 0 ? d : 1.0;
  }
  // The walls' extrapolation weights W_wj, the same in every product of the step.
  const auto& WF = nb.wall_fluid();
  if (WF.rows() != s.walls.size()) return;
  wall_W_.resize(WF.index.size());
#pragma omp parallel for schedule(static)
  for (std::size_t w = 0; w < s.walls.size(); ++w)
    for (std::uint32_t k = WF.begin(w); k < WF.end(w); ++k)
      wall_W_[k] = s.kernel.W(s.box.minimum_image(s.walls.x[w] - f.x[WF.index[k]]).norm());
}

void PressureOperators::extrapolate(const State& s, const Neighbours& nb, std::vector<double>& psi,
                                    std::vector<double>& psi_w, bool constants) const {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.driven[i]) continue;
    double sumW = 0, sum = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (f.driven[j]) continue;
      const double W = P.W(k);
      sumW += W;
      sum += W * (psi[j] + (constants ? (dt_ * f.a[j]).dot(P.x(k)) : 0.0));
    }
    psi[i] = sumW > 0 ? sum / sumW : 0.0;
  }
  const auto& WF = nb.wall_fluid();
  psi_w.assign(s.walls.size(), 0.0);
  if (WF.rows() != s.walls.size()) return;
#pragma omp parallel for schedule(static)
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    double sumW = 0, sum = 0;
    for (std::uint32_t k = WF.begin(w); k < WF.end(w); ++k) {
      const std::uint32_t j = WF.index[k];
      const double W = wall_W_[k];
      if (W <= 0) continue;
      sumW += W;
      sum += W * (psi[j] + (constants ? (dt_ * f.a[j]).dot(s.box.minimum_image(s.walls.x[w] - f.x[j])) : 0.0));
    }
    psi_w[w] = sumW > 0 ? sum / sumW : 0.0;
  }
}

void PressureOperators::gradient(const State& s, const Neighbours& nb, const std::vector<double>& psi,
                                 const std::vector<double>& psi_w, std::vector<Vec3>& g) const {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  g.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double pi = psi[i];
    double g0 = 0, g1 = 0, g2 = 0;
#pragma omp simd reduction(+ : g0, g1, g2)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double w = (psi[js[k]] - pi) * gk[k];
      g0 += w * x0[k], g1 += w * x1[k], g2 += w * x2[k];
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const double w = (psi_w[P.w(k)] - pi) * P.wall_g(k);
      const Vec3 x = P.wall_x(k);
      g0 += w * x[0], g1 += w * x[1], g2 += w * x[2];
    }
    g[i] = (*L_)[i] * Vec3(V * g0, V * g1, V * g2);
  }
}

void PressureOperators::constraint(const State& s, const Neighbours& nb, const std::vector<Vec3>& u, bool with_walls,
                                   const std::vector<double>* psi, const std::vector<Vec3>* g,
                                   const std::vector<double>* psi_w, std::vector<double>& d) const {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  const double eta2 = eta2_;
  d.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!row_[i]) {
      d[i] = 0;
      continue;
    }
    const Vec3 ui = u[i];
    // q_ab = sum_j V (u_j - u_i)_a (grad_i W_ij)_b; D_i = sum_ab L_i(b, a)... = sum_ab q_ab L_i(a', b)
    double q00 = 0, q01 = 0, q02 = 0, q10 = 0, q11 = 0, q12 = 0, q20 = 0, q21 = 0, q22 = 0, stab = 0;
    if (psi) {
      const double pi = (*psi)[i];
      const Vec3 gi = (*g)[i];
#pragma omp simd reduction(+ : q00, q01, q02, q10, q11, q12, q20, q21, q22, stab)
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
        const std::uint32_t j = js[k];
        const double* uj = u[j].data();
        const double du0 = uj[0] - ui[0], du1 = uj[1] - ui[1], du2 = uj[2] - ui[2];
        const double e0 = gk[k] * x0[k], e1 = gk[k] * x1[k], e2 = gk[k] * x2[k];
        q00 += du0 * e0, q01 += du0 * e1, q02 += du0 * e2;
        q10 += du1 * e0, q11 += du1 * e1, q12 += du1 * e2;
        q20 += du2 * e0, q21 += du2 * e1, q22 += du2 * e2;
        const double* gj = (*g)[j].data();
        const double r2 = x0[k] * x0[k] + x1[k] * x1[k] + x2[k] * x2[k];
        const double w = -2 * gk[k] * r2 / (r2 + eta2);
        stab += w * ((*psi)[j] - pi +
                     0.5 * ((gi[0] + gj[0]) * x0[k] + (gi[1] + gj[1]) * x1[k] + (gi[2] + gj[2]) * x2[k]));
      }
    } else {
#pragma omp simd reduction(+ : q00, q01, q02, q10, q11, q12, q20, q21, q22)
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
        const double* uj = u[js[k]].data();
        const double du0 = uj[0] - ui[0], du1 = uj[1] - ui[1], du2 = uj[2] - ui[2];
        const double e0 = gk[k] * x0[k], e1 = gk[k] * x1[k], e2 = gk[k] * x2[k];
        q00 += du0 * e0, q01 += du0 * e1, q02 += du0 * e2;
        q10 += du1 * e0, q11 += du1 * e1, q12 += du1 * e2;
        q20 += du2 * e0, q21 += du2 * e1, q22 += du2 * e2;
      }
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const Vec3 uw = with_walls ? s.walls.v[P.w(k)] : Vec3::Zero();
      const Vec3 du = s.walls.normal_projector[P.w(k)] * (uw - ui), x = P.wall_x(k);
      const Vec3 e = P.wall_g(k) * x;
      q00 += du[0] * e[0], q01 += du[0] * e[1], q02 += du[0] * e[2];
      q10 += du[1] * e[0], q11 += du[1] * e[1], q12 += du[1] * e[2];
      q20 += du[2] * e[0], q21 += du[2] * e[1], q22 += du[2] * e[2];
      if (psi) {
        const double r2 = x.squaredNorm();
        stab += -2 * P.wall_g(k) * r2 / (r2 + eta2) * ((*psi_w)[P.w(k)] - (*psi)[i] + (*g)[i].dot(x));
      }
    }
    // (u_j - u_i) . (L e) = sum_ab du_a L(a, b) e_b
    const Eigen::Matrix3d& L = (*L_)[i];
    const double div = L(0, 0) * q00 + L(0, 1) * q01 + L(0, 2) * q02 + L(1, 0) * q10 + L(1, 1) * q11 +
                       L(1, 2) * q12 + L(2, 0) * q20 + L(2, 1) * q21 + L(2, 2) * q22;
    d[i] = V * (div - alpha_ * stab);
  }
}

void PressureOperators::apply(const State& s, const Neighbours& nb, const std::vector<double>& x,
                              std::vector<double>& y, PressureWork& w) const {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  w.psi.resize(n);
  w.u.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) w.psi[i] = row_[i] ? x[i] : 0.0;
  extrapolate(s, nb, w.psi, w.psi_w, false);
  gradient(s, nb, w.psi, w.psi_w, w.g);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) w.u[i] = f.driven[i] ? Vec3::Zero() : Vec3(-w.g[i]);
  constraint(s, nb, w.u, false, &w.psi, &w.g, &w.psi_w, y);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) y[i] *= -dt_;
}

}  // namespace jetsph
