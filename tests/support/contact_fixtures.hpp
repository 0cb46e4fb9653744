// Contact problems with known physics for the tests, and an independent KKT
// check for the explicit QPs (qp_form.hpp).
#pragma once

#include <random>
#include <vector>

#include "stance/contact/contact_problem.hpp"
#include "stance/contact/qp_form.hpp"

namespace stance::testing {

/// A rigid base (mass base_mass, COM at the base origin, diagonal rotational
/// inertia) with one 3-DoF Cartesian "leg" per foot: three prismatic joints
/// along world x, y, z ending in a point mass leg_mass at the foot. Feet stand
/// at base-relative positions r_i on flat ground (normal +z, ŝ = x, t̂ = y).
/// Velocity layout: [ω (3); v (3)] of the base in world axes, then
/// (ẋ, ẏ, ż) of each leg. Gravity g = 9.81 m/s² along −z.
struct PointFootRobot {
  double base_mass = 10.0;           // [kg]
  Vector3 base_inertia{0.2, 0.4, 0.5};  // [kg·m²]
  double leg_mass = 0.5;             // [kg]
  std::vector<Vector3> feet;         // r_i [m], base frame = world axes
  double mu = 0.8;
  double h = 0.001;                  // [s]

  static PointFootRobot Quadruped(double half_length = 0.3, double half_width = 0.2,
                                  double height = 0.4);
  double TotalMass() const { return base_mass + leg_mass * feet.size(); }
  /// Contact problem at rest (v = 0) or moving with base velocity v_base (6),
  /// holding the legs (q̈_des = 0), every foot in contact.
  contact::ContactProblem Problem(const Vector6& v_base = Vector6::Zero()) const;
  /// The base moves with velocity v_base and desired acceleration a_base (6)
  /// while the legs keep the feet still on the ground (sticking contacts):
  /// q̇_i = −J_b,i v_base, q̈_des,i = −J_b,i a_base (velocity-product terms
  /// neglected).
  contact::ContactProblem SwayingProblem(const Vector6& v_base, const Vector6& a_base) const;
};

/// Random physically meaningful problem: a rigid base with rotational
/// inertia and mass, n ≥ 3 contact points around the COM (so the problem is
/// feasible), nq joints coupled through random SPD blocks, random small
/// velocities (sliding contacts), random μ in [0.2, 1].
contact::ContactProblem RandomContactProblem(std::mt19937& rng, Index contacts, Index joints);

/// KKT residual of x for a DenseQp: multipliers of the active constraints
/// (slack ≤ active_tolerance, including x ≥ 0 rows when nonnegative) are found
/// by non-negative least squares, then the largest of the stationarity error
/// (relative to the gradient scale) and the constraint violation is returned.
double KktResidual(const contact::DenseQp& qp, const VectorX& x, double active_tolerance);

}  // namespace stance::testing
