// StandLoop: simulator → estimator → Phase I → Phase II → actuation, at h.
#include "stance/stand/stand_loop.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/clock.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/sim/simulator.hpp"

namespace stance::stand {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

model::Model LoadModel(const StandConfig& c) {
  model::LoadOptions options;
  options.feet = c.feet;
  return model::Model::FromUrdfFile(c.model_path, options);
}

/// Standing posture from the config, at the nominal base height.
model::RobotState NominalState(const StandConfig& c, const model::Model& model, double* height) {
  model::RobotState s = model.MakeRobotState();
  for (const auto& [name, angle] : c.joint_angles) {
    const Index k = model.JointIndex(name);
    if (k < 0) {
      throw ConfigError(c.source + ": standing.joint_angles: joint '" + name + "' is not in " +
                        c.model_path);
    }
    if (angle < model.lower_limits()[k] || angle > model.upper_limits()[k]) {
      throw ConfigError(c.source + ": standing.joint_angles." + name + ": " +
                        std::to_string(angle) + " is outside the joint's limits [" +
                        std::to_string(model.lower_limits()[k]) + ", " +
                        std::to_string(model.upper_limits()[k]) + "]");
    }
    s.q[k] = angle;
  }
  // Height at which the lowest foot sphere touches z = 0 (base level at z = 0 first).
  const std::vector<Vector3> feet = model.FootCentres(s);
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < feet.size(); ++k) {
    lowest = std::min(lowest, feet[k].z() - model.description().feet[k].radius);
  }
  const double touching = -lowest;
  *height = c.base_height.value_or(touching);
  if (*height < touching - 0.005) {
    throw ConfigError(c.source + ": standing.base_height " + std::to_string(*height) +
                      " m puts a foot " + std::to_string(1e3 * (touching - *height)) +
                      " mm into the ground (the feet touch at " + std::to_string(touching) + " m)");
  }
  s.p_WB.z() = *height;
  return s;
}

estimator::DesiredMotion MakeMotion(const StandConfig& c, const model::Model& model,
                                    const model::RobotState& nominal) {
  if (c.motion == MotionType::kSway) return estimator::DesiredMotion::Sway(model, nominal, c.sway);
  return estimator::DesiredMotion::Posture(nominal);
}

double TiltDeg(const Eigen::Quaterniond& q) {
  const double c = std::clamp(q.toRotationMatrix()(2, 2), -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

}  // namespace

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kStood:
      return "stood";
    case Verdict::kOutOfBounds:
      return "out_of_bounds";
    case Verdict::kFell:
      return "fell";
    case Verdict::kDiverged:
      return "diverged";
  }
  return "unknown";
}

struct StandLoop::Impl {
  StandConfig config;
  model::Model model;
  double height = 0.0;
  model::RobotState nominal;
  estimator::DesiredMotion motion;

  explicit Impl(const StandConfig& c)
      : config(c),
        model(LoadModel(c)),
        nominal(NominalState(c, model, &height)),
        motion(MakeMotion(c, model, nominal)) {}

  StandReport Run(const ProgressCallback& progress);
};

StandLoop::StandLoop(const StandConfig& config) : impl_(std::make_unique<Impl>(config)) {}
StandLoop::StandLoop(StandLoop&&) noexcept = default;
StandLoop& StandLoop::operator=(StandLoop&&) noexcept = default;
StandLoop::~StandLoop() = default;
const model::Model& StandLoop::model() const { return impl_->model; }
const model::RobotState& StandLoop::nominal_state() const { return impl_->nominal; }
double StandLoop::nominal_height() const { return impl_->height; }
StandReport StandLoop::Run(const ProgressCallback& progress) { return impl_->Run(progress); }

