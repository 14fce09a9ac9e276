// Matrix-free Krylov solvers for the pressure methods' systems A x = b, with a Jacobi
// preconditioner diag(A) and a max-norm stopping rule, max_i |b - A x|_i <= target (the systems'
// rows are per-particle errors: a density, a divergence, and the largest one is what is bounded).
//   conjugate_gradients: symmetric positive definite A (Hestenes & Stiefel 1952; the position
//     method's (J J^T) systems);
//   bicgstab: general A (van der Vorst 1992), two products per iteration;
//   gmres: general A (Saad & Schultz 1986), restarted, one product per iteration: its residual is the
//     smallest in the 2-norm over the Krylov space the products span, so it reaches a tolerance in
//     no more products than BiCGSTAB over the same space (the pressure method's projection).
// Why not Eigen's solvers: their stopping rule is a relative 2-norm, and their reductions run in a
// single thread; here every dot product is summed over 64 fixed blocks, so the iterates are the same
// bits for any thread count, and the vector updates run in parallel.
#pragma once
#include <functional>
#include <vector>

namespace jetsph {

// y = A x; rows outside the system must give y = 0 (and their diag entry 1).
using LinearOperator = std::function<void(const std::vector<double>& x, std::vector<double>& y)>;

double block_dot(const std::vector<double>& a, const std::vector<double>& b);
double max_abs(const std::vector<double>& a);

struct KrylovResult {
  int iterations = 0;
  int products = 0;     // products with A
  double residual = 0;  // max |b - A x| at the end
  bool converged = false;
};

class Krylov {
 public:
  // From x with its residual r = b - A x given (both are updated in place), until max |r| <= target
  // or max_products.
  KrylovResult conjugate_gradients(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                                   std::vector<double>& r, double target, int max_products);
  KrylovResult bicgstab(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                        std::vector<double>& r, double target, int max_iterations);
  // max_iterations counts products; the basis restarts every kRestart products.
  KrylovResult gmres(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                     std::vector<double>& r, double target, int max_iterations);
  static constexpr int kRestart = 30;

 private:
  void size(std::size_t n);
  // One restart cycle of gmres: at most `products` products from (x, r); true if max |r| <= target.
  bool gmres_cycle(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                   std::vector<double>& r, double target, int products, KrylovResult& out);
  std::vector<double> z_, p_, q_, rhat_, v_, s_, t_, y_;
  std::vector<std::vector<double>> basis_;  // gmres: the orthonormal Arnoldi vectors
  std::vector<double> hessenberg_, cs_, sn_, g_, y_small_, c_;  // gmres: its small least-squares problem
};

}  // namespace jetsph
