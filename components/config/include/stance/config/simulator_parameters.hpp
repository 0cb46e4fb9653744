// The simulator's settings (stance_sim, simulator/), in a header of their own
// so a robot config (stand_config.hpp) carries them without the simulator.
// Units SI.
#pragma once

namespace stance::sim {

/// Defaults: a hard foot (nylon or hard polyurethane, E* ≈ 1 GPa) on
/// concrete, with a dead (non-bouncing) contact. docs/simulator.md explains
/// why a rigid-contact controller needs d · h well above the robot's mass.
struct ContactParameters {
  double modulus = 1e9;               ///< E*: plane-strain modulus of foot on floor [Pa].
  double damping = 3e4;               ///< d_n: normal contact damping per foot [N·s/m].
  double tangential_stiffness = 1e6;  ///< k_t per foot [N/m].
  double tangential_damping = 3e4;    ///< d_t per foot [N·s/m].
  double mu = 0.8;                    ///< Coulomb friction (static = kinetic).
};

struct SimulatorParameters {
  double h = 0.001;            ///< Control tick [s]: torques are constant over it.
  int substeps = 2;            ///< Integration steps per tick (dt = h / substeps).
  double ground_height = 0.0;  ///< [m]
  ContactParameters contact;
  double joint_damping = 0.0;  ///< Viscous joint friction [N·m·s/rad].
  bool joint_limit_stops = true;
  double stop_frequency = 200.0;  ///< [rad/s]
  double stop_damping_ratio = 0.5;
  int max_iterations = 200;  ///< Gauss–Seidel sweeps per step.
  double tolerance = 1e-10;  ///< Sweep stops when no impulse moves more than this, relative.
  /// A foot "slips" in a tick when its friction was saturated in at least half
  /// of the steps and its contact point moved faster than this [m/s].
  double slip_speed = 1e-3;
};

}  // namespace stance::sim
