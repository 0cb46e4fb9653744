// The world the controller acts in: the robot (same URDF model, same q/v
// layout as the estimator) on a flat ground with compliant, frictional foot
// contact. Simbody provides the multibody dynamics (M, bias, Jacobians,
// kinematics); the contact is integrated implicitly, per time step dt:
//
//   M (u⁺ − u) = dt (f + [0; τ]) + Σ_i J_iᵀ λ_i,   q⁺ = q + dt N(q) u⁺
//
// with f = gravity − Coriolis (Simbody) and λ_i the impulse of foot i,
// J_i (3 × nv) the station Jacobian of its contact point P = C − r ẑ.
// docs/simulator.md explains the choice; in short, each touching foot is a
// spring-damper evaluated at the end of the step (implicit Euler):
//
//   normal      F_n = k δ^{3/2} + d_n δ̇   (Hertz sphere on a plane,
//               k = 4/3 E* √r, plus linear pad damping d_n), F_n ≥ 0
//   tangential  F_t = −k_t (P_t − a) − d_t v_t,  |F_t| ≤ μ F_n
//               with the anchor a laid where the foot touched down and
//               dragged along only when the friction limit is reached
//               (stiction without creep, Coulomb sliding above the limit).
//
// Linearized at the start of the step, this is a small convex-cone problem in
// the impulses (3 per touching foot) with a positive definite matrix
// W + R (W = J M⁻¹ Jᵀ, R from the springs and dampers), solved by projected
// block Gauss–Seidel. Being implicit it is stable for any stiffness and
// damping at dt = 1 ms. The defaults (a hard, dead contact) keep d·h well
// above the mass each foot carries, the regime a rigid-contact controller
// needs; docs/simulator.md has the measurements behind that choice.
//
// The joint torques are held constant over each control tick h, split into
// `substeps` steps. The tick-average contact force reported is exactly the
// impulse the simulator applied over the tick divided by h.
//
// Joint limits (finite URDF position limits) are soft stops: a spring-damper
// of natural frequency stop_frequency on the joint's own inertia (the
// diagonal of M at Reset) acting only beyond the limit.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "stance/config/simulator_parameters.hpp"  // ContactParameters, SimulatorParameters
#include "stance/core/types.hpp"
#include "stance/model/model.hpp"
#include "stance/core/robot_state.hpp"

namespace stance::sim {

/// The ground's action on one foot over the last tick.
struct FootContact {
  bool touching = false;            ///< In contact at the end of the tick.
  double penetration = 0.0;         ///< δ at the end of the tick [m] (< 0: gap).
  Vector3 force = Vector3::Zero();  ///< Tick-average force on the robot, in W [N] (impulse / h).
  Vector3 p_WC = Vector3::Zero();   ///< Sphere centre at the end of the tick [m].
  Vector3 p_WP = Vector3::Zero();   ///< Contact point (lowest sphere point) [m].
  Vector3 p_WA = Vector3::Zero();   ///< Friction anchor: where the foot sticks on the ground [m].
  double slide = 0.0;               ///< Distance the anchor was dragged since touchdown [m].
  double saturated_fraction = 0.0;  ///< Share of steps with |F_t| = μ F_n.
  double slip_speed = 0.0;          ///< Tick-average tangential speed of P [m/s].
  bool slipping = false;            ///< See SimulatorParameters::slip_speed.
};

enum class StepStatus : std::uint32_t {
  kOk = 0,
  kBadInput = 1,  ///< Torque vector of the wrong size or not finite: not stepped.
  kDiverged = 2,  ///< The state became non-finite; Reset() before stepping again.
};
const char* ToString(StepStatus status);

/// Counters of the contact solver.
struct SimulatorStats {
  long steps = 0;
  long sweeps = 0;  ///< Gauss–Seidel sweeps, summed.
  int max_sweeps = 0;
  long unconverged = 0;  ///< Steps that hit max_iterations.
};

class Simulator {
 public:
  /// `model` must outlive the simulator. Throws std::invalid_argument on bad
  /// parameters.
  Simulator(const model::Model& model, const SimulatorParameters& params);
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  ~Simulator();

  /// Puts the robot in `initial` (sizes nq, nv) with no contact history.
  void Reset(const RobotState& initial);
  /// Advances one tick h with joint torques `tau` (nq) [N·m, N] held constant.
  StepStatus Step(const VectorX& tau);

  const RobotState& state() const { return state_; }
  const std::vector<FootContact>& contacts() const { return contacts_; }
  double time() const { return state_.time; }
  const SimulatorParameters& parameters() const { return params_; }
  const SimulatorStats& stats() const { return stats_; }
  /// Kinetic + gravitational energy [J], for tests.
  double MechanicalEnergy() const;

 private:
  struct Simbody;
  void Substep(double dt);
  // Substep's steps, in order, on the state realized to Velocity.
  /// Generalized forces (torques, joint friction, limit stops, gravity,
  /// −Coriolis), M and its factor, and the velocity without contact
  /// u_free = u + dt M⁻¹f (nv).
  void FreeVelocity(double dt);
  /// The touching feet's Jacobian rows (x, y tangential, z normal: 3n × nv)
  /// and their linearized spring-damper laws v⁺ = b − R λ. Returns n, the
  /// number of touching feet.
  Index TouchingFeet(double dt);
  /// The n touching feet's impulses λ (3n) [N·s] by projected block
  /// Gauss–Seidel in their friction cones, its sweeps in stats_, and
  /// u_free += M⁻¹Jᵀλ.
  void SolveContactImpulses(Index n);
  /// Per foot: its impulse, its sums over the step, a sliding foot's anchor.
  void UpdateFeet(double dt);
  /// Semi-implicit Euler: u⁺ = u_free, then q⁺ = q + dt N(q) u⁺.
  void Integrate(double dt);
  const model::Model* model_;
  SimulatorParameters params_;
  std::unique_ptr<Simbody> simbody_;
  RobotState state_;
  std::vector<FootContact> contacts_;
  SimulatorStats stats_;
};

}  // namespace stance::sim
