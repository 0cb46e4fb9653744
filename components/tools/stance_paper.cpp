// stance-paper: one closed-loop run of the paper's standing experiment
// (Zapolsky & Drumwright, Sec. VI: a quadruped on four point feet, h = 1 ms,
// 0.3 s = 300 iterations), with Phase I and Phase II solved by the solver
// asked for. deploy/reproduce-paper runs it for every solver and scenario and
// turns the rows into the paper's Fig. 3 / Fig. 5 and Table I (docs/paper/).
//
// Reads:  --config FILE (a stand config, docs/stand-config.md; default the
//         quadruped), the scenario and the solvers.
// Writes: --ticks FILE.csv, one row per tick (the torques applied, ‖dτ/dt‖,
//         each phase's solve time), and one JSON summary line on stdout.
// Exit:   0 the run ended with every tick solved, 1 a tick was not (safe
//         mode, a solver failure, a fall), 2 bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stance/contact/contact_json.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/order_stats.hpp"
#include "stance/model/robot_description.hpp"
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/reference/reference_phases.hpp"
#include "stance/config/stand_config.hpp"
#include "stance/stand/stand_loop.hpp"

namespace {

using namespace stance;

/// The paper's experiment and the two cases it names besides (Sec. III:
/// indeterminacy also arises on three legs; and a touchdown).
struct Scenario {
  const char* what;
  config::MotionType motion;
  double duration;     ///< [s]
  double drop_height;  ///< [m]
  /// Phase I's objective by default: the paper's where the base stands still;
  /// the crawl needs its base shifted over the support triangle, which the
  /// paper's objective (it brakes the base) does not do (docs/motion.md).
  const char* objective;
};
const std::map<std::string, Scenario>& Scenarios() {
  static const std::map<std::string, Scenario> s = {
      {"four_feet", {"standing on four feet from rest (the paper's Fig. 5 and Table I)",
                     config::MotionType::kStand, 0.3, 0.0, "paper"}},
      {"touchdown",
       {"dropped 1 cm, landing on four feet", config::MotionType::kStand, 0.3, 0.01, "paper"}},
      {"three_legs", {"crawl in place: one leg at a time lifts, three support the robot",
                      config::MotionType::kCrawl, 4.2, 0.0, "tracking"}},
  };
  return s;
}

/// A Phase I or Phase II solver by name: ours, or a reference.
std::unique_ptr<reference::QpSolver> MakeReference(const std::string& name) {
  if (name == "ipopt") return std::make_unique<reference::IpoptQpSolver>();
  if (name == "dantzig") return std::make_unique<reference::DantzigQpSolver>();
  return nullptr;
}

nlohmann::json Stats(std::vector<double> values, double scale) {
  double sum = 0.0;
  for (double v : values) sum += v;
  const OrderStats s = Summarize(values);
  return {{"count", s.count},
          {"min", scale * s.min},
          {"mean", s.count > 0 ? scale * sum / static_cast<double>(s.count) : 0.0},
          {"median", scale * s.median},
          {"p99", scale * s.p99},
          {"max", scale * s.max}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "stance-paper: one closed-loop run of the paper's standing experiment (Zapolsky & "
      "Drumwright, Sec. VI) with the Phase I and Phase II solvers asked for; prints one JSON "
      "summary line. deploy/reproduce-paper runs every combination (docs/paper/)."};
  std::string config_path = config::DefaultConfigPath();
  std::string scenario_name = "four_feet", phase1_name = "lemke", phase2_name = "newton";
  std::string objective_name, ticks_path, failures_dir;
  double duration = -1.0;
  app.add_option("--config", config_path, "Robot (stand config, JSON)")->capture_default_str();
  std::map<std::string, std::string> scenario_help;
  for (const auto& [name, s] : Scenarios()) scenario_help[name] = s.what;
  app.add_option("--scenario", scenario_name,
                 "four_feet (standing still 0.3 s, the paper's), touchdown (a 1 cm drop onto "
                 "four feet, 0.3 s) or three_legs (a crawl in place, 4.2 s)")
      ->check(CLI::IsMember(scenario_help))
      ->capture_default_str();
  app.add_option("--phase1", phase1_name,
                 "Phase I solver: lemke (ours, warm-started from the last tick's basis), "
                 "lemke-cold (ours, from scratch every tick), ipopt (interior point, like the "
                 "paper's fmincon) or dantzig (ODE's LCP solver)")
      ->check(CLI::IsMember({"lemke", "lemke-cold", "ipopt", "dantzig"}))
      ->capture_default_str();
  app.add_option("--phase2", phase2_name,
                 "Phase II solver: newton (ours), lemke (ours, the design note's LCP), ipopt, "
                 "dantzig, or none (Phase I's torques are applied: the indeterminate model)")
      ->check(CLI::IsMember({"newton", "lemke", "ipopt", "dantzig", "none"}))
      ->capture_default_str();
  app.add_option("--objective", objective_name,
                 "Phase I's objective: paper (kinetic energy, the paper's; default standing) or "
                 "tracking (stance's default; default for three_legs, whose base must shift)")
      ->check(CLI::IsMember(contact::Phase1ObjectiveNames()));
  app.add_option("--duration", duration, "Override the scenario's duration [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--ticks", ticks_path,
                 "Write one CSV row per tick: t, contacts, contact_set_changed, dtau_norm "
                 "(‖τ_k − τ_k−1‖ / h over all joints [N·m/s]), phase1_us, phase2_us, "
                 "phase1_ok, phase2_ok, tau_0 … tau_nq−1 [N·m]");
  app.add_option("--failures", failures_dir,
                 "Write each contact problem Phase I could not solve to DIR/phase1-tick-K.json "
                 "(stance-solve contact reads them)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help: 0; a bad option: 2
  }

  const Scenario& scenario = Scenarios().at(scenario_name);
  if (objective_name.empty()) objective_name = scenario.objective;
  nlohmann::json summary;
  bool all_solved = false;
  try {
    config::StandConfig config = config::LoadStandConfigFile(config_path);
    config::SetMotionType(scenario.motion, config);
    config.duration = duration > 0.0 ? duration : scenario.duration;
    config.drop_height = scenario.drop_height;
    config.phase1_objective = contact::Phase1ObjectiveNames().at(objective_name);
    config.phase2 = phase2_name != "none";
    if (config::Walks(scenario.motion)) {  // in place, from early on
      config.walk.forward_speed = 0.0;
      config.walk.lateral_speed = 0.0;
      config.walk.yaw_rate = 0.0;
      config.walk_start = 0.2;
    }
    stand::StandLoop loop(config);

    // Every solver solves the same QP: without the row 1ᵀc_N ≤ κ, which the
    // references do not have (reference_phases.hpp).
    const std::unique_ptr<reference::QpSolver> phase1_reference = MakeReference(phase1_name);
    const std::unique_ptr<reference::QpSolver> phase2_reference = MakeReference(phase2_name);
    const bool cold = phase1_name == "lemke-cold";
    long tick = 0;
    const auto keep_failure = [&](const contact::ContactProblem& problem,
                                  const contact::Phase1Result& r) {
      if (failures_dir.empty() || r.status == contact::PhaseStatus::kSolved) return;
      const std::string path = failures_dir + "/phase1-tick-" + std::to_string(tick) + ".json";
      std::ofstream out(path);
      out << contact::ToJson(problem).dump(1) << "\n";
      if (!out) throw config::ConfigError("--failures: cannot write " + path);
      std::fprintf(stderr, "stance-paper: tick %ld: Phase I %s (LCP %s): %s\n", tick,
                   contact::ToString(r.status), lcp::ToString(r.lcp.status), path.c_str());
    };
    stand::PhaseSolvers solvers;
    solvers.phase1 = [&](const contact::ContactProblem& problem, const contact::Phase1Parameters& p,
                         contact::Phase1Workspace& ws, contact::Phase1Result& r) {
      contact::Phase1Parameters params = p;
      params.limit_normal_impulse = false;
      params.warm_start = !cold;
      if (phase1_reference) {
        reference::SolvePhase1(*phase1_reference, problem, params, r);
      } else {
        contact::Phase1Solver::Solve(problem, params, ws, r);
      }
      keep_failure(problem, r);
      ++tick;
    };
    solvers.phase2 = [&](const contact::ContactProblem& problem, const contact::Phase1Result& r1,
                         const contact::Phase2Parameters& p, contact::Phase2Workspace& ws,
                         contact::Phase2Result& r) {
      contact::Phase2Parameters params = p;
      if (phase2_reference) {
        reference::SolvePhase2(*phase2_reference, problem, r1, params, r);
      } else {
        params.method = contact::Phase2MethodNames().at(phase2_name);
        contact::Phase2Solver::Solve(problem, r1, params, ws, r);
      }
    };

    FILE* csv = nullptr;
    const Index nq = loop.model().nq();
    if (!ticks_path.empty()) {
      csv = std::fopen(ticks_path.c_str(), "w");
      if (csv == nullptr) throw config::ConfigError("--ticks: cannot write " + ticks_path);
      std::fprintf(csv, "t,contacts,contact_set_changed,dtau_norm,phase1_us,phase2_us,phase1_ok,"
                        "phase2_ok");
      for (Index j = 0; j < nq; ++j) std::fprintf(csv, ",tau_%ld", static_cast<long>(j));
      std::fprintf(csv, "\n");
    }
    const auto ticks = static_cast<std::size_t>(std::llround(config.duration / config.h));
    std::vector<double> rates, phase1_s, phase2_s;
    rates.reserve(ticks);
    phase1_s.reserve(ticks);
    phase2_s.reserve(ticks);
    VectorX previous = VectorX::Zero(nq);
    bool have_previous = false;
    long unsolved = 0;
    const double h = config.h;
    const auto row = [&](const stand::TickRecord& r) {
      // The first tick has no previous torque: its rate would be the jump from zero.
      const double rate = have_previous ? (*r.tau - previous).norm() / h : 0.0;
      if (have_previous) rates.push_back(rate);
      previous = *r.tau;
      have_previous = true;
      if (r.phase1_solved) phase1_s.push_back(r.phase1_seconds);
      if (r.phase2_solved) phase2_s.push_back(r.phase2_seconds);
      if (!r.phase1_solved || (config.phase2 && r.contacts > 0 && !r.phase2_solved)) ++unsolved;
      if (csv == nullptr) return;
      std::fprintf(csv, "%.4f,%d,%d,%.9g,%.3f,%.3f,%d,%d", r.time, r.contacts,
                   r.contact_set_changed ? 1 : 0, rate, 1e6 * r.phase1_seconds,
                   1e6 * r.phase2_seconds, r.phase1_solved ? 1 : 0, r.phase2_solved ? 1 : 0);
      for (Index j = 0; j < nq; ++j) std::fprintf(csv, ",%.9g", (*r.tau)[j]);
      std::fprintf(csv, "\n");
    };
    const stand::StandReport report = loop.Run({}, row, solvers);
    if (csv != nullptr && (std::ferror(csv) != 0 || std::fclose(csv) != 0)) {
      std::fprintf(stderr, "stance-paper: --ticks: writing %s failed\n", ticks_path.c_str());
      return 1;
    }
    all_solved = unsolved == 0 && report.ticks == static_cast<long>(ticks);
    summary["scenario"] = scenario_name;
    summary["phase1"] = phase1_name;
    summary["phase2"] = phase2_name;
    summary["objective"] = objective_name;
    summary["robot"] = report.robot;
    summary["h_s"] = h;
    summary["ticks"] = report.ticks;
    summary["unsolved_ticks"] = unsolved;
    summary["phase2_fallbacks"] = report.phase2_fallbacks;
    summary["verdict"] = ToString(report.verdict);
    summary["reason"] = report.reason;
    summary["tilt_deg"] = report.max_tilt_deg;
    summary["base_height_error_m"] = report.max_height_error;
    summary["dtau_norm_Nm_per_s"] = Stats(rates, 1.0);
    summary["phase1_ms"] = Stats(phase1_s, 1e3);
    summary["phase2_ms"] = Stats(phase2_s, 1e3);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "stance-paper: %s\n", e.what());
    return 2;
  } catch (const model::ModelError& e) {
    std::fprintf(stderr, "stance-paper: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stance-paper: internal error: %s\n", e.what());
    return 1;
  }
  std::printf("%s\n", summary.dump().c_str());
  return all_solved ? 0 : 1;
}
