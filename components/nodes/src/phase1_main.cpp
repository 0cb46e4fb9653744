// stance-phase1: the Phase I stage. ContactProblem in, ContactSolution out;
// the solve is stance::nodes::Phase1Node's (phase1_node.hpp). This file
// reads the flags.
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
#include "stance/bus/node.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/nodes/phase1_node.hpp"
#if STANCE_WITH_REFERENCE  // CMake option STANCE_WITH_REFERENCE: --solver ipopt|dantzig
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/reference/reference_phases.hpp"
#endif

namespace {

using namespace stance;

int Run(const bus::NodeOptions& opt, const contact::Phase1Parameters& params,
        const std::string& solver, bus::Signals& signals) {
  bus::Bus dds(bus::ParticipantOptions(opt, "phase1"));
  nodes::Phase1Node::Solver reference;  // empty: Lemke
#if STANCE_WITH_REFERENCE
  std::shared_ptr<reference::QpSolver> qp;
  if (solver == "ipopt") qp = std::make_shared<reference::IpoptQpSolver>();
  if (solver == "dantzig") qp = std::make_shared<reference::DantzigQpSolver>();
  if (qp) {
    reference = [qp](const contact::ContactProblem& problem, const contact::Phase1Parameters& p,
                     contact::Phase1Result& result) {
      reference::SolvePhase1(*qp, problem, p, result);
    };
  }
#endif
  nodes::Phase1Node node(dds, opt, params, reference);
  bus::Log(bus::LogLevel::kInfo,
           "ready on domain %d (%s), strength %d, solver %s (%s LCP, %s objective)", opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength, solver.c_str(),
           contact::ToString(params.lcp_form), contact::ToString(params.objective));
  return bus::ServeStage(signals, dds, node.report(), node.out());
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