StandReport StandLoop::Impl::Run(const ProgressCallback& progress) {
  const Stopwatch wall;
  const StandConfig& c = config;
  const Index nq = model.nq(), nv = model.nv(), nf = model.num_feet();
  const std::size_t feet = static_cast<std::size_t>(nf);
  StandReport rep;
  rep.robot = model.name();
  rep.nominal_height = height;
  rep.weight = model.total_mass() * model.description().gravity.norm();

  sim::Simulator simulator(model, c.simulator);
  model::RobotState initial = nominal;
  initial.p_WB.z() += c.drop_height;
  simulator.Reset(initial);

  estimator::EstimatorParameters ep;
  ep.h = c.h;
  ep.ground.mu = c.mu;
  ep.ground.height = c.simulator.ground_height;
  ep.detection = c.detection;
  ep.gains = c.gains;
  estimator::Workspace ews(model);
  contact::ContactProblem problem;
  estimator::MotionSample sample = motion.MakeSample();
  contact::Phase1Workspace p1ws(nv, nf);
  contact::Phase2Workspace p2ws(nv, nf);
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  const contact::Phase1Parameters p1;
  const contact::Phase2Parameters p2;

  const VectorX& limit = model.effort_limits();
  VectorX tau = VectorX::Zero(nq), request = VectorX::Zero(nq), held = VectorX::Zero(nq);
  bool have_held = false;
  std::vector<Vector3> predicted(feet, Vector3::Zero());
  VectorX z_used;

  const long ticks = static_cast<long>(std::llround(c.duration / c.h));
  double t_touch = -1.0;
  bool window = false;
  std::vector<Vector3> p0(feet);
  std::vector<double> slide0(feet, 0.0);
  double sq_err = 0.0, sq_total = 0.0;
  long n_err = 0, n_total = 0;

  for (long k = 0; k < ticks; ++k) {
    const model::RobotState& state = simulator.state();
    const double t = state.time;

    // --- controller ---
    const Stopwatch ctrl;
    motion.Evaluate(t, sample);
    const estimator::EstimateStatus es =
        estimator::Estimate(model, ep, state, sample, ews, problem);
    bool solved = false;
    if (es == estimator::EstimateStatus::kOk) {
      if (ews.contact_set_changed()) {
        p1ws.ResetWarmStart();
        p2ws.ResetWarmStart();
      }
      contact::Phase1Solver::Solve(problem, p1, p1ws, r1);
      rep.phase1_max_seconds = std::max(rep.phase1_max_seconds, r1.seconds);
      if (r1.status == contact::PhaseStatus::kSolved) {
        solved = true;
        if (c.phase2 && problem.contacts() > 0) {
          contact::Phase2Solver::Solve(problem, r1, p2, p2ws, r2);
          rep.phase2_max_seconds = std::max(rep.phase2_max_seconds, r2.seconds);
          if (r2.status != contact::PhaseStatus::kSolved) ++rep.phase2_fallbacks;
          const bool usable = r2.status == contact::PhaseStatus::kSolved ||
                              r2.status == contact::PhaseStatus::kFallback;
          request = usable ? r2.x : r1.x;
          z_used = usable ? r2.z : r1.z;
        } else {
          request = r1.x;
          z_used = r1.z;
        }
      } else {
        ++rep.phase1_failures;
      }
    } else {
      ++rep.phase1_failures;
    }
    if (!solved || !request.allFinite()) {
      ++rep.safe_ticks;
      request = have_held ? held : VectorX::Zero(nq);
      z_used.setZero(5 * problem.contacts());
    }
    // Actuation: clamp to the effort limits.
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
    held = tau;
    have_held = true;
    estimator::ContactForces(ews, z_used, c.h, predicted);
    rep.controller_seconds += ctrl.Seconds();

    // --- world ---
    const Stopwatch step;
    const sim::StepStatus ss = simulator.Step(tau);
    rep.sim_seconds += step.Seconds();
    ++rep.ticks;
    if (ss != sim::StepStatus::kOk) {
      rep.verdict = Verdict::kDiverged;
      rep.reason = std::string("simulator: ") + sim::ToString(ss);
      break;
    }
    const model::RobotState& now = simulator.state();
    const std::vector<sim::FootContact>& truth = simulator.contacts();

    // --- measurements ---
    int touching = 0, active = 0;
    for (std::size_t f = 0; f < feet; ++f) {
      touching += truth[f].touching ? 1 : 0;
      active += ews.feet()[f].active ? 1 : 0;
      if (truth[f].touching != ews.feet()[f].active) {
        ++rep.contact_set_mismatch;
        break;
      }
    }
    if (t_touch < 0.0 && touching == static_cast<int>(nf)) t_touch = now.time;
    const double height_error = std::abs(now.p_WB.z() - height);
    const double tilt = TiltDeg(now.q_WB);
    if (height_error > c.criteria.fall_height || tilt > c.criteria.fall_tilt_deg) {
      rep.verdict = Verdict::kFell;
      rep.reason = "fell at t = " + std::to_string(now.time) + " s (height error " +
                   std::to_string(height_error) + " m, tilt " + std::to_string(tilt) + " deg)";
      break;
    }
    if (!window && t_touch >= 0.0 && now.time >= t_touch + c.criteria.settle - 1e-12) {
      window = true;
      rep.window_start = now.time;
      for (std::size_t f = 0; f < feet; ++f) {
        p0[f] = truth[f].p_WP;
        slide0[f] = truth[f].slide;
      }
    }
    if (window) {
      rep.max_torque_fraction = std::max(rep.max_torque_fraction, fraction);
      rep.max_base_offset = std::max(rep.max_base_offset, (now.p_WB - sample.p_WB).norm());
      rep.max_reference_offset =
          std::max(rep.max_reference_offset, (sample.p_WB - nominal.p_WB).norm());
      rep.max_height_error = std::max(rep.max_height_error, height_error);
      rep.max_tilt_deg = std::max(rep.max_tilt_deg, tilt);
      Vector3 sum_pred = Vector3::Zero(), sum_true = Vector3::Zero();
      for (std::size_t f = 0; f < feet; ++f) {
        if (truth[f].touching) {
          rep.max_foot_slip = std::max(rep.max_foot_slip, (truth[f].p_WP - p0[f]).head<2>().norm());
          rep.max_foot_slide = std::max(rep.max_foot_slide, truth[f].slide - slide0[f]);
        }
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
      if (solved && z_used.size() == 5 * n) {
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
    if (progress && (k + 1) % std::max<long>(1, std::lround(1.0 / c.h)) == 0) {
      Progress p;
      p.time = now.time;
      p.base_height_error = now.p_WB.z() - height;
      p.tilt_deg = tilt;
      p.contacts_predicted = active;
      p.contacts_true = touching;
      p.max_torque_fraction = rep.peak_torque_fraction;
      p.solver_failures = rep.phase1_failures;
      progress(p);
    }
  }
  rep.simulated = simulator.time();
  rep.force_rms_error = n_err > 0 ? std::sqrt(sq_err / n_err) : 0.0;
  rep.total_force_rms_error = n_total > 0 ? std::sqrt(sq_total / n_total) : 0.0;
  rep.wall_seconds = wall.Seconds();
  if (rep.verdict == Verdict::kDiverged || !rep.reason.empty()) return rep;
  if (!window) {
    rep.verdict = Verdict::kFell;
    rep.reason = t_touch < 0.0 ? "the feet never all touched the ground"
                               : "the run ended before the evaluation window began";
    return rep;
  }
  std::string why;
  if (rep.max_height_error > c.criteria.height) why += "base height error; ";
  if (rep.max_tilt_deg > c.criteria.tilt_deg) why += "tilt; ";
  if (rep.max_foot_slip > c.criteria.slip) why += "foot slip; ";
  if (rep.max_torque_fraction > 1.0) why += "torque above its limit; ";
  if (rep.safe_ticks > 0) why += "ticks without a solution; ";
  rep.verdict = why.empty() ? Verdict::kStood : Verdict::kOutOfBounds;
  if (!why.empty()) rep.reason = why.substr(0, why.size() - 2);
  return rep;
}

std::string ToJson(const StandReport& r) {
  nlohmann::json j;
  j["verdict"] = ToString(r.verdict);
  j["reason"] = r.reason;
  j["robot"] = r.robot;
  j["simulated_s"] = r.simulated;
  j["window_start_s"] = r.window_start;
  j["nominal_height_m"] = r.nominal_height;
  j["base_height_error_m"] = r.max_height_error;
  j["tilt_deg"] = r.max_tilt_deg;
  j["foot_slip_m"] = r.max_foot_slip;
  j["foot_slide_m"] = r.max_foot_slide;
  j["base_path_error_m"] = r.max_base_offset;
  j["base_path_amplitude_m"] = r.max_reference_offset;
  j["torque_fraction_of_limit"] = r.max_torque_fraction;
  j["peak_torque_fraction_of_limit"] = r.peak_torque_fraction;
  j["saturated_ticks"] = r.saturated_ticks;
  j["ticks"] = r.ticks;
  j["phase1_failures"] = r.phase1_failures;
  j["phase2_fallbacks"] = r.phase2_fallbacks;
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
  return j.dump();
}

}  // namespace stance::stand
