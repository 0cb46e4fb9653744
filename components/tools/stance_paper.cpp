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

#include "stance/core/cli_checks.hpp"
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

/// The command line.
struct PaperOptions {
  std::string config_path = config::DefaultConfigPath();
  std::string scenario_name = "four_feet", phase1_name = "lemke", phase2_name = "newton";
  std::string objective_name, ticks_path, failures_dir;
  double duration = -1.0;
};

/// Parses the command line into `o`; returns -1 to go on, else the exit code
/// (0 for --help, 2 for a bad option).
int ParseCommandLine(int argc, char** argv, PaperOptions& o) {
  CLI::App app{
      "stance-paper: one closed-loop run of the paper's standing experiment (Zapolsky & "
      "Drumwright, Sec. VI) with the Phase I and Phase II solvers asked for; prints one JSON "
      "summary line. deploy/reproduce-paper runs every combination (docs/paper/)."};
  app.add_option("--config", o.config_path, "Robot (stand config, JSON)")->capture_default_str();
  std::map<std::string, std::string> scenario_help;
  for (const auto& [name, s] : Scenarios()) scenario_help[name] = s.what;
  app.add_option("--scenario", o.scenario_name,
                 "four_feet (standing still 0.3 s, the paper's), touchdown (a 1 cm drop onto "
                 "four feet, 0.3 s) or three_legs (a crawl in place, 4.2 s)")
      ->check(CLI::IsMember(scenario_help))
      ->capture_default_str();
  app.add_option("--phase1", o.phase1_name,
                 "Phase I solver: lemke (ours, warm-started from the last tick's basis), "
                 "lemke-cold (ours, from scratch every tick), ipopt (interior point, like the "
                 "paper's fmincon) or dantzig (ODE's LCP solver)")
      ->check(CLI::IsMember({"lemke", "lemke-cold", "ipopt", "dantzig"}))
      ->capture_default_str();
  app.add_option("--phase2", o.phase2_name,
                 "Phase II solver: newton (ours), lemke (ours, the design note's LCP), ipopt, "
                 "dantzig, or none (Phase I's torques are applied: the indeterminate model)")
      ->check(CLI::IsMember({"newton", "lemke", "ipopt", "dantzig", "none"}))
      ->capture_default_str();
  app.add_option("--objective", o.objective_name,
                 "Phase I's objective: paper (kinetic energy, the paper's; default standing) or "
                 "tracking (stance's default; default for three_legs, whose base must shift)")
      ->check(CLI::IsMember(contact::Phase1ObjectiveNames()));
  app.add_option("--duration", o.duration, "Override the scenario's duration [s]")
      ->check(stance::cli::Positive());
  app.add_option("--ticks", o.ticks_path,
                 "Write one CSV row per tick: t, contacts, contact_set_changed, dtau_norm "
                 "(‖τ_k − τ_k−1‖ / h over all joints [N·m/s]), phase1_us, phase2_us, "
                 "phase1_ok, phase2_ok, tau_0 … tau_nq−1 [N·m]");
  app.add_option("--failures", o.failures_dir,
                 "Write each contact problem Phase I could not solve to DIR/phase1-tick-K.json "
                 "(stance-solve contact reads them)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help: 0; a bad option: 2
  }
  return -1;
}

/// The stand config of the scenario, with the objective and solvers asked for.
config::StandConfig ScenarioConfig(const PaperOptions& o, const Scenario& scenario) {
  config::StandConfig config = config::LoadStandConfigFile(o.config_path);
  config::SetMotionType(scenario.motion, config);
  config.duration = o.duration > 0.0 ? o.duration : scenario.duration;
  config.drop_height = scenario.drop_height;
  config.phase1_objective = contact::Phase1ObjectiveNames().at(o.objective_name);
  config.phase2 = o.phase2_name != "none";
  if (config::Walks(scenario.motion)) {  // in place, from early on
    config.walk.forward_speed = 0.0;
    config.walk.lateral_speed = 0.0;
    config.walk.yaw_rate = 0.0;
    config.walk_start = 0.2;
  }
  return config;
}

