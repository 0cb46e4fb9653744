// The self-contained contact problem that Phase I and Phase II solve.
//
// It carries everything the two phases need and nothing about the robot
// itself, so a solver stage can run on another host without the model.
// Notation and sign conventions: docs/contact-qp.md (a copy of the design
// note) — in short
//
//     M (v⁺ − v) = R z + h (f + [0; x]),     v_q⁺ = v_q + h q̈_des,
//
// with nv = 6 + nq generalized velocities (floating base first: angular then
// linear, in whatever base frame the producer uses consistently) and n point
// contacts. Contact impulses are ordered
//
//     z = [c_N (n); c_S⁺ (n); c_S⁻ (n); c_T⁺ (n); c_T⁻ (n)]      [N·s]
//
// so that R = [N, S, −S, T, −T] (nv × 5n).
#pragma once

#include <string>

#include "stance/core/types.hpp"

namespace stance::contact {

/// Linearized contact dynamics for one control tick. Sizes in parentheses.
struct ContactProblem {
  /// Control period used as the time step h [s]; > 0.
  double h = 0.001;
  /// Joint-space inertia (nv × nv), symmetric positive definite [kg, kg·m, kg·m²].
  MatrixX M;
  /// Generalized forces other than contact and actuation (nv): gravity,
  /// Coriolis and centrifugal, i.e. minus Simbody's bias [N, N·m].
  VectorX f;
  /// Current generalized velocity (nv) [m/s, rad/s].
  VectorX v;
  /// Desired joint accelerations (nq) [rad/s², m/s²].
  VectorX qdd_des;
  /// Generalized directions of unit contact impulses (nv × n each):
  /// column i of N is J_iᵀ n̂_i (normal into the robot), of S is J_iᵀ ŝ_i,
  /// of T is J_iᵀ t̂_i, with (ŝ_i, t̂_i) spanning the tangent plane.
  MatrixX N;
  MatrixX S;
  MatrixX T;
  /// Coulomb friction coefficient per contact (n), ≥ 0.
  VectorX mu;
  /// Joint effort limits (nq), > 0, or empty when unlimited [N·m, N].
  VectorX effort_limit;
  /// Desired base velocity after the step v_b,des⁺ (6: angular then linear, in
  /// the layout and frame of v's first six entries) [rad/s, m/s], or empty:
  /// no base target. Phase I's tracking objective (Phase1Objective::kTracking)
  /// minimizes ½‖v_b⁺ − v_b,des⁺‖²_A; without a target it is the paper's
  /// kinetic energy (docs/contact-qp.md, "Tracking form").
  VectorX base_velocity_des;

  Index nv() const { return M.rows(); }
  Index nq() const { return M.rows() - 6; }
  Index contacts() const { return N.cols(); }
};

/// Returns an empty string when `problem` is well formed, otherwise a message
/// naming the first offending field and the sizes expected and found
/// (e.g. "S: expected 18 x 4, got 18 x 3"). Checks sizes (base_velocity_des: 6
/// or empty), finiteness, h > 0,
/// μ ≥ 0, effort limits > 0 and symmetry of M. Positive definiteness of the
/// base block is checked by the solvers (it needs a factorization).
std::string Validate(const ContactProblem& problem);

/// The allocation-free subset of Validate() used inside the tick: sizes,
/// finiteness, h > 0, μ ≥ 0, effort limits > 0.
bool IsWellFormed(const ContactProblem& problem);

}  // namespace stance::contact
