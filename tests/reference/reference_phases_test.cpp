// Phase I and Phase II answered by Ipopt and Dantzig (reference_phases.hpp):
// the same optimum as Lemke's Phase I (its objective; z itself is not unique),
// and the same Phase II torques as Phase2Solver (the strictly convex
// objective has one minimizer), on the standing quadruped and random problems.
#include <gtest/gtest.h>

#include <memory>

#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/contact/qp_form.hpp"
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/reference/reference_phases.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::reference {
namespace {

using contact::PhaseStatus;

/// Lemke's Phase I on the QP the references solve (no κ row).
contact::Phase1Result LemkePhase1(const contact::ContactProblem& problem) {
  contact::Phase1Parameters params;
  params.limit_normal_impulse = false;
  contact::Phase1Workspace ws(problem.nv(), problem.contacts());
  contact::Phase1Result r;
  contact::Phase1Solver::Solve(problem, params, ws, r);
  return r;
}

std::vector<contact::ContactProblem> Problems() {
  std::vector<contact::ContactProblem> problems = {synthetic::StandingQuadruped()};
  synthetic::RandomProblemParameters params;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    problems.push_back(synthetic::RandomFeasibleProblem(params, seed));
  }
  return problems;
}

class ReferencePhasesTest : public ::testing::TestWithParam<const char*> {
 protected:
  std::unique_ptr<QpSolver> MakeSolver() const {
    if (std::string(GetParam()) == "ipopt") return std::make_unique<IpoptQpSolver>();
    return std::make_unique<DantzigQpSolver>();
  }
};

TEST_P(ReferencePhasesTest, Phase1ReachesLemkesOptimalValueAndItsTorquesFollowFromZ) {
  const std::unique_ptr<QpSolver> solver = MakeSolver();
  for (const contact::ContactProblem& problem : Problems()) {
    const contact::Phase1Result lemke = LemkePhase1(problem);
    ASSERT_EQ(lemke.status, PhaseStatus::kSolved);
    contact::Phase1Result r;
    SolvePhase1(*solver, problem, contact::Phase1Parameters{}, r);
    ASSERT_EQ(r.status, PhaseStatus::kSolved) << GetParam();
    ASSERT_EQ(r.z.size(), 5 * problem.contacts());
    const contact::DenseQp qp = contact::BuildPhase1Qp(problem);
    const double scale = 1.0 + std::abs(qp.Objective(lemke.z));
    EXPECT_NEAR(qp.Objective(r.z), qp.Objective(lemke.z), 1e-6 * scale) << GetParam();
    VectorX x;
    Vector6 v_b_plus;
    contact::TorquesFromImpulses(problem, r.z, x, v_b_plus);
    EXPECT_LT((x - r.x).norm(), 1e-12 * (1.0 + x.norm()));
    EXPECT_GT(r.seconds, 0.0);
  }
}

TEST_P(ReferencePhasesTest, Phase2GivesPhase2SolversTorquesWhateverPhase1Chose) {
  const std::unique_ptr<QpSolver> solver = MakeSolver();
  for (const contact::ContactProblem& problem : Problems()) {
    const contact::Phase1Result r1 = LemkePhase1(problem);
    ASSERT_EQ(r1.status, PhaseStatus::kSolved);
    contact::Phase2Workspace ws(problem.nv(), problem.contacts());
    contact::Phase2Result ours, theirs;
    contact::Phase2Solver::Solve(problem, r1, contact::Phase2Parameters{}, ws, ours);
    ASSERT_EQ(ours.status, PhaseStatus::kSolved);
    SolvePhase2(*solver, problem, r1, contact::Phase2Parameters{}, theirs);
    ASSERT_EQ(theirs.status, PhaseStatus::kSolved) << GetParam();
    EXPECT_EQ(theirs.nullspace_dim, ours.nullspace_dim);
    // The two forms differ only by their O(ε) tie-break terms.
    EXPECT_LT((theirs.x - ours.x).norm(), 1e-3 * (1.0 + ours.x.norm())) << GetParam();
    EXPECT_LE(theirs.torque_norm, theirs.torque_norm_phase1 * (1.0 + 1e-6));
    // z keeps R_b z (the base wrench Phase I chose) and satisfies the cone.
    const contact::DenseQp qp1 = contact::BuildPhase1Qp(problem);
    EXPECT_NEAR(qp1.Objective(theirs.z), qp1.Objective(r1.z),
                1e-6 * (1.0 + std::abs(qp1.Objective(r1.z))));
    EXPECT_GE(theirs.z.minCoeff(), -1e-9);
  }
}

TEST_P(ReferencePhasesTest, Phase2OfAnUnsolvedPhase1IsBadInputWithPhase1sAnswer) {
  const std::unique_ptr<QpSolver> solver = MakeSolver();
  const contact::ContactProblem problem = synthetic::StandingQuadruped();
  contact::Phase1Result r1 = LemkePhase1(problem);
  r1.status = PhaseStatus::kSolverFailure;
  contact::Phase2Result r2;
  SolvePhase2(*solver, problem, r1, contact::Phase2Parameters{}, r2);
  EXPECT_EQ(r2.status, PhaseStatus::kBadInput);
  EXPECT_EQ(r2.x, r1.x);
}

TEST_P(ReferencePhasesTest, MalformedProblemIsBadInputNotAThrow) {
  const std::unique_ptr<QpSolver> solver = MakeSolver();
  contact::ContactProblem problem = synthetic::StandingQuadruped();
  problem.mu.resize(1);  // sizes disagree
  contact::Phase1Result r;
  EXPECT_NO_THROW(SolvePhase1(*solver, problem, contact::Phase1Parameters{}, r));
  EXPECT_EQ(r.status, PhaseStatus::kBadInput);
}

INSTANTIATE_TEST_SUITE_P(Solvers, ReferencePhasesTest, ::testing::Values("ipopt", "dantzig"));

}  // namespace
}  // namespace stance::reference