/// The Phase I and Phase II solvers asked for, as the stand loop calls them.
/// Every solver solves the same QP: without the row 1ᵀc_N ≤ κ, which the
/// references do not have (reference_phases.hpp). Holds the references and
/// counts the ticks (for the --failures files); lives as long as the run.
class PaperSolvers {
 public:
  explicit PaperSolvers(const PaperOptions& o)
      : o_(o),
        phase1_reference_(MakeReference(o.phase1_name)),
        phase2_reference_(MakeReference(o.phase2_name)),
        cold_(o.phase1_name == "lemke-cold") {}

  stand::PhaseSolvers Solvers() {
    stand::PhaseSolvers solvers;
    solvers.phase1 = [this](const contact::ContactProblem& problem,
                            const contact::Phase1Parameters& p, contact::Phase1Workspace& ws,
                            contact::Phase1Result& r) { Phase1(problem, p, ws, r); };
    solvers.phase2 = [this](const contact::ContactProblem& problem, const contact::Phase1Result& r1,
                            const contact::Phase2Parameters& p, contact::Phase2Workspace& ws,
                            contact::Phase2Result& r) { Phase2(problem, r1, p, ws, r); };
    return solvers;
  }

 private:
  void Phase1(const contact::ContactProblem& problem, const contact::Phase1Parameters& p,
              contact::Phase1Workspace& ws, contact::Phase1Result& r) {
    contact::Phase1Parameters params = p;
    params.limit_normal_impulse = false;
    params.warm_start = !cold_;
    if (phase1_reference_) {
      reference::SolvePhase1(*phase1_reference_, problem, params, r);
    } else {
      contact::Phase1Solver::Solve(problem, params, ws, r);
    }
    KeepFailure(problem, r);
    ++tick_;
  }

  void Phase2(const contact::ContactProblem& problem, const contact::Phase1Result& r1,
              const contact::Phase2Parameters& p, contact::Phase2Workspace& ws,
              contact::Phase2Result& r) {
    contact::Phase2Parameters params = p;
    if (phase2_reference_) {
      reference::SolvePhase2(*phase2_reference_, problem, r1, params, r);
    } else {
      params.method = contact::Phase2MethodNames().at(o_.phase2_name);
      contact::Phase2Solver::Solve(problem, r1, params, ws, r);
    }
  }

  /// With --failures: writes a problem Phase I did not solve.
  void KeepFailure(const contact::ContactProblem& problem, const contact::Phase1Result& r) const {
    if (o_.failures_dir.empty() || r.status == contact::PhaseStatus::kSolved) return;
    const std::string path = o_.failures_dir + "/phase1-tick-" + std::to_string(tick_) + ".json";
    std::ofstream out(path);
    out << contact::ToJson(problem).dump(1) << "\n";
    if (!out) throw config::ConfigError("--failures: cannot write " + path);
    std::fprintf(stderr, "stance-paper: tick %ld: Phase I %s (LCP %s): %s\n", tick_,
                 contact::ToString(r.status), lcp::ToString(r.lcp.status), path.c_str());
  }

  const PaperOptions& o_;
  const std::unique_ptr<reference::QpSolver> phase1_reference_;
  const std::unique_ptr<reference::QpSolver> phase2_reference_;
  const bool cold_;
  long tick_ = 0;
};

/// Each tick's torque rate and solve times, and with --ticks its CSV row.
class TickLog {
 public:
  /// Opens the CSV when `path` is not empty (throws ConfigError when it
  /// cannot); `ticks`: the run's, to reserve for.
  TickLog(const std::string& path, Index nq, double h, bool phase2, std::size_t ticks)
      : nq_(nq), h_(h), phase2_(phase2), previous_(VectorX::Zero(nq)) {
    rates.reserve(ticks);
    phase1_s.reserve(ticks);
    phase2_s.reserve(ticks);
    if (path.empty()) return;
    csv_ = std::fopen(path.c_str(), "w");
    if (csv_ == nullptr) throw config::ConfigError("--ticks: cannot write " + path);
    std::fprintf(csv_, "t,contacts,contact_set_changed,dtau_norm,phase1_us,phase2_us,phase1_ok,"
                       "phase2_ok");
    for (Index j = 0; j < nq_; ++j) std::fprintf(csv_, ",tau_%ld", static_cast<long>(j));
    std::fprintf(csv_, "\n");
  }
  TickLog(const TickLog&) = delete;
  TickLog& operator=(const TickLog&) = delete;
  ~TickLog() {
    if (csv_ != nullptr) std::fclose(csv_);
  }

