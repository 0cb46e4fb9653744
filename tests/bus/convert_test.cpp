// Messages ↔ library types: exact round trips, field-named rejections, no
// allocation once sized.
#include "stance/bus/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <utility>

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
  EXPECT_EQ(m->n_contacts(), 4u);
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
  m->n_contacts(msg::MAX_CONTACTS + 1);
  e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e).rfind("n_contacts:", 0), 0u) << e;
  m->n_contacts(4);
  m->h(0.0);
  EXPECT_FALSE(Ok(FromMessage(*m, q)));
  EXPECT_FALSE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 17, 12), {}, *m)));
}

TEST(ConvertContactProblem, RejectsAFiniteEntryBeyondAnyRobotsMagnitudeByName) {
  // A rogue's f = 1e300 is finite; Phase I solved it into a command at every
  // joint's effort limit.
  std::mt19937 rng(13);
  auto m = std::make_unique<msg::ContactProblem>();
  ASSERT_TRUE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 4, 12), {}, *m)));
  contact::ContactProblem q;
  m->f()[2] = 1e300;
  ConvertError e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e), "f: entry not finite or beyond 1e10");
  m->f()[2] = -1e10;  // the bound itself is taken
  EXPECT_TRUE(Ok(FromMessage(*m, q))) << FromMessage(*m, q);
  m->N()[0] = 2e10;
  e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e).rfind("N/S/T:", 0), 0u) << e;
}

TEST(ConvertContactProblem, RejectsAnAsymmetricMassMatrixAndANegativeFriction) {
  // Well-formed bytes, impossible physics (a hostile or broken writer).
  std::mt19937 rng(11);
  auto m = std::make_unique<msg::ContactProblem>();
  ASSERT_TRUE(Ok(ToMessage(stance::testing::RandomContactProblem(rng, 4, 12), {}, *m)));
  contact::ContactProblem q;
  ASSERT_TRUE(Ok(FromMessage(*m, q)));
  const std::size_t nv = m->nv();
  m->M()[1] += 1e-3 * (1.0 + std::abs(m->M()[1]));  // M(0, 1) no longer M(1, 0)
  ConvertError e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e), "M: not symmetric");
  m->M()[1] = m->M()[nv];  // symmetric again
  ASSERT_TRUE(Ok(FromMessage(*m, q)));
  m->mu()[2] = -0.1;
  e = FromMessage(*m, q);
  ASSERT_FALSE(Ok(e));
  EXPECT_EQ(std::string(e).rfind("mu:", 0), 0u) << e;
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

TEST(ConvertRobotState, RoundTripAndRefusalsOfAnotherJointCountOrAnEntryNoRobotHas) {
  RobotState s;
  s.time = 1.25;
  s.p_WB = Vector3(0.1, 0.2, 0.3);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3::UnitZ()));
  s.q = VectorX::LinSpaced(12, -1.0, 1.0);
  s.v = VectorX::LinSpaced(18, -2.0, 2.0);
  msg::RobotState m;
  ASSERT_TRUE(Ok(ToMessage(s, m)));
  m.header().sim_time(1.25);
  RobotState r;
  ASSERT_TRUE(Ok(FromMessage(m, 12, r)));
  EXPECT_EQ(r.time, 1.25);
  EXPECT_EQ(r.p_WB, s.p_WB);
  EXPECT_EQ(r.q_WB.coeffs(), s.q_WB.coeffs());
  EXPECT_EQ(r.q, s.q);
  EXPECT_EQ(r.v, s.v);
  EXPECT_FALSE(Ok(FromMessage(m, 11, r)));
  m.q()[3] = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(FromMessage(m, 12, r), "state: entry not finite or beyond 1e10");
  m.q()[3] = 0.0;
  m.p_WB()[2] = 1e300;  // finite: a rogue's base height put every foot out of contact
  EXPECT_STREQ(FromMessage(m, 12, r), "state: entry not finite or beyond 1e10");
  m.p_WB()[2] = 0.3;
  EXPECT_TRUE(Ok(FromMessage(m, 12, r)));
}

TEST(ConvertRobotState, JointsAloneForActuationLeaveTheLastUsableOnAFailure) {
  auto m = std::make_unique<msg::RobotState>();
  m->nq(3);
  for (std::size_t j = 0; j < 3; ++j) {
    m->q()[j] = 0.25 * static_cast<double>(j + 1);
    m->v()[6 + j] = -1.0 * static_cast<double>(j + 1);
  }
  m->v()[0] = std::numeric_limits<double>::quiet_NaN();  // the base's: not looked at
  double q[3] = {}, qd[3] = {};
  ASSERT_TRUE(Ok(JointsFromMessage(*m, 3, q, qd)));
  EXPECT_EQ(q[2], 0.75);
  EXPECT_EQ(qd[1], -2.0);
  EXPECT_STREQ(JointsFromMessage(*m, 4, q, qd), "robot_state: nq is not the robot's");
  m->q()[0] = 9.0;
  m->v()[8] = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(JointsFromMessage(*m, 3, q, qd), "robot_state: q or v not finite or beyond 1e10");
  EXPECT_EQ(q[0], 0.25) << "left as it was";
  EXPECT_EQ(qd[2], -3.0);
  m->v()[8] = -2e10;  // finite, but no robot's
  EXPECT_STREQ(JointsFromMessage(*m, 3, q, qd), "robot_state: q or v not finite or beyond 1e10");
  EXPECT_EQ(q[0], 0.25);
}

