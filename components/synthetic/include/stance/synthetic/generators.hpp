// Generators of physically meaningful contact problems without a simulator,
// for the benchmark and the tests:
//
//  - StandingSequence: the quadruped of quadruped.hpp standing with all four
//    feet planted while its base sways slowly (a smooth posture change from
//    tick to tick, h = 1 ms), like the problems a control loop solves. With
//    ContactLayout::points_per_foot = k each foot is a horizontal disc sole
//    with k contact points, giving n = 4k contacts (4, 8, 16, 32, 40, 64…).
//  - StandingQuadruped: one static standing problem (v = 0, q̈_des = 0).
//  - RandomFeasibleProblem: seeded random problems whose Phase I is feasible
//    by construction, for KKT tests.
//
// Every problem follows contact_problem.hpp: M (nv × nv), f = gravity −
// velocity-product forces (nv), N, S, T (nv × n) with n̂ = +z (into the robot),
// ŝ = +x, t̂ = +y of the world, z = [c_N; c_S⁺; c_S⁻; c_T⁺; c_T⁻].
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "stance/contact/contact_problem.hpp"
#include "stance/synthetic/quadruped.hpp"

namespace stance::synthetic {

/// Where the feet touch the ground.
struct ContactLayout {
  /// Contact points per foot (≥ 1). 1: the point foot itself. k ≥ 2: k points
  /// evenly spaced on a horizontal circle of radius sole_radius around the
  /// foot point (a disc sole rigidly attached to the shank).
  int points_per_foot = 1;
  double sole_radius = 0.02;  ///< [m]
  double mu = 0.7;            ///< Coulomb friction coefficient of every contact
  Index contacts() const { return Index{kLegs} * points_per_foot; }
};

/// Fills `out` for the robot in state s with every contact point of `layout`
/// active: M, f = g − b, v = s.v, q̈_des (nq), h [s], and column i of N, S, T
/// = J_iᵀ (0,0,1), J_iᵀ (1,0,0), J_iᵀ (0,1,0) with J_i the shank point
/// Jacobian at contact point i. Contact order: leg-major, then sole point.
/// Reuses out's storage when the sizes match.
void FillQuadrupedProblem(const Quadruped& robot, const QuadrupedState& s,
                          const ConstVectorRef& qdd_des, const ContactLayout& layout, double h,
                          contact::ContactProblem& out);

/// World positions of the contact points of `leg` in state s [m]
/// (points_per_foot of them, in the order FillQuadrupedProblem uses).
std::vector<Vector3> ContactPoints(const Quadruped& robot, const QuadrupedState& s, int leg,
                                   const ContactLayout& layout);

/// A slow sway of the base above four planted feet.
///   p_WB(t) = p_nom + (a_x sin ωt, a_y cos ωt, a_z sin 2ωt),  ω = 2π·frequency
///   R_WB(t) = Rz(yaw) Ry(pitch) Rx(roll), each angle A sin(ωt + phase)
/// The state at t is exactly on this trajectory with the joint angles from
/// inverse kinematics (feet fixed in W) and joint rates from the foot
/// constraint J_foot v = 0. The controller's desired posture leads the state
/// by `lookahead` seconds, so q̈_des = q̈_ref + kp (q_ref − q) + kd (q̇_ref − q̇)
/// with (q, q̇, q̈)_ref on the trajectory at t + lookahead: small, smooth, and
/// kinematically consistent with the planted feet.
struct SwayParameters {
  Index ticks = 10000;                        ///< sequence length
  double h = 0.001;                           ///< control period [s]
  double standing_height = 0.28;              ///< nominal base height [m]
  Vector3 amplitude{0.02, 0.015, 0.008};      ///< base sway along x, y, z [m]
  Vector3 angle_amplitude{0.03, 0.03, 0.02};  ///< roll, pitch, yaw sway [rad]
  double frequency = 0.5;                     ///< [Hz]
  double lookahead = 0.01;                    ///< [s]
  double kp = 100.0;                          ///< [1/s²]
  double kd = 20.0;                           ///< [1/s]
  ContactLayout layout;
};

/// The sway as a tick sequence: tick k is time k·h. Const after construction.
class StandingSequence {
 public:
  explicit StandingSequence(const SwayParameters& sway = {}, const QuadrupedParameters& robot = {});

  Index ticks() const { return sway_.ticks; }
  Index contacts() const { return sway_.layout.contacts(); }
  const Quadruped& robot() const { return robot_; }
  const SwayParameters& sway() const { return sway_; }
  /// Planted foot position of `leg` in W (z = 0) [m].
  const Vector3& foot(int leg) const { return feet_[static_cast<std::size_t>(leg)]; }

  /// State on the trajectory at time t [s].
  QuadrupedState StateAt(double t) const;
  /// Desired joint accelerations (nq) for state s at time t [rad/s²].
  VectorX DesiredAcceleration(double t, const QuadrupedState& s) const;
  /// The contact problem of tick k (0 ≤ k; not limited to ticks()).
  void Fill(Index k, contact::ContactProblem& out) const;
  contact::ContactProblem Problem(Index k) const;

 private:
  void BasePose(double t, Vector3& p_WB, Matrix3& R_WB) const;
  /// Joint angles at time t (feet planted).
  VectorX JointAngles(double t) const;
  /// Joint rates at time t from the foot constraint.
  VectorX JointRates(double t) const;

  SwayParameters sway_;
  Quadruped robot_;
  std::array<Vector3, kLegs> feet_;
};

/// The quadruped standing still on its nominal posture: v = 0, f = gravity,
/// q̈_des = 0.
contact::ContactProblem StandingQuadruped(const ContactLayout& layout = {},
                                          const QuadrupedParameters& robot = {}, double h = 0.001);

/// Random problems for KKT tests. Construction (all draws from one seeded
/// mt19937_64, converted to doubles portably):
///  - M = mass · (BᵀB / nv + 0.1 I), B with entries U(−1, 1): SPD.
///  - contact i at r_i ∈ [−0.3, 0.3]² × [−0.3, 0] m from the base origin with
///    normal n̂_i = normalize(U(−½,½), U(−½,½), 1), tangents ŝ_i, t̂_i ⟂ n̂_i;
///    J_i = [−[r_i]×, I₃, U(−½, ½)^(3×nq)].
///  - f = (U(−1,1)³, (0, 0, −mass·9.81) + U(−1,1)³, U(−1,1)^nq), v with
///    entries U(−1,1)·velocity_scale, q̈_des with entries U(−1,1), μ_i ∈ [μ_min, μ_max].
/// Phase I is feasible: every N_b column has a linear-z entry n_z ≥ 0.8 > 0,
/// so no nonnegative normal impulse combination has zero base wrench, hence
/// some c_N ≥ 0 makes every normal velocity grow (Gordan), and scaling it
/// satisfies no-penetration with zero friction (inside every cone).
struct RandomProblemParameters {
  Index nq = 12;
  Index contacts = 4;
  double mass = 10.0;  ///< inertia scale [kg]
  double mu_min = 0.3;
  double mu_max = 1.0;
  double velocity_scale = 0.1;  ///< [m/s, rad/s]
  double h = 0.001;             ///< [s]
  bool effort_limits = false;   ///< if true, effort_limit = 1000 N·m per joint
};
contact::ContactProblem RandomFeasibleProblem(const RandomProblemParameters& params,
                                              std::uint64_t seed);

}  // namespace stance::synthetic
