// Ipopt (COIN-OR, Debian coinor-libipopt-dev 3.11, with MUMPS) as the
// interior-point reference of the paper's Table I: a TNLP for the convex QP
// of contact::DenseQp with exact constant Hessian and Jacobian (only their
// structural nonzeros are passed).
//
// Formulation: variables x (m) with bounds x ≥ 0 (or free), one constraint
// g(x) = A x ∈ [b, +∞) per row, objective ½ xᵀHx + cᵀx. To make Ipopt's
// tolerances mean the same on Phase I (impulses ~1e-2 N·s, objective ~1e-5)
// and Phase II (torques ~10 N·m, objective ~1e2), the objective is scaled by
// 1 / max(|H|_max, |c|_max) and each constraint row by 1 / |A_i|_max
// (Ipopt's user scaling); results are reported unscaled.
//
// Bounds are not relaxed (bound_relax_factor 0: Ipopt's default 1e-8 would
// be a visible error on Phase I's 1e-2-sized bounds).
//
// One IpoptApplication is created and initialized in the constructor and
// reused for every Solve(); nothing is printed (print_level 0, banner off).
#pragma once

#include <memory>
#include <string>

#include "stance/reference/reference_result.hpp"

namespace stance::reference {

struct IpoptParameters {
  /// Ipopt "tol": convergence tolerance on the scaled KKT error.
  double tolerance = 1e-12;
  /// Ipopt "acceptable_tol": a point at this level counts as kAcceptable.
  double acceptable_tolerance = 1e-8;
  /// Ipopt "constr_viol_tol", on the scaled rows (dimensionless).
  double constraint_tolerance = 1e-12;
  /// Ipopt "compl_inf_tol", on the scaled problem.
  double complementarity_tolerance = 1e-12;
  /// Ipopt "max_iter".
  int max_iterations = 500;
  /// Ipopt "mu_strategy": "monotone" (default, robust) or "adaptive".
  std::string mu_strategy = "monotone";
};

/// Ipopt on a DenseQp. Not thread-safe; one instance per thread.
class IpoptQpSolver final : public QpSolver {
 public:
  explicit IpoptQpSolver(const IpoptParameters& params = {});
  ~IpoptQpSolver();
  IpoptQpSolver(const IpoptQpSolver&) = delete;
  IpoptQpSolver& operator=(const IpoptQpSolver&) = delete;

  /// Solves qp. Never throws: bad input gives kBadInput, Ipopt failures the
  /// matching status with Ipopt's return code name in `message`.
  ReferenceResult Solve(const contact::DenseQp& qp) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stance::reference