TEST(ConvertSolution, TorquesAloneAreCopiedAndANonFiniteOneIsTold) {
  auto m = std::make_unique<msg::ContactSolution>();
  for (std::size_t j = 0; j < 4; ++j) m->x()[j] = static_cast<double>(j);
  m->x()[5] = std::numeric_limits<double>::quiet_NaN();  // beyond nq: not looked at
  double x[4] = {};
  EXPECT_TRUE(CopyTorques(*m, 4, x));
  EXPECT_EQ(x[3], 3.0);
  m->x()[1] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(CopyTorques(*m, 4, x));
  EXPECT_EQ(x[1], std::numeric_limits<double>::infinity()) << "copied all the same";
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
  EXPECT_EQ(m.n_contacts(), 4u);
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
  EXPECT_EQ(m.n_contacts(), 0u);
}

MotionCommand SomeCommand() {
  MotionCommand c;
  c.gait = Gait::kCrawl;
  c.forward_speed = 0.125;
  c.lateral_speed = -0.0625;
  c.yaw_rate = 0.3;
  c.base_height = 0.31;
  c.roll = 0.02;
  c.pitch = -0.04;
  return c;
}

TEST(ConvertMotionCommand, RoundTripIsExactForEveryGait) {
  for (const auto& [name, gait] : GaitNames()) {
    MotionCommand c = SomeCommand();
    c.gait = gait;
    msg::MotionCommand m;
    ToMessage(c, m);
    EXPECT_EQ(m.gait(), static_cast<std::uint32_t>(gait)) << name;
    MotionCommand back;
    ASSERT_TRUE(Ok(FromMessage(m, back))) << name;
    EXPECT_EQ(back.gait, c.gait) << name;
    EXPECT_EQ(back.forward_speed, c.forward_speed);
    EXPECT_EQ(back.lateral_speed, c.lateral_speed);
    EXPECT_EQ(back.yaw_rate, c.yaw_rate);
    EXPECT_EQ(back.base_height, c.base_height);
    EXPECT_EQ(back.roll, c.roll);
    EXPECT_EQ(back.pitch, c.pitch);
  }
}

TEST(ConvertMotionCommand, EachBadFieldIsRejectedByNameAndLeavesTheCommandAsItWas) {
  using Setter = void (msg::MotionCommand::*)(double);
  const std::pair<const char*, Setter> fields[] = {
      {"forward_speed", &msg::MotionCommand::forward_speed},
      {"lateral_speed", &msg::MotionCommand::lateral_speed},
      {"yaw_rate", &msg::MotionCommand::yaw_rate},
      {"base_height", &msg::MotionCommand::base_height},
      {"roll", &msg::MotionCommand::roll},
      {"pitch", &msg::MotionCommand::pitch}};
  const double bad_values[] = {std::nan(""), INFINITY, -INFINITY};
  for (const auto& [name, set] : fields) {
    for (const double bad : bad_values) {
      msg::MotionCommand m;
      ToMessage(SomeCommand(), m);
      (m.*set)(bad);
      MotionCommand out;  // stand, zeros
      const ConvertError e = FromMessage(m, out);
      ASSERT_FALSE(Ok(e)) << name << " = " << bad;
      EXPECT_EQ(std::string(e).rfind(std::string(name) + ":", 0), 0u) << e;
      EXPECT_EQ(out.gait, Gait::kStand);
      EXPECT_EQ(out.forward_speed, 0.0);
    }
  }
  for (const std::uint32_t gait : {3u, 99u, 0xffffffffu}) {
    msg::MotionCommand m;
    ToMessage(SomeCommand(), m);
    m.gait(gait);
    MotionCommand out;
    const ConvertError e = FromMessage(m, out);
    ASSERT_FALSE(Ok(e)) << gait;
    EXPECT_EQ(std::string(e).rfind("gait:", 0), 0u) << e;
    EXPECT_EQ(out.forward_speed, 0.0);
  }
}

TEST(ConvertMotionCommand, NoAllocation) {
  msg::MotionCommand m;
  MotionCommand out;
  ToMessage(SomeCommand(), m);
  ASSERT_TRUE(Ok(FromMessage(m, out)));  // GaitNames() built before counting
  CountAllocations count;
  for (int k = 0; k < 10; ++k) {
    ToMessage(SomeCommand(), m);
    FromMessage(m, out);
    m.gait(7);
    FromMessage(m, out);
  }
  EXPECT_EQ(count.count(), 0u);
}

}  // namespace
}  // namespace stance::bus
