// stance-solve: solve one LCP or one contact problem from a file and print
// the result as one JSON object on stdout.
//
//   stance-solve lcp FILE [--repeat N]       plain-text LCP (lcp_text.hpp)
//   stance-solve contact FILE [--repeat N]   contact problem (docs/contact-json.md)
//
// Exit codes: 0 solved; 1 the solver reports no solution (or, for contact,
// Phase I failed or Phase II fell back to Phase I); 2 bad input, with a
// message on stderr naming the file and the line or field.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "stance/core/cli_checks.hpp"
#include "stance/contact/contact_json.hpp"
#include "stance/lcp/lcp_text.hpp"

namespace {

using nlohmann::json;
using namespace stance;

constexpr int kSolved = 0, kNoSolution = 1, kBadInput = 2;

/// min/median/max of repeated timings [s].
json Timing(std::vector<double> seconds) {
  std::sort(seconds.begin(), seconds.end());
  return {{"repeat", seconds.size()},
          {"min_s", seconds.front()},
          {"median_s", seconds[seconds.size() / 2]},
          {"max_s", seconds.back()}};
}

int SolveLcpFile(const std::string& path, int repeat, int max_pivots) {
  const lcp::LcpProblem problem = lcp::ReadLcpFile(path);
  const Index n = problem.q.size();
  lcp::LcpWorkspace workspace(n);
  VectorX z(n);
  lcp::LcpResult result;
  lcp::LemkeParameters params;
  params.max_pivots = max_pivots;
  std::vector<double> seconds;
  for (int k = 0; k < repeat; ++k) {  // cold every time: the same work per repeat
    result = lcp::LemkeSolver::Solve(problem.M, problem.q, params, workspace, z);
    seconds.push_back(result.seconds);
  }
  json out = {{"status", lcp::ToString(result.status)},
              {"verified", result.verified},
              {"n", n},
              {"z", std::vector<double>(z.data(), z.data() + n)},
              {"pivots", result.pivots},
              {"residual", lcp::IsSolved(result.status) ? lcp::LcpResidual(problem.M, problem.q, z) : INFINITY},
              {"seconds", Timing(seconds)["median_s"]}};
  if (repeat > 1) out["timing"] = Timing(seconds);
  std::cout << out.dump() << std::endl;
  if (result.status == lcp::LcpStatus::kBadInput) return kBadInput;
  return lcp::IsSolved(result.status) ? kSolved : kNoSolution;
}

int SolveContactFile(const std::string& path, int repeat, contact::Phase1LcpForm form,
                     contact::Phase1Objective objective, contact::Phase2Method method) {
  const contact::ContactProblem problem = contact::ReadContactProblemFile(path);
  contact::Phase1Workspace ws1(problem.nv(), problem.contacts());
  contact::Phase2Workspace ws2(problem.nv(), problem.contacts());
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  contact::Phase1Parameters p1;
  p1.warm_start = false;
  p1.lcp_form = form;
  p1.objective = objective;
  contact::Phase2Parameters p2;
  p2.warm_start = false;
  p2.method = method;
  std::vector<double> t1, t2;
  for (int k = 0; k < repeat; ++k) {
    contact::Phase1Solver::Solve(problem, p1, ws1, r1);
    contact::Phase2Solver::Solve(problem, r1, p2, ws2, r2);
    t1.push_back(r1.seconds);
    t2.push_back(r2.seconds);
  }
  json out = {{"source", path},
              {"nv", problem.nv()},
              {"contacts", problem.contacts()},
              {"phase1_lcp_form", contact::ToString(form)},
              {"phase1_objective", contact::ToString(objective)},
              {"phase1", contact::ToJson(r1)}};
  const bool phase1_ok = r1.status == contact::PhaseStatus::kSolved;
  if (phase1_ok) out["phase2"] = contact::ToJson(r2);
  if (repeat > 1) out["timing"] = {{"phase1", Timing(t1)}, {"phase2", Timing(t2)}};
  std::cout << out.dump() << std::endl;
  if (r1.status == contact::PhaseStatus::kBadInput) return kBadInput;
  return phase1_ok && r2.status == contact::PhaseStatus::kSolved ? kSolved : kNoSolution;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stance-solve: solve an LCP (Lemke) or a contact problem (Phase I + Phase II) from a file"};
  app.require_subcommand(1);
  std::string path;
  int repeat = 1;
  int max_pivots = 0;
  auto* lcp_cmd = app.add_subcommand("lcp", "solve w = Mz + q, z >= 0, w >= 0, z'w = 0 from a plain-text file");
  lcp_cmd->add_option("FILE", path, "LCP file: '#' comments, n, n rows of M, one line q")->required();
  lcp_cmd->add_option("--repeat", repeat, "solve N times and report min/median/max seconds")->check(stance::cli::Positive());
  lcp_cmd->add_option("--max-pivots", max_pivots, "pivot cap (default 20 n + 100)")->check(stance::cli::Positive());
  auto* contact_cmd = app.add_subcommand("contact", "solve Phase I and Phase II for a contact problem in JSON");
  contact_cmd->add_option("FILE", path, "contact problem file (docs/contact-json.md)")->required();
  contact_cmd->add_option("--repeat", repeat, "solve N times and report min/median/max seconds")->check(stance::cli::Positive());
  contact::Phase1LcpForm form = contact::Phase1LcpForm::kFactored;
  contact_cmd->add_option("--lcp-form", form,
                          "Phase I's LCP: factored (pyramid generators, rank <= 14) or dense (the "
                          "design note's 7n + 1 rows); the same optimum either way")
      ->transform(CLI::CheckedTransformer(contact::Phase1LcpFormNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase1LcpForm::kFactored));
  contact::Phase1Objective objective = contact::Phase1Objective::kTracking;
  contact_cmd->add_option("--objective", objective,
                          "Phase I's objective: tracking (realize the file's base_velocity_des; "
                          "without it the same as paper) or paper (the kinetic energy after the step)")
      ->transform(CLI::CheckedTransformer(contact::Phase1ObjectiveNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase1Objective::kTracking));
  contact::Phase2Method method = contact::Phase2Method::kNewton;
  contact_cmd->add_option("--phase2-method", method,
                          "Phase II's solver: newton (dual of the generator form) or lemke (the "
                          "design note's LCP); the same least torques up to the tie-break")
      ->transform(CLI::CheckedTransformer(contact::Phase2MethodNames(), CLI::ignore_case))
      ->default_str(contact::ToString(contact::Phase2Method::kNewton));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  try {
    return lcp_cmd->parsed() ? SolveLcpFile(path, repeat, max_pivots) : SolveContactFile(path, repeat, form, objective, method);
  } catch (const lcp::LcpParseError& e) {
    std::cerr << "stance-solve: " << e.what() << std::endl;
  } catch (const contact::ContactJsonError& e) {
    std::cerr << "stance-solve: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    // The last resort: a failure no reader anticipated is still named, not an abort.
    std::cerr << "stance-solve: " << path << ": internal error: " << e.what() << std::endl;
    return 1;
  }
  return kBadInput;
}
