// stance-phase1: the Phase I stage. ContactProblem in, ContactSolution out.
//
// Pure math: it knows nothing about the robot. Each problem is solved in the
// reader's callback (one thread hop per stage) with a workspace sized once
// for the message capacities, so the tick allocates nothing.
//
// --solver ipopt|dantzig solves the same QP with Ipopt (interior point) or
// ODE's Dantzig LCP solver instead of Lemke (references: they allocate and
// take milliseconds): an implementation to hot-swap in, or to compare with
// Lemke on a recording (reference_phases.hpp). They solve without the row
// 1ᵀc_N ≤ κ (as Lemke with --no-normal-limit), Ipopt returns the interior
// point of the optimal face rather than a vertex, and their iterations are
// reported as "pivots".
#include <memory>
#include <string>

#include "stance/core/cli_checks.hpp"
#include "stance/bus/convert.hpp"
#include "stance/bus/node.hpp"
#include "stance/contact/phase1.hpp"
#if STANCE_WITH_REFERENCE  // CMake option STANCE_WITH_REFERENCE: --solver ipopt|dantzig
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/reference/reference_phases.hpp"
#endif

namespace {

using namespace stance;

/// What a solve's result says, logged and counted: the dense form after a
/// factored failure; a bad input (rejected, by reason); a failure.
void Check(const contact::ContactProblem& problem, const contact::Phase1Parameters& params,
           const contact::Phase1Result& result, std::uint64_t tick, bus::StageReporter& report) {
  if (result.lcp_form != params.lcp_form) {
    bus::Log(bus::LogLevel::kInfo, "tick %llu: factored LCP %s, solved in the dense form",
             static_cast<unsigned long long>(tick), lcp::ToString(result.factored_failure));
  }
  if (result.status == contact::PhaseStatus::kBadInput) {
    // Well-formed bytes, impossible problem (M not symmetric, μ < 0, ...).
    const std::string why = contact::Validate(problem);
    report.Rejected(why.empty() ? "problem: beyond the workspace's sizes" : why.c_str(), tick);
  } else if (result.status != contact::PhaseStatus::kSolved) {
    report.counters().failures.fetch_add(1, std::memory_order_relaxed);
    bus::Log(bus::LogLevel::kWarn, "tick %llu: Phase I %s (LCP %s, %d pivots)",
             static_cast<unsigned long long>(tick), contact::ToString(result.status),
             lcp::ToString(result.lcp.status), result.lcp.pivots);
  }
}

int Run(const bus::NodeOptions& opt, const contact::Phase1Parameters& params,
        const std::string& solver, bus::Signals& signals) {
  bus::Bus dds(bus::ParticipantOptions(opt, "phase1"));
  bus::StageReporter report(dds, bus::Stage::kPhase1, opt);
  bus::StageOutput<msg::ContactSolution> out(dds, report, bus::kPhase1Topic, bus::Stage::kPhase1,
                                             opt);
  bus::StageInput input(report.counters(), "contact_problem", bus::Stage::kEstimator);

  contact::Phase1Workspace workspace(msg::MAX_DOF, msg::MAX_CONTACTS);
#if STANCE_WITH_REFERENCE
  std::unique_ptr<reference::QpSolver> reference_solver;  // null: Lemke
  if (solver == "ipopt") reference_solver = std::make_unique<reference::IpoptQpSolver>();
  if (solver == "dantzig") reference_solver = std::make_unique<reference::DantzigQpSolver>();
#endif
  contact::ContactProblem problem;
  contact::Phase1Result result;

  auto reader = bus::MakeStageInput<msg::ContactProblem>(
      dds,
      [&](const msg::ContactProblem& in, std::int64_t taken_ns) {
        // Stale, far ahead, or a re-send of the problem just solved: dropped.
        if (!input.Take(in.header(), taken_ns)) return;
        const std::uint64_t tick = in.header().tick();
        msg::ContactSolution& solution = out.Begin(in.header(), taken_ns);
        const bus::ConvertError bad =
            in.status() == 0 ? bus::FromMessage(in, problem) : "estimator reported a bad state";
        if (!bus::Ok(bad)) {
          result.status = contact::PhaseStatus::kBadInput;
          result.z.setZero(0);
          result.x.setZero(0);
          report.Rejected(bad, tick);
        } else {
#if STANCE_WITH_REFERENCE
          if (reference_solver) {
            reference::SolvePhase1(*reference_solver, problem, params, result);
          } else
#endif
          {
            if (in.contact_set_changed() != 0) workspace.ResetWarmStart();
            contact::Phase1Solver::Solve(problem, params, workspace, result);
          }
          Check(problem, params, result, tick, report);
        }
        bus::ToMessage(result, solution);
        out.Publish();
      },
      bus::TopicOf<msg::ContactProblem>::kDefaultTopic, bus::Stage::kEstimator, opt);

  bus::Log(bus::LogLevel::kInfo,
           "ready on domain %d (%s), strength %d, solver %s (%s LCP, %s objective)", opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength, solver.c_str(),
           contact::ToString(params.lcp_form), contact::ToString(params.objective));
  return bus::ServeStage(signals, dds, report, out);
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-phase1: Phase I of the contact solve (Lemke on the maximum-dissipation QP).\n"
      "Subscribes stance/contact_problem, publishes stance/phase1_solution."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "phase1");
  contact::Phase1Parameters params;
  app.add_flag("!--no-warm-start", params.warm_start, "Solve every tick from scratch");
  app.add_flag("!--no-normal-limit", params.limit_normal_impulse,
               "Drop the row 1ᵀc_N ≤ κ (the paper's bound on the total normal impulse)");
  std::string solver = "lemke";
#if STANCE_WITH_REFERENCE
  app.add_option("--solver", solver,
                 "lemke (ours, allocation-free), ipopt (the interior-point reference) or "
                 "dantzig (ODE's LCP solver); the references solve without the normal-impulse "
                 "row and take milliseconds")
      ->check(CLI::IsMember({"lemke", "ipopt", "dantzig"}))
      ->capture_default_str();
#else
  app.add_option("--solver", solver,
                 "lemke (ours, allocation-free); this build has no reference solvers "
                 "(CMake option STANCE_WITH_REFERENCE)")
      ->check(CLI::IsMember({"lemke"}))
      ->capture_default_str();
#endif
  app.add_option("--objective", params.objective,
                 "What Phase I minimizes: tracking (the deviation from the estimator's desired "
                 "base motion, which it then realizes) or paper (the kinetic energy after the "
                 "step, which brakes the base); docs/contact-qp.md")
      ->transform(CLI::CheckedTransformer(contact::Phase1ObjectiveNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase1Objective::kTracking));
  app.add_option("--lcp-form", params.lcp_form,
                 "Lemke's LCP: factored (pyramid generators, rank ≤ 14, O(n) per pivot) or dense "
                 "(the design note's 7n + 1 rows); the same optimum either way")
      ->transform(CLI::CheckedTransformer(contact::Phase1LcpFormNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase1LcpForm::kFactored));
  app.add_option("--max-pivots", params.lemke.max_pivots,
                 "Lemke pivot cap (0: 20 n + 100)")
      ->check(stance::cli::NonNegative());
  return bus::RunNode(app, argc, argv, opt, "phase1", [&] { return Run(opt, params, solver, signals); });
}
