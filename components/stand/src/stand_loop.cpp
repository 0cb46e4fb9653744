// StandLoop: simulator → estimator → Phase I → Phase II → actuation, at h.
#include "stance/stand/stand_loop.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/clock.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/config/robot_setup.hpp"
#include "stance/sim/simulator.hpp"

namespace stance::stand {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

struct StandLoop::Impl : config::RobotSetup {
  explicit Impl(const config::StandConfig& c) : config::RobotSetup(c) {}

  StandReport Run(const ProgressCallback& progress, const TickCallback& tick,
                  const PhaseSolvers& solvers);
};

StandLoop::StandLoop(const config::StandConfig& config) : impl_(std::make_unique<Impl>(config)) {}
StandLoop::StandLoop(StandLoop&&) noexcept = default;
StandLoop& StandLoop::operator=(StandLoop&&) noexcept = default;
StandLoop::~StandLoop() = default;
const model::Model& StandLoop::model() const { return impl_->model; }
const RobotState& StandLoop::nominal_state() const { return impl_->nominal; }
double StandLoop::nominal_height() const { return impl_->height; }
const std::vector<std::string>& StandLoop::warnings() const { return impl_->warnings; }
StandReport StandLoop::Run(const ProgressCallback& progress, const TickCallback& tick,
                           const PhaseSolvers& solvers) {
  return impl_->Run(progress, tick, solvers);
}

namespace {

/// One closed-loop run of StandLoop::Impl::Run: the world, the controller's
/// workspaces and the report's accumulators, all made before the first tick
/// (a tick allocates nothing), and the run's steps.
class StandRun {
 public:
  StandRun(config::RobotSetup& robot, const PhaseSolvers& phase_solvers);

  long ticks() const { return ticks_; }
  /// Tick k: controller, world, measurements, callbacks. False when the run
  /// ends here (the simulator diverged or the robot fell).
  bool Tick(long k, const ProgressCallback& progress, const TickCallback& tick);
  /// The report of the ticks run, its wall time from `wall`. Last: the
  /// report is moved out.
  StandReport Finish(const Stopwatch& wall);

 private:
  /// What one tick's controller did.
  struct Control {
    bool solved = false, phase2_solved = false;
    double phase1_seconds = 0.0, phase2_seconds = 0.0;  ///< [s]
    double fraction = 0.0;  ///< Largest |τ_j| / limit_j requested.
  };

  /// Estimator, Phase I and Phase II: the torques requested into request_
  /// and the impulses used into z_used_ (zero torques or the held ones and
  /// no impulses when no solution).
  void Solve(Control& control);
  /// Actuation: request_ clamped to the effort limits into tau_, and the
  /// foot forces that the impulses used predict.
  void Actuate(Control& control);
  /// The heading-frame speeds and heading drift, over the walk window.
  void AccumulateWalk(const RobotState& now);
  /// The stand criteria window's torque rates, offsets, force errors and
  /// slip samples.
  void AccumulateWindow(const RobotState& now, const std::vector<sim::FootContact>& truth,
                        const Control& control);
  void CallTick(const RobotState& now, const Control& control, const TickCallback& tick);
  void CallProgress(const RobotState& now, double tilt, int active,
                    const ProgressCallback& progress);
  /// The violations that the monitor does not check, for its verdict.
  std::string ExtraViolations() const;

  config::RobotSetup& setup;
  const config::StandConfig& c;
  const PhaseSolvers& solvers;
  const Index nq, nv, nf;
  const std::size_t feet;
  StandReport rep;
  sim::Simulator simulator;
  const estimator::EstimatorParameters ep;
  estimator::Workspace ews;
  contact::ContactProblem problem;
  estimator::MotionSample sample;
  contact::Phase1Workspace p1ws;
  contact::Phase2Workspace p2ws;
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  contact::Phase1Parameters p1;
  const contact::Phase2Parameters p2;