  void Add(const stand::TickRecord& r) {
    // The first tick has no previous torque: its rate would be the jump from zero.
    const double rate = have_previous_ ? (*r.tau - previous_).norm() / h_ : 0.0;
    if (have_previous_) rates.push_back(rate);
    previous_ = *r.tau;
    have_previous_ = true;
    if (r.phase1_solved) phase1_s.push_back(r.phase1_seconds);
    if (r.phase2_solved) phase2_s.push_back(r.phase2_seconds);
    if (!r.phase1_solved || (phase2_ && r.contacts > 0 && !r.phase2_solved)) ++unsolved;
    if (csv_ == nullptr) return;
    std::fprintf(csv_, "%.4f,%d,%d,%.9g,%.3f,%.3f,%d,%d", r.time, r.contacts,
                 r.contact_set_changed ? 1 : 0, rate, 1e6 * r.phase1_seconds,
                 1e6 * r.phase2_seconds, r.phase1_solved ? 1 : 0, r.phase2_solved ? 1 : 0);
    for (Index j = 0; j < nq_; ++j) std::fprintf(csv_, ",%.9g", (*r.tau)[j]);
    std::fprintf(csv_, "\n");
  }

  /// Closes the CSV; false when writing it failed.
  bool Close() {
    if (csv_ == nullptr) return true;
    FILE* const csv = csv_;
    csv_ = nullptr;
    return !(std::ferror(csv) != 0 || std::fclose(csv) != 0);
  }

  std::vector<double> rates, phase1_s, phase2_s;  ///< [N·m/s], [s], [s]
  long unsolved = 0;

 private:
  const Index nq_;
  const double h_;
  const bool phase2_;
  VectorX previous_;
  bool have_previous_ = false;
  FILE* csv_ = nullptr;
};

nlohmann::json Summary(const PaperOptions& o, const stand::StandReport& report, double h,
                       const TickLog& log) {
  nlohmann::json summary;
  summary["scenario"] = o.scenario_name;
  summary["phase1"] = o.phase1_name;
  summary["phase2"] = o.phase2_name;
  summary["objective"] = o.objective_name;
  summary["robot"] = report.robot;
  summary["h_s"] = h;
  summary["ticks"] = report.ticks;
  summary["unsolved_ticks"] = log.unsolved;
  summary["phase2_fallbacks"] = report.phase2_fallbacks;
  summary["verdict"] = ToString(report.verdict);
  summary["reason"] = report.reason;
  summary["tilt_deg"] = report.max_tilt_deg;
  summary["base_height_error_m"] = report.max_height_error;
  summary["dtau_norm_Nm_per_s"] = Stats(log.rates, 1.0);
  summary["phase1_ms"] = Stats(log.phase1_s, 1e3);
  summary["phase2_ms"] = Stats(log.phase2_s, 1e3);
  return summary;
}

}  // namespace

int main(int argc, char** argv) {
  PaperOptions o;
  const int parsed = ParseCommandLine(argc, argv, o);
  if (parsed >= 0) return parsed;

  const Scenario& scenario = Scenarios().at(o.scenario_name);
  if (o.objective_name.empty()) o.objective_name = scenario.objective;
  nlohmann::json summary;
  bool all_solved = false;
  try {
    const config::StandConfig config = ScenarioConfig(o, scenario);
    stand::StandLoop loop(config);
    PaperSolvers solvers(o);
    const auto ticks = static_cast<std::size_t>(std::llround(config.duration / config.h));
    TickLog log(o.ticks_path, loop.model().nq(), config.h, config.phase2, ticks);
    const stand::StandReport report =
        loop.Run({}, [&log](const stand::TickRecord& r) { log.Add(r); }, solvers.Solvers());
    if (!log.Close()) {
      std::fprintf(stderr, "stance-paper: --ticks: writing %s failed\n", o.ticks_path.c_str());
      return 1;
    }
    all_solved = log.unsolved == 0 && report.ticks == static_cast<long>(ticks);
    summary = Summary(o, report, config.h, log);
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
