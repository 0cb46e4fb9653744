// The first closed loop, in one process and without DDS:
//
//   simulator → estimator → Phase I → Phase II → actuation → simulator,  every h.
//
// Per tick k (time t_k): the estimator turns the simulated state and the
// desired motion into a ContactProblem; Phase I solves it; Phase II smooths
// Phase I's solution (when it fails, its result carries Phase I's); the
// actuation clamps the torques to the effort limits; the simulator holds them
// over [t_k, t_k + h]. When Phase I fails the previous tick's torques are held
// (never NaN; zero only if the very first tick fails) and the tick is counted
// as a safe-mode tick.
//
// The loop measures what the issue asks for (StandReport): base height error
// and tilt, foot slip, torques as a fraction of their limits, the error of
// the predicted contact forces (z / h) against the simulator's tick-average
// forces, solver failures and fallbacks, and the time spent, from which the
// real-time factors follow.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/order_stats.hpp"
#include "stance/model/model.hpp"
#include "stance/config/stand_config.hpp"
#include "stance/sim/stand_monitor.hpp"  // Verdict, the measurements

namespace stance::stand {


/// Once per simulated second.
struct Progress {
  double time = 0.0;                 ///< [s]
  double base_height_error = 0.0;    ///< Now [m].
  double tilt_deg = 0.0;             ///< Now.
  int contacts_predicted = 0;        ///< Active feet in the estimator.
  int contacts_true = 0;             ///< Touching feet in the simulator.
  double max_torque_fraction = 0.0;  ///< So far, whole run.
  long solver_failures = 0;          ///< Phase I failures so far.
  double base_x = 0.0;               ///< Base origin's world x now [m].
  double forward_speed = 0.0;        ///< Base speed along its heading now [m/s].
};
using ProgressCallback = std::function<void(const Progress&)>;

/// One tick of the run, after its step (stance-stand --telemetry, stance-paper).
struct TickRecord {
  double time = 0.0;                  ///< At the end of the tick [s].
  Vector3 p_WB = Vector3::Zero();     ///< Base origin, W [m].
  Vector3 p_WB_ref = Vector3::Zero(); ///< The desired base position of the tick, W [m].
  int contacts = 0;                   ///< Feet in the contact problem.
  bool contact_set_changed = false;   ///< The estimator's active feet differ from the last tick's.
  double max_torque_fraction = 0.0;   ///< max_k |τ_k| / limit_k of the tick.
  /// The torques applied over the tick (nq) [N·m, N]: clamped, held after a
  /// failure. Valid only during the callback.
  const VectorX* tau = nullptr;
  bool phase1_solved = false, phase2_solved = false;
  double phase1_seconds = 0.0;  ///< Phase I's own solve time (0 when not run) [s].
  double phase2_seconds = 0.0;  ///< Phase II's (0 when not run) [s].
};

/// Who solves the phases each tick; an empty function means the library's own
/// (Phase1Solver::Solve, Phase2Solver::Solve). stance-paper swaps in the
/// reference solvers and a cold-started Lemke (docs/paper/).
struct PhaseSolvers {
  std::function<void(const contact::ContactProblem&, const contact::Phase1Parameters&,
                     contact::Phase1Workspace&, contact::Phase1Result&)>
      phase1;
  std::function<void(const contact::ContactProblem&, const contact::Phase1Result&,
                     const contact::Phase2Parameters&, contact::Phase2Workspace&,
                     contact::Phase2Result&)>
      phase2;
};
using TickCallback = std::function<void(const TickRecord&)>;

struct StandReport {
  sim::Verdict verdict = sim::Verdict::kFell;
  std::string reason;  ///< Which criterion failed, when one did.
  std::string robot;
  /// What the import changed in the URDF's mass properties (docs/model.md).
  std::vector<model::ModelRepair> model_repairs;
  double simulated = 0.0;       ///< [s]
  double window_start = 0.0;    ///< Evaluation window start [s] (landing + settle).
  double nominal_height = 0.0;  ///< [m]
  // Over the evaluation window:
  double max_height_error = 0.0;  ///< [m]
  double max_tilt_deg = 0.0;
  /// Horizontal contact-point motion over one slip window of a stance [m].
  double max_foot_slip = 0.0;
  double max_foot_slip_stance = 0.0;  ///< The same over a whole stance [m].
  double slip_window = 0.0;           ///< criteria.slip_window [s].
  double max_foot_slide = 0.0;        ///< Friction-anchor drag, i.e. true sliding [m].
  double max_base_offset = 0.0;       ///< Largest |p_WB − p_ref| (the desired base path) [m].
  double max_reference_offset = 0.0;  ///< Largest |p_ref − nominal| (the sway asked for) [m].
  double max_torque_fraction = 0.0;   ///< max |τ_k| / limit_k of the requested torques.
  long stances = 0;                   ///< Touchdowns in the window (walking).
  /// Largest |τ_k − τ_{k−1}| / h of the applied torques over the window
  /// (the paper's Fig. 5 measure) [N·m/s], and the 99th percentile of the
  /// per-tick largest joint rate.
  double max_torque_rate = 0.0;
  double p99_torque_rate = 0.0;
  // Walking (crawl, trot), over the walk window: from the end of the speed
  // ramp plus one gait period to the end of the run.
  bool walking = false;
  double walk_window_start = 0.0;  ///< [s]
  double commanded_speed = 0.0;    ///< Forward speed asked for [m/s].
  double achieved_speed = 0.0;     ///< Mean forward speed in the base's heading frame [m/s].
  double commanded_lateral_speed = 0.0;  ///< Leftward speed asked for [m/s].
  double achieved_lateral_speed = 0.0;   ///< Mean leftward speed in that frame [m/s].
  double max_heading_drift_deg = 0.0;   ///< Largest |yaw − planned yaw| [deg].
  long swings = 0, early_touchdowns = 0, late_touchdowns = 0;
  // Over the whole run (a landing's first ticks included):
  double peak_torque_fraction = 0.0;
  long saturated_ticks = 0;  ///< Ticks where a torque had to be clamped.
  long ticks = 0;
  long phase1_failures = 0;
  long phase2_fallbacks = 0;
  long phase1_dense_fallbacks = 0;  ///< Phase I ticks the dense form answered (the factored failed).
  long safe_ticks = 0;  ///< Previous torques held (Phase I failed).
  long contact_set_mismatch =
      0;  ///< Ticks where estimator and simulator disagree on touching feet.
  // Predicted vs true contact forces, over the window [N]:
  double force_rms_error = 0.0;  ///< Per foot, RMS of ‖F_pred − F_true‖.
  double force_max_error = 0.0;
  double total_force_rms_error = 0.0;  ///< RMS of ‖Σ F_pred − Σ F_true‖.
  double weight = 0.0;                 ///< m g [N], to read the errors against.
  // Slipping (window): feet the simulator shows slipping, and how many of
  // them the controller predicted on the friction cone's boundary.
  long slip_samples = 0;
  long slip_on_cone = 0;
  long cone_samples = 0;  ///< Predicted on the boundary (any sim state).
  // Time:
  double wall_seconds = 0.0;
  double sim_seconds = 0.0;         ///< Inside Simulator::Step.
  double controller_seconds = 0.0;  ///< Estimator + Phase I + Phase II + actuation.
  double phase1_max_seconds = 0.0;
  double phase2_max_seconds = 0.0;
  /// The controller's time per tick (estimator + Phase I + Phase II +
  /// actuation, no DDS): the in-process baseline of the distributed set's
  /// state-to-command latency.
  OrderStats controller_latency;  ///< [µs]
  /// Phase I + Phase II per tick [µs] (their own solve times), over every
  /// tick and by the number of contacts of the tick (index n, up to the feet).
  OrderStats phases_latency;
  std::vector<OrderStats> phases_latency_by_contacts;
  double real_time_factor() const { return wall_seconds > 0 ? simulated / wall_seconds : 0.0; }
  double sim_real_time_factor() const { return sim_seconds > 0 ? simulated / sim_seconds : 0.0; }
};

/// One JSON object on one line (the summary stance-stand prints).
std::string ToJson(const StandReport& report);

class StandLoop {
 public:
  /// Loads the model and builds every stage. Throws model::ModelError or
  /// ConfigError (bad input: unknown joint names, unreachable posture, ...).
  explicit StandLoop(const config::StandConfig& config);
  StandLoop(StandLoop&&) noexcept;
  StandLoop& operator=(StandLoop&&) noexcept;
  ~StandLoop();

  const model::Model& model() const;
  /// The standing posture at the nominal height (before any drop).
  const RobotState& nominal_state() const;
  double nominal_height() const;
  /// About the posture (config::RobotSetup::warnings); the model's are in model().description().
  const std::vector<std::string>& warnings() const;

  /// Runs config.duration seconds (or until the robot falls).
  StandReport Run(const ProgressCallback& progress = {}, const TickCallback& tick = {},
                  const PhaseSolvers& solvers = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stance::stand
