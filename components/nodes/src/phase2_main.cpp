// stance-phase2: the Phase II stage. ContactProblem + Phase I's
// ContactSolution of the same tick in, the smoothed ContactSolution out; the
// pairing and the solve are stance::nodes::Phase2Node's (phase2_node.hpp).
// This file reads the flags.
#include "stance/core/cli_checks.hpp"
#include "stance/bus/node.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/nodes/phase2_node.hpp"

namespace {

using namespace stance;

int Run(const bus::NodeOptions& opt, const contact::Phase2Parameters& params,
        bus::Signals& signals) {
  bus::Bus dds(bus::ParticipantOptions(opt, "phase2"));
  nodes::Phase2Node node(dds, opt, params);
  bus::Log(bus::LogLevel::kInfo, "ready on domain %d (%s), strength %d, method %s", opt.bus.domain,
           opt.bus.transport.c_str(), opt.strength, contact::ToString(params.method));
  return bus::ServeStage(signals, dds, node.report(), node.out());
}

}  // namespace

int main(int argc, char** argv) {
  bus::Signals signals;
  CLI::App app{
      "stance-phase2: Phase II of the contact solve (least-torque impulses in the nullspace of\n"
      "Phase I's objective). Subscribes stance/contact_problem and stance/phase1_solution,\n"
      "publishes stance/phase2_solution."};
  bus::NodeOptions opt;
  bus::AddStageOptions(app, opt, "phase2");
  contact::Phase2Parameters params;
  app.add_option("--method", params.method,
                 "newton (semismooth Newton on the generator form's dual, O(n) per iteration) or "
                 "lemke (Lemke on the design note's 6n-row LCP); the same least torques up to the "
                 "tie-break")
      ->transform(CLI::CheckedTransformer(contact::Phase2MethodNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase2Method::kNewton));
  app.add_option("--regularization", params.regularization,
                 "Tie-break weight relative to ||Y||_F^2 (newton) or ||R_q/h||_F^2 (lemke)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_flag("!--no-warm-start", params.warm_start, "Solve every tick from scratch");
  return bus::RunNode(app, argc, argv, opt, "phase2", [&] { return Run(opt, params, signals); });
}
