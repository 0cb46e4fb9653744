// Solver stress (issue 19, item 6): seeded random, degenerate and badly
// scaled contact problems through Phase I and Phase II. No crash, no hang
// (the pivot and iteration caps bound every solve), and no answer reported
// solved that fails an independent check: z ≥ 0, the friction and
// no-penetration rows of the explicit QP, finite torques; Phase II keeps
// Phase I's base wrench and needs no more torque. Failures are allowed (and
// counted): they are reported, never passed off as solutions.
// STANCE_STRESS_PROBLEMS=N sets the count (default 20000; the 10⁵ by hand).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/contact/qp_form.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::contact {
namespace {

enum Variant { kPlain, kOnePoint, kFrictionless, kHeavy, kLight, kDuplicatedNormals, kVariants };
const char* kVariantNames[kVariants] = {"plain", "one_point", "frictionless", "heavy", "light",
                                        "duplicated_normals"};

ContactProblem Make(std::uint64_t seed, Variant variant) {
  synthetic::RandomProblemParameters params;
  params.contacts = 1 + static_cast<Index>(seed % 12);
  params.nq = 3 * (1 + static_cast<Index>((seed / 12) % 4));
  if (variant == kHeavy) params.mass = 1e4;
  if (variant == kLight) params.mass = 1e-3;
  ContactProblem p = synthetic::RandomFeasibleProblem(params, seed);
  const Index n = p.contacts();
  for (Index i = 1; i < n; ++i) {
    const bool copy = variant == kOnePoint || (variant == kDuplicatedNormals && i % 2 == 1);
    if (!copy) continue;
    const Index from = variant == kOnePoint ? 0 : i - 1;
    p.N.col(i) = p.N.col(from);
    p.S.col(i) = p.S.col(from);
    p.T.col(i) = p.T.col(from);
  }
  if (variant == kFrictionless) p.mu.setZero();
  return p;
}

double Scale(const VectorX& v) { return 1.0 + (v.size() > 0 ? v.cwiseAbs().maxCoeff() : 0.0); }

TEST(SolverStress, RandomDegenerateAndBadlyScaledProblemsAreSolvedOrReportedNeverWrong) {
  const char* env = std::getenv("STANCE_STRESS_PROBLEMS");
  const long problems = env != nullptr ? std::atol(env) : 20000;
  Phase1Workspace ws1(60, 12);
  Phase2Workspace ws2(60, 12);
  Phase1Result r1;
  Phase2Result r2;
  long solved1[kVariants] = {}, failed1[kVariants] = {}, solved2[kVariants] = {},
       fallback2[kVariants] = {};
  double worst_us = 0.0, worst_ratio = 0.0;
  long worst_seed = -1;
  for (long k = 0; k < problems; ++k) {
    const std::uint64_t seed = static_cast<std::uint64_t>(k);
    const Variant variant = static_cast<Variant>(k % kVariants);
    const ContactProblem p = Make(seed, variant);
    ws1.ResetWarmStart();
    ws2.ResetWarmStart();
    const auto start = std::chrono::steady_clock::now();
    Phase1Solver::Solve(p, Phase1Parameters{}, ws1, r1);
    if (r1.status == PhaseStatus::kSolved) Phase2Solver::Solve(p, r1, Phase2Parameters{}, ws2, r2);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (us > worst_us) worst_us = us, worst_seed = k;
    if (r1.status != PhaseStatus::kSolved) {
      ++failed1[variant];
      continue;
    }
    ++solved1[variant];
    // Phase I's answer on the explicit QP (with the κ row it was solved with).
    const DenseQp qp = BuildPhase1Qp(p, r1.kappa);
    const double tol = 1e-6 * (Scale(r1.z) + Scale(p.v));
    ASSERT_LE(qp.MaxViolation(r1.z), tol) << kVariantNames[variant] << " seed " << k;
    ASSERT_TRUE(r1.x.allFinite()) << kVariantNames[variant] << " seed " << k;
    if (r2.status == PhaseStatus::kSolved) {
      ++solved2[variant];
      ASSERT_GE(r2.z.minCoeff(), -tol) << kVariantNames[variant] << " seed " << k;
      ASSERT_TRUE(r2.x.allFinite()) << kVariantNames[variant] << " seed " << k;
      // No more torque than Phase I's, up to the tie-break term ε‖β‖² that
      // Phase II's objective adds (1.5e-4 relative seen with duplicated normals).
      const double ratio = r2.torque_norm / std::max(r2.torque_norm_phase1, 1e-12);
      if (ratio > worst_ratio) worst_ratio = ratio;
      ASSERT_LE(r2.torque_norm, r2.torque_norm_phase1 * (1.0 + 1e-3) + 1e-9)
          << kVariantNames[variant] << " seed " << k;
      // Same base wrench: the same Phase I objective.
      ASSERT_NEAR(qp.Objective(r2.z), qp.Objective(r1.z), 1e-6 * (1.0 + std::abs(qp.Objective(r1.z))))
          << kVariantNames[variant] << " seed " << k;
    } else {
      ++fallback2[variant];
      ASSERT_EQ(r2.status, PhaseStatus::kFallback) << kVariantNames[variant] << " seed " << k;
      ASSERT_EQ(r2.x, r1.x);  // a fallback carries Phase I's torques
    }
  }
  std::printf("%ld problems; worst Phase I + II time %.0f us (problem %ld); largest Phase II / "
              "Phase I torque norm %.6f\n", problems, worst_us, worst_seed, worst_ratio);
  for (int v = 0; v < kVariants; ++v) {
    std::printf("  %-18s Phase I solved %6ld, failed %4ld; Phase II solved %6ld, fell back %4ld\n",
                kVariantNames[v], solved1[v], failed1[v], solved2[v], fallback2[v]);
  }
}

}  // namespace
}  // namespace stance::contact