  const VectorX& limit;
  VectorX tau, request, held;
  bool have_held = false;
  std::vector<Vector3> predicted;
  VectorX z_used;

  const long ticks_;
  sim::StandMonitor monitor;
  std::vector<double> controller_us;  // per tick [µs], preallocated
  // Phase I + II per tick [µs], all and by contact count, preallocated.
  std::vector<double> phases_us;
  std::vector<std::vector<double>> phases_us_by_n;
  std::vector<double> torque_rates;  // per window tick [N·m/s], preallocated
  VectorX tau_previous;
  bool have_previous = false;
  double sq_err = 0.0, sq_total = 0.0;
  long n_err = 0, n_total = 0;
  const estimator::GaitPlanner* planner;
  double forward_sum = 0.0, lateral_sum = 0.0;
  long walk_samples = 0;
};

StandRun::StandRun(config::RobotSetup& robot, const PhaseSolvers& phase_solvers)
    : setup(robot),
      c(setup.config),
      solvers(phase_solvers),
      nq(setup.model.nq()),
      nv(setup.model.nv()),
      nf(setup.model.num_feet()),
      feet(static_cast<std::size_t>(nf)),
      simulator(setup.model, c.simulator),
      ep(setup.estimator_parameters()),
      ews(setup.model),
      sample(setup.motion.MakeSample()),
      p1ws(nv, nf),
      p2ws(nv, nf),
      limit(setup.model.effort_limits()),
      tau(VectorX::Zero(nq)),
      request(VectorX::Zero(nq)),
      held(VectorX::Zero(nq)),
      predicted(feet, Vector3::Zero()),
      ticks_(static_cast<long>(std::llround(c.duration / c.h))),
      monitor(c.criteria, setup.height, nf),
      phases_us_by_n(feet + 1),
      tau_previous(VectorX::Zero(nq)),
      planner(setup.motion.planner()) {
  const model::Model& model = setup.model;
  rep.robot = model.name();
  rep.model_repairs = model.description().repairs;
  rep.nominal_height = setup.height;
  rep.weight = model.total_mass() * model.description().gravity.norm();
  RobotState initial = setup.nominal;
  initial.p_WB.z() += c.drop_height;
  simulator.Reset(initial);
  p1.objective = c.phase1_objective;

  const std::size_t capacity = static_cast<std::size_t>(std::max<long>(ticks_, 0));
  controller_us.reserve(capacity);
  phases_us.reserve(capacity);
  for (auto& v : phases_us_by_n) v.reserve(capacity);
  torque_rates.reserve(capacity);
  rep.walking = planner != nullptr;
  if (rep.walking) {
    const estimator::GaitTiming& timing = c.gait.timing(c.walk.gait);
    const double speed = std::hypot(c.walk.forward_speed, c.walk.lateral_speed);
    rep.commanded_speed = c.walk.forward_speed;
    rep.commanded_lateral_speed = c.walk.lateral_speed;
    rep.walk_window_start = c.walk_start + speed / c.gait.max_acceleration + timing.period;
  }
}

bool StandRun::Tick(long k, const ProgressCallback& progress, const TickCallback& tick) {
  const RobotState& state = simulator.state();

  // --- controller ---
  const Stopwatch ctrl;
  setup.motion.Next(state, ews.feet(), sample);
  Control control;
  Solve(control);
  Actuate(control);
  const double ctrl_seconds = ctrl.Seconds();
  rep.controller_seconds += ctrl_seconds;
  controller_us.push_back(1e6 * ctrl_seconds);

  // --- world ---
  const Stopwatch step;
  const sim::StepStatus ss = simulator.Step(tau);
  rep.sim_seconds += step.Seconds();
  ++rep.ticks;
  if (ss != sim::StepStatus::kOk) {
    rep.verdict = sim::Verdict::kDiverged;
    rep.reason = std::string("simulator: ") + sim::ToString(ss);
    return false;
  }
  const RobotState& now = simulator.state();
  const std::vector<sim::FootContact>& truth = simulator.contacts();

  // --- measurements ---
  int active = 0;
  bool mismatch = false;
  for (std::size_t f = 0; f < feet; ++f) {
    active += ews.feet()[f].active ? 1 : 0;
    if (truth[f].touching != ews.feet()[f].active) mismatch = true;
  }
  if (mismatch) ++rep.contact_set_mismatch;
  if (!monitor.Update(now, truth)) return false;  // fell
  const double tilt = monitor.tilt_deg();
  if (rep.walking && now.time >= rep.walk_window_start) AccumulateWalk(now);
  if (monitor.in_window()) AccumulateWindow(now, truth, control);
  tau_previous = tau;
  have_previous = true;
  if (tick) CallTick(now, control, tick);
  if (progress && (k + 1) % std::max<long>(1, std::lround(1.0 / c.h)) == 0) {
    CallProgress(now, tilt, active, progress);
  }
  return true;
}

void StandRun::Solve(Control& control) {
  const estimator::EstimateStatus es =
      estimator::Estimate(setup.model, ep, simulator.state(), sample, ews, problem);
  if (es == estimator::EstimateStatus::kOk) {
    if (ews.contact_set_changed()) {
      p1ws.ResetWarmStart();
      p2ws.ResetWarmStart();
    }
    if (solvers.phase1) {
      solvers.phase1(problem, p1, p1ws, r1);
    } else {
      contact::Phase1Solver::Solve(problem, p1, p1ws, r1);
    }
    control.phase1_seconds = r1.seconds;
    rep.phase1_max_seconds = std::max(rep.phase1_max_seconds, r1.seconds);
    double phases_seconds = r1.seconds;
    if (r1.lcp_form != p1.lcp_form) ++rep.phase1_dense_fallbacks;
    if (r1.status == contact::PhaseStatus::kSolved) {
      control.solved = true;
      if (c.phase2 && problem.contacts() > 0) {
        if (solvers.phase2) {
          solvers.phase2(problem, r1, p2, p2ws, r2);
        } else {
          contact::Phase2Solver::Solve(problem, r1, p2, p2ws, r2);
        }
        control.phase2_seconds = r2.seconds;
        control.phase2_solved = r2.status == contact::PhaseStatus::kSolved;
        rep.phase2_max_seconds = std::max(rep.phase2_max_seconds, r2.seconds);
        phases_seconds += r2.seconds;
        if (r2.status != contact::PhaseStatus::kSolved) ++rep.phase2_fallbacks;
        const bool usable = r2.status == contact::PhaseStatus::kSolved ||
                            r2.status == contact::PhaseStatus::kFallback;
        request = usable ? r2.x : r1.x;
        z_used = usable ? r2.z : r1.z;
      } else {
        request = r1.x;
        z_used = r1.z;
      }
      phases_us.push_back(1e6 * phases_seconds);
      const std::size_t n_contacts = static_cast<std::size_t>(problem.contacts());
      if (n_contacts < phases_us_by_n.size()) phases_us_by_n[n_contacts].push_back(1e6 * phases_seconds);
    } else {
      ++rep.phase1_failures;
    }
  } else {
    ++rep.phase1_failures;
  }
  if (!control.solved || !request.allFinite()) {
    ++rep.safe_ticks;
    request = have_held ? held : VectorX::Zero(nq);
    z_used.setZero(5 * problem.contacts());
  }
}

void StandRun::Actuate(Control& control) {
  bool saturated = false;
  double fraction = 0.0;
  for (Index j = 0; j < nq; ++j) {
    const double lim = limit[j];
    if (std::isfinite(lim)) {
      fraction = std::max(fraction, std::abs(request[j]) / lim);
      if (std::abs(request[j]) > lim) saturated = true;
      tau[j] = std::clamp(request[j], -lim, lim);
    } else {
      tau[j] = request[j];
    }
  }
  if (saturated) ++rep.saturated_ticks;
  rep.peak_torque_fraction = std::max(rep.peak_torque_fraction, fraction);
  control.fraction = fraction;
  held = tau;
  have_held = true;
  estimator::ContactForces(ews, z_used, c.h, predicted);
}

void StandRun::AccumulateWalk(const RobotState& now) {
  const double yaw = estimator::Yaw(now.q_WB);
  const Vector2 v = now.v.segment<2>(3);
  forward_sum += v.x() * std::cos(yaw) + v.y() * std::sin(yaw);
  lateral_sum += -v.x() * std::sin(yaw) + v.y() * std::cos(yaw);
  ++walk_samples;
  const double drift = std::remainder(yaw - planner->desired_yaw(), 2.0 * kPi);
  rep.max_heading_drift_deg = std::max(rep.max_heading_drift_deg, std::abs(drift) * 180.0 / kPi);
}

void StandRun::AccumulateWindow(const RobotState& now,
                                const std::vector<sim::FootContact>& truth, const Control& control) {
  if (have_previous) {
    const double rate = (tau - tau_previous).cwiseAbs().maxCoeff() / c.h;
    rep.max_torque_rate = std::max(rep.max_torque_rate, rate);
    torque_rates.push_back(rate);
  }
  rep.max_torque_fraction = std::max(rep.max_torque_fraction, control.fraction);
  rep.max_base_offset = std::max(rep.max_base_offset, (now.p_WB - sample.p_WB).norm());
  rep.max_reference_offset =
      std::max(rep.max_reference_offset, (sample.p_WB - setup.nominal.p_WB).norm());
  Vector3 sum_pred = Vector3::Zero(), sum_true = Vector3::Zero();
  for (std::size_t f = 0; f < feet; ++f) {
    if (truth[f].force.squaredNorm() > 0.0 || predicted[f].squaredNorm() > 0.0) {
      const double e = (predicted[f] - truth[f].force).norm();
      sq_err += e * e;
      ++n_err;
      rep.force_max_error = std::max(rep.force_max_error, e);
    }
    sum_pred += predicted[f];
    sum_true += truth[f].force;
  }
  sq_total += (sum_pred - sum_true).squaredNorm();
  ++n_total;
  // Slipping feet against the predicted friction.
  const Index n = static_cast<Index>(ews.active().size());
  if (control.solved && z_used.size() == 5 * n) {
    for (Index i = 0; i < n; ++i) {
      const std::size_t f = static_cast<std::size_t>(ews.active()[static_cast<std::size_t>(i)]);
      const double cn = z_used[i];
      const double ct =
          z_used[n + i] + z_used[2 * n + i] + z_used[3 * n + i] + z_used[4 * n + i];
      const bool on_cone = cn > 1e-9 && ct >= (1.0 - 1e-3) * problem.mu[i] * cn;
      if (on_cone) ++rep.cone_samples;
      if (truth[f].slipping) {
        ++rep.slip_samples;
        if (on_cone) ++rep.slip_on_cone;
      }
    }
  }
}

void StandRun::CallTick(const RobotState& now, const Control& control,
                        const TickCallback& tick) {
  TickRecord record;
  record.time = now.time;
  record.p_WB = now.p_WB;
  record.p_WB_ref = sample.p_WB;
  record.contacts = static_cast<int>(problem.contacts());
  record.contact_set_changed = ews.contact_set_changed();
  record.max_torque_fraction = control.fraction;
  record.tau = &tau;
  record.phase1_solved = control.solved;
  record.phase2_solved = control.phase2_solved;
  record.phase1_seconds = control.phase1_seconds;
  record.phase2_seconds = control.phase2_seconds;
  tick(record);
}

void StandRun::CallProgress(const RobotState& now, double tilt, int active,
                            const ProgressCallback& progress) {
  Progress p;
  p.time = now.time;
  p.base_height_error = now.p_WB.z() - setup.height;
  p.tilt_deg = tilt;
  p.contacts_predicted = active;
  p.contacts_true = monitor.touching();
  p.max_torque_fraction = rep.peak_torque_fraction;
  p.solver_failures = rep.phase1_failures;
  p.base_x = now.p_WB.x();
  const double yaw = estimator::Yaw(now.q_WB);
  p.forward_speed = now.v[3] * std::cos(yaw) + now.v[4] * std::sin(yaw);
  progress(p);
}

StandReport StandRun::Finish(const Stopwatch& wall) {
  rep.simulated = simulator.time();
  rep.force_rms_error = n_err > 0 ? std::sqrt(sq_err / n_err) : 0.0;
  rep.total_force_rms_error = n_total > 0 ? std::sqrt(sq_total / n_total) : 0.0;
  rep.wall_seconds = wall.Seconds();
  rep.controller_latency = Summarize(controller_us);
  rep.p99_torque_rate = Summarize(torque_rates).p99;
  rep.phases_latency = Summarize(phases_us);
  for (auto& v : phases_us_by_n) rep.phases_latency_by_contacts.push_back(Summarize(v));
  rep.window_start = monitor.window_start();
  rep.max_height_error = monitor.max_height_error();
  rep.max_tilt_deg = monitor.max_tilt_deg();
  rep.max_foot_slip = monitor.max_foot_slip();
  rep.max_foot_slip_stance = monitor.max_foot_slip_stance();
  rep.slip_window = monitor.slip_window();
  rep.max_foot_slide = monitor.max_foot_slide();
  rep.stances = monitor.stances();
  if (rep.walking) {
    rep.achieved_speed = walk_samples > 0 ? forward_sum / static_cast<double>(walk_samples) : 0.0;
    rep.achieved_lateral_speed =
        walk_samples > 0 ? lateral_sum / static_cast<double>(walk_samples) : 0.0;
    rep.swings = planner->swings();
    rep.early_touchdowns = planner->early_touchdowns();
    rep.late_touchdowns = planner->late_touchdowns();
  }
  // The run is over: the report leaves it.
  if (rep.verdict == sim::Verdict::kDiverged) return std::move(rep);
  rep.verdict = monitor.Finish(ExtraViolations(), &rep.reason);
  return std::move(rep);
}

std::string StandRun::ExtraViolations() const {
  std::string extra;
  if (rep.max_torque_fraction > 1.0) extra += "torque above its limit; ";
  if (rep.safe_ticks > 0) extra += "ticks without a solution; ";
  if (rep.walking) {
    if (walk_samples == 0) {
      extra += "the run ended before the walk window began; ";
    } else {
      // The velocity in the heading frame against the commanded one, within
      // the tolerance of its size (and 5 mm/s, for a walk in place).
      const Vector2 error(rep.achieved_speed - rep.commanded_speed,
                          rep.achieved_lateral_speed - rep.commanded_lateral_speed);
      const double size = std::hypot(rep.commanded_speed, rep.commanded_lateral_speed);
      if (error.norm() > c.criteria.speed_tolerance * size + 0.005) extra += "speed; ";
      if (rep.max_heading_drift_deg > c.criteria.heading_drift_deg) extra += "heading drift; ";
    }
  }
  return extra;
}

}  // namespace

StandReport StandLoop::Impl::Run(const ProgressCallback& progress, const TickCallback& tick,
                                 const PhaseSolvers& solvers) {
  const Stopwatch wall;
  StandRun run(*this, solvers);
  for (long k = 0; k < run.ticks(); ++k) {
    if (!run.Tick(k, progress, tick)) break;
  }
  return run.Finish(wall);
}

std::string ToJson(const StandReport& r) {
  nlohmann::json j;
  j["verdict"] = ToString(r.verdict);
  j["reason"] = r.reason;
  j["robot"] = r.robot;
  j["model_repairs"] = nlohmann::json::array();
  for (const model::ModelRepair& m : r.model_repairs) {
    j["model_repairs"].push_back({{"link", m.link},
                                  {"kind", model::ToString(m.kind)},
                                  {"what", m.what},
                                  {"relative_change", m.relative_change}});
  }
  j["simulated_s"] = r.simulated;
  j["window_start_s"] = r.window_start;
  j["nominal_height_m"] = r.nominal_height;
  j["base_height_error_m"] = r.max_height_error;
  j["tilt_deg"] = r.max_tilt_deg;
  j["foot_slip_m"] = r.max_foot_slip;
  j["foot_slip_window_s"] = r.slip_window;
  j["foot_slip_stance_m"] = r.max_foot_slip_stance;
  j["foot_slide_m"] = r.max_foot_slide;
  j["base_path_error_m"] = r.max_base_offset;
  j["base_path_amplitude_m"] = r.max_reference_offset;
  j["torque_fraction_of_limit"] = r.max_torque_fraction;
  j["max_dtau_dt_Nm_per_s"] = r.max_torque_rate;
  j["p99_dtau_dt_Nm_per_s"] = r.p99_torque_rate;
  j["stances"] = r.stances;
  if (r.walking) {
    j["walk"] = {{"window_start_s", r.walk_window_start},
                 {"commanded_speed_m_s", r.commanded_speed},
                 {"achieved_speed_m_s", r.achieved_speed},
                 {"commanded_lateral_speed_m_s", r.commanded_lateral_speed},
                 {"achieved_lateral_speed_m_s", r.achieved_lateral_speed},
                 {"heading_drift_deg", r.max_heading_drift_deg},
                 {"swings", r.swings},
                 {"early_touchdowns", r.early_touchdowns},
                 {"late_touchdowns", r.late_touchdowns}};
  }
  j["peak_torque_fraction_of_limit"] = r.peak_torque_fraction;
  j["saturated_ticks"] = r.saturated_ticks;
  j["ticks"] = r.ticks;
  j["phase1_failures"] = r.phase1_failures;
  j["phase2_fallbacks"] = r.phase2_fallbacks;
  j["phase1_dense_fallbacks"] = r.phase1_dense_fallbacks;
  j["safe_ticks"] = r.safe_ticks;
  j["contact_set_mismatch_ticks"] = r.contact_set_mismatch;
  j["contact_force_error"] = {
      {"per_foot_rms_N", r.force_rms_error},
      {"per_foot_max_N", r.force_max_error},
      {"total_rms_N", r.total_force_rms_error},
      {"weight_N", r.weight},
      {"per_foot_rms_of_weight", r.weight > 0 ? r.force_rms_error / r.weight : 0.0}};
  j["slipping"] = {{"samples", r.slip_samples},
                   {"on_cone", r.slip_on_cone},
                   {"predicted_on_cone", r.cone_samples}};
  j["real_time_factor"] = r.real_time_factor();
  j["simulator_real_time_factor"] = r.sim_real_time_factor();
  j["wall_s"] = r.wall_seconds;
  j["controller_s"] = r.controller_seconds;
  j["phase1_max_ms"] = 1e3 * r.phase1_max_seconds;
  j["phase2_max_ms"] = 1e3 * r.phase2_max_seconds;
  const auto stats = [](const OrderStats& s) {
    return nlohmann::json{{"count", s.count},   {"min_us", s.min}, {"median_us", s.median},
                          {"p99_us", s.p99}, {"max_us", s.max}};
  };
  j["controller_latency"] = stats(r.controller_latency);
  j["phase1_phase2_latency"] = stats(r.phases_latency);
  nlohmann::json by_n = nlohmann::json::object();
  for (std::size_t n = 0; n < r.phases_latency_by_contacts.size(); ++n) {
    if (r.phases_latency_by_contacts[n].count > 0) {
      by_n[std::to_string(n)] = stats(r.phases_latency_by_contacts[n]);
    }
  }
  j["phase1_phase2_latency_by_contacts"] = by_n;
  return j.dump();
}

}  // namespace stance::stand
