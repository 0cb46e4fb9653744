// solve_contact PROBLEM.json: Phase I then Phase II on one contact problem,
// through the installed stance package. Prints the statuses, the total normal
// impulse and the torque norms; exit 0 only when both phases report solved
// and Phase II needs no more torque than Phase I (what it is for).
#include <cstdio>
#include <exception>

#include "stance/contact/contact_json.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: solve_contact PROBLEM.json\n");
    return 2;
  }
  using namespace stance::contact;
  try {
    const ContactProblem problem = ReadContactProblemFile(argv[1]);
    Phase1Workspace ws1(problem.nv(), problem.contacts());
    Phase2Workspace ws2(problem.nv(), problem.contacts());
    Phase1Result r1;
    Phase2Result r2;
    Phase1Solver::Solve(problem, Phase1Parameters{}, ws1, r1);
    Phase2Solver::Solve(problem, r1, Phase2Parameters{}, ws2, r2);
    const stance::Index n = problem.contacts();  // z = [c_N (n); c_S± (2n); c_T± (2n)]
    const bool solved = r1.status == PhaseStatus::kSolved && r2.status == PhaseStatus::kSolved;
    std::printf("contacts %ld, phase1 %s, phase2 %s\n", static_cast<long>(n), ToString(r1.status),
                ToString(r2.status));
    if (!solved) return 1;
    std::printf("total normal impulse %.9g N·s (phase1) %.9g N·s (phase2)\n", r1.z.head(n).sum(),
                r2.z.head(n).sum());
    std::printf("torque norm %.9g N·m (phase1) %.9g N·m (phase2)\n", r2.torque_norm_phase1,
                r2.torque_norm);
    return r2.torque_norm <= r2.torque_norm_phase1 * (1.0 + 1e-9) + 1e-12 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "solve_contact: %s\n", e.what());
    return 2;
  }
}
