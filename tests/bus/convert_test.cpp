// Messages ↔ library types: exact round trips, field-named rejections, no
// allocation once sized.
#include "stance/bus/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "contact_fixtures.hpp"
#include "stance/core/allocation_counter.hpp"

namespace stance::bus {
namespace {

TEST(ConvertContactProblem, RoundTripIsExact) {
  std::mt19937 rng(7);
  const contact::ContactProblem p = stance::testing::RandomContactProblem(rng, 4, 12);
  auto m = std::make_unique<msg::ContactProblem>();
  ASSERT_TRUE(Ok(ToMessage(p, {0, 1, 2, 3}, *m)));
  EXPECT_EQ(m->nv(), 18u);
  EXPECT_EQ(m->n(), 4u);
  EXPECT_EQ(m->foot()[2], 2u);
  contact::ContactProblem q;
  ASSERT_TRUE(Ok(FromMessage(*m, q)));
  EXPECT_EQ(q.h, p.h);
  EXPECT_EQ(q.M, p.M);
  EXPECT_EQ(q.f, p.f);
  EXPECT_EQ(q.v, p.v);
  EXPECT_EQ(q.qdd_des, p.qdd_des);
  EXPECT_EQ(q.N, p.N);
  EXPECT_EQ(q.S, p.S);
  EXPECT_EQ(q.T, p.T);
  EXPECT_EQ(q.mu, p.mu);
  EXPECT_EQ(q.effort_limit, p.effort_limit);
}

TEST(ConvertContactProblem, FewerContactsLeaveNoStaleDirections) {
  std::mt19937 rng(8);
  auto m = std::make_unique<msg::ContactProblem>();
  ASSERT_TRUE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 6, 12), {}, *m)));
  ASSERT_TRUE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 2, 12), {}, *m)));
  for (std::size_t k = 2 * 18; k < msg::MAX_DIRECTIONS; ++k) ASSERT_EQ(m->N()[k], 0.0) << k;
}

TEST(ConvertContactProblem, RejectsNonFiniteAndOversizedFieldsByName) {
  std::mt19937 rng(9);
  auto m = std::make_unique<msg::ContactProblem>();
  ASSERT_TRUE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 4, 12), {}, *m)));
  contact::ContactProblem q;
  m->M()[5] = std::nan("");
  ConvertError e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_NE(std::string(e).find("M"), std::string::npos) << e;
  m->M()[5] = 1.0;
  m->n(msg::MAX_CONTACTS + 1);
  e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e).rfind("n:", 0), 0u) << e;
  m->n(4);
  m->h(0.0);
  EXPECT_FALSE(Ok(FromMessage(*m, q)));
  EXPECT_FALSE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 17, 12), {}, *m)));
}

TEST(ConvertContactProblem, NoAllocationOnceSized) {
  std::mt19937 rng(10);
  const contact::ContactProblem p = stance::testing::RandomContactProblem(rng, 4, 12);
  const std::vector<Index> feet{0, 1, 2, 3};
  auto m = std::make_unique<msg::ContactProblem>();
  contact::ContactProblem q;
  ASSERT_TRUE(Ok(ToMessage(p, feet, *m)));
  ASSERT_TRUE(Ok(FromMessage(*m, q)));
  CountAllocations count;
  for (int k = 0; k < 10; ++k) {
    ToMessage(p, feet, *m);
    FromMessage(*m, q);
  }
  EXPECT_EQ(count.count(), 0u);
}

TEST(ConvertRobotState, RoundTripAndJointCountCheck) {
  model::RobotState s;
  s.time = 1.25;
  s.p_WB = Vector3(0.1, 0.2, 0.3);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3::UnitZ()));
  s.q = VectorX::LinSpaced(12, -1.0, 1.0);
  s.v = VectorX::LinSpaced(18, -2.0, 2.0);
  msg::RobotState m;
  ASSERT_TRUE(Ok(ToMessage(s, m)));
  m.header().sim_time(1.25);
  model::RobotState r;
  ASSERT_TRUE(Ok(FromMessage(m, 12, r)));
  EXPECT_EQ(r.time, 1.25);
  EXPECT_EQ(r.p_WB, s.p_WB);
  EXPECT_EQ(r.q_WB.coeffs(), s.q_WB.coeffs());
  EXPECT_EQ(r.q, s.q);
  EXPECT_EQ(r.v, s.v);
  EXPECT_FALSE(Ok(FromMessage(m, 11, r)));
  m.q()[3] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(Ok(FromMessage(m, 12, r)));
}

TEST(ConvertSolution, PhaseOneRoundTripForPhaseTwo) {
  contact::Phase1Result r;
  r.status = contact::PhaseStatus::kSolved;
  r.z = VectorX::LinSpaced(20, 0.0, 1.0);
  r.x = VectorX::LinSpaced(12, -5.0, 5.0);
  r.objective = -3.5;
  r.kappa = 2.0;
  r.lcp.pivots = 7;
  msg::ContactSolution m;
  ToMessage(r, m);
  EXPECT_EQ(m.phase(), 1u);
  EXPECT_EQ(m.n(), 4u);
  EXPECT_EQ(m.nq(), 12u);
  EXPECT_NEAR(m.torque_norm(), r.x.norm(), 1e-12);
  contact::Phase1Result back;
  ASSERT_TRUE(Ok(FromMessage(m, back)));
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.z, r.z);
  EXPECT_EQ(back.x, r.x);
  EXPECT_EQ(back.objective, r.objective);
  EXPECT_EQ(back.lcp.pivots, 7);
  m.phase(2);
  EXPECT_FALSE(Ok(FromMessage(m, back)));
}

TEST(ConvertSolution, ResultLargerThanTheMessageIsReportedAsBadInput) {
  contact::Phase2Result r;
  r.status = contact::PhaseStatus::kSolved;
  r.z = VectorX::Ones(5 * 20);
  r.x = VectorX::Ones(12);
  msg::ContactSolution m;
  ToMessage(r, m);
  EXPECT_EQ(m.status(), static_cast<std::uint32_t>(contact::PhaseStatus::kBadInput));
  EXPECT_EQ(m.n(), 0u);
}

}  // namespace
}  // namespace stance::bus
