// Tests of the motion layer's GaitPlanner (gait.hpp) on an ideal robot: the
// base follows its reference exactly, stance feet stay put, swing feet follow
// theirs and touch when they reach the ground. What is asserted: the contact
// schedules (trot pairs, crawl's three feet and its support triangle), the
// swing trajectory's continuity and end points, Raibert footholds, early and
// late touchdown, the speed ramp, the lead limit, stopping, bad parameters and
// allocation.
#include "stance/estimator/gait.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stance/core/allocation_counter.hpp"

namespace stance::estimator {
namespace {

constexpr double kH = 0.001;
constexpr double kTouch = 0.02;   // sphere-centre height at touch [m]
constexpr double kHeight = 0.34;  // base origin height [m]

/// Feet at (±0.22, ±0.17) under the base, listed LF, RF, LH, RH.
std::vector<Vector3> NominalFeet() {
  return {Vector3(0.22, 0.17, kTouch - kHeight), Vector3(0.22, -0.17, kTouch - kHeight),
          Vector3(-0.22, 0.17, kTouch - kHeight), Vector3(-0.22, -0.17, kTouch - kHeight)};
}

struct IdealRobot {
  explicit IdealRobot(const GaitParameters& params = {})
      : planner(params, NominalFeet(), std::vector<double>(4, kTouch), kHeight, 0.0),
        base(0.0, 0.0, kHeight) {
    for (const Vector3& f : NominalFeet()) feet.push_back({true, base + f});
  }
  /// One tick at t; `touch` decides whether a swinging foot at p touches.
  void Step(double t, bool ideal_base = true) {
    const Vector3 previous = sample.p_WB;
    planner.Update(t, base, Eigen::Quaterniond::Identity(), velocity, feet, sample);
    if (ideal_base) {
      velocity = t > 0.0 ? Vector3((sample.p_WB - previous) / kH) : Vector3::Zero();
      base = sample.p_WB;
    }
    for (std::size_t k = 0; k < 4; ++k) {
      const FootReference& ref = sample.feet[k];
      if (ref.phase == FootPhase::kSwing) {
        feet[k].p_WC = ref.p_WC;
        // The estimator's detection: within its 2 mm activation gap.
        // The estimator's detection: within its 2 mm activation gap, not
        // approaching faster than 5 cm/s.
        feet[k].touching = ref.p_WC.z() <= kTouch + ground_offset + 0.002 && ref.v_WC.z() >= -0.05;
      } else {
        feet[k].touching = true;
      }
    }
  }
  int Swinging(std::vector<bool>* which = nullptr) const {
    int count = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const bool s = sample.feet[k].phase == FootPhase::kSwing;
      count += s ? 1 : 0;
      if (which) (*which)[k] = s;
    }
    return count;
  }
  GaitPlanner planner;
  std::vector<FootFeedback> feet;
  MotionSample sample;
  Vector3 base;
  Vector3 velocity = Vector3::Zero();
  double ground_offset = 0.0;  // the real ground relative to the planned one [m]
};

MotionCommand Walk(Gait gait, double speed, double yaw_rate = 0.0) {
  MotionCommand c;
  c.gait = gait;
  c.forward_speed = speed;
  c.yaw_rate = yaw_rate;
  return c;
}

/// Signed distance of p from the line a → b, positive on the left.
double LeftOf(const Vector2& a, const Vector2& b, const Vector2& p) {
  const Vector2 d = (b - a).normalized();
  const Vector2 r = p - a;
  return d.x() * r.y() - d.y() * r.x();
}

TEST(GaitPlanner, TrotSwingsDiagonalPairsHalfAPeriodApart) {
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.3));
  std::vector<long> swings(4, 0);
  std::vector<bool> was(4, false), now(4, false);
  for (int k = 0; k <= 4000; ++k) {
    robot.Step(k * kH);
    const int n = robot.Swinging(&now);
    ASSERT_TRUE(n == 0 || n == 2) << "t = " << k * kH;
    if (n == 2) {
      EXPECT_TRUE((now[0] && now[3]) || (now[1] && now[2])) << "a diagonal pair at t = " << k * kH;
    }
    for (std::size_t f = 0; f < 4; ++f) {
      if (now[f] && !was[f]) ++swings[f];
      was[f] = now[f];
    }
  }
  // 4 s at T = 0.4 s: ten swings per leg (the first may be cut short).
  for (std::size_t f = 0; f < 4; ++f) EXPECT_NEAR(swings[f], 10, 1) << "leg " << f;
  EXPECT_EQ(robot.planner.late_touchdowns(), 0);
}

TEST(GaitPlanner, CrawlKeepsThreeFeetDownAndTheBaseInsideTheirTriangle) {
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kCrawl, 0.1));
  double worst_margin = 1e9;
  int swinging_ticks = 0;
  std::vector<bool> now(4, false);
  for (int k = 0; k <= 8000; ++k) {
    robot.Step(k * kH);
    const int n = robot.Swinging(&now);
    ASSERT_LE(n, 1) << "t = " << k * kH;
    if (n == 0) continue;
    ++swinging_ticks;
    std::vector<Vector2> stance;
    for (std::size_t f = 0; f < 4; ++f) {
      if (!now[f]) stance.push_back(robot.feet[f].p_WC.head<2>());
    }
    // Distance of the base (= centre of mass here) inside the triangle.
    const Vector2 p = robot.base.head<2>();
    const double orientation = LeftOf(stance[0], stance[1], stance[2]) > 0 ? 1.0 : -1.0;
    double margin = 1e9;
    for (int e = 0; e < 3; ++e) {
      margin = std::min(margin, orientation * LeftOf(stance[e], stance[(e + 1) % 3], p));
    }
    worst_margin = std::min(worst_margin, margin);
  }
  EXPECT_GT(swinging_ticks, 1000);
  EXPECT_GT(worst_margin, 0.02) << "statically stable with 2 cm to spare";
  EXPECT_GT(robot.base.x(), 0.4) << "it walked forward";
}

TEST(GaitPlanner, SwingIsSmoothFromLiftOffToFootholdWithTheStepHeight) {
  GaitParameters params;
  params.step_height = 0.06;
  IdealRobot robot(params);
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.3));
  // Follow leg 0 (LF) through its second swing.
  int swings_seen = 0;
  bool in_swing = false;
  Vector3 lift = Vector3::Zero(), p_prev = Vector3::Zero(), v_prev = Vector3::Zero();
  double apex = 0.0, max_dv = 0.0, max_da = 0.0;
  bool done = false;
  for (int k = 0; k <= 3000 && !done; ++k) {
    const Vector3 foot_before = robot.feet[0].p_WC;
    robot.Step(k * kH);
    const FootReference& ref = robot.sample.feet[0];
    const bool swing = ref.phase == FootPhase::kSwing;
    if (swing && !in_swing) {
      ++swings_seen;
      lift = foot_before;
      if (swings_seen == 2) {
        EXPECT_LT((ref.p_WC - lift).norm(), 1e-4) << "starts at the lift-off point";
        EXPECT_LT(ref.v_WC.norm(), 0.05) << "and at rest";
      }
    } else if (swing && swings_seen == 2) {
      // Finite differences agree with the reference's own derivatives.
      max_dv = std::max(max_dv, ((ref.p_WC - p_prev) / kH - ref.v_WC).norm());
      max_da = std::max(max_da, ((ref.v_WC - v_prev) / kH - ref.a_WC).norm());
      apex = std::max(apex, ref.p_WC.z() - kTouch);
    } else if (!swing && in_swing && swings_seen == 2) {
      EXPECT_LT(v_prev.norm(), 0.06) << "lands at rest (within the detection's speed)";
      EXPECT_NEAR(p_prev.z(), kTouch, 0.0021) << "within the detection gap of the ground";
      done = true;
    }
    in_swing = swing;
    p_prev = ref.p_WC;
    v_prev = ref.v_WC;
  }
  ASSERT_TRUE(done);
  EXPECT_LT(max_dv, 0.03);  // m/s: O(h a)
  EXPECT_LT(max_da, 2.0);   // m/s²: O(h jerk)
  EXPECT_NEAR(apex, 0.06, 0.01);
}

TEST(GaitPlanner, FootholdIsRaibertsAheadOfTheHip) {
  // At a steady 0.3 m/s the foot lands half a stance's travel ahead of its
  // neutral point: v T_stance / 2 = 0.3 · 0.22 / 2 = 33 mm.
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.3));
  bool was_swinging = false;
  std::vector<double> ahead;
  for (int k = 0; k <= 6000; ++k) {
    robot.Step(k * kH);
    const bool swinging = robot.sample.feet[0].phase == FootPhase::kSwing;
    if (was_swinging && !swinging && k * kH > 3.0) {
      ahead.push_back(robot.feet[0].p_WC.x() - (robot.base.x() + 0.22));
    }
    was_swinging = swinging;
  }
  ASSERT_GE(ahead.size(), 5u);
  for (double a : ahead) EXPECT_NEAR(a, 0.5 * 0.3 * 0.55 * 0.4, 0.004);
}

TEST(GaitPlanner, EarlyTouchdownLandsAtOnceAndLateTouchdownKeepsDescending) {
  for (const double offset : {+0.01, -0.01}) {  // ground 1 cm higher, then lower
    IdealRobot robot;
    robot.ground_offset = offset;
    robot.planner.SetCommand(Walk(Gait::kTrot, 0.2));
    for (int k = 0; k <= 3000; ++k) robot.Step(k * kH);
    if (offset > 0) {
      EXPECT_GT(robot.planner.early_touchdowns(), 10);
      EXPECT_EQ(robot.planner.late_touchdowns(), 0);
    } else {
      EXPECT_GT(robot.planner.late_touchdowns(), 10);
      for (std::size_t f = 0; f < 4; ++f) {
        if (robot.sample.feet[f].phase == FootPhase::kSwing) continue;
        EXPECT_LT(robot.feet[f].p_WC.z(), kTouch - 0.007) << "foot " << f << " on the lower ground";
      }
    }
  }
}

TEST(GaitPlanner, SpeedRampsAndTheReferenceWaitsForABaseThatCannotFollow) {
  GaitParameters params;
  IdealRobot robot(params);
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.4));
  robot.Step(0.0);
  robot.Step(0.1);
  EXPECT_NEAR(robot.planner.desired_forward_speed(), params.max_acceleration * 0.1, 1e-9);
  // A base held in place: the reference stays within max_lead of it.
  for (int k = 101; k <= 3000; ++k) robot.Step(k * kH, /*ideal_base=*/false);
  EXPECT_LE((robot.sample.p_WB - robot.base).head<2>().norm(), params.max_lead + 1e-9);
  EXPECT_NEAR(robot.planner.desired_forward_speed(), 0.4, 1e-9);
}

TEST(GaitPlanner, StandCommandLandsTheSwingsAndStartsNoNewOnes) {
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.3));
  int k = 0;
  for (; k <= 1100; ++k) robot.Step(k * kH);
  robot.planner.SetCommand(MotionCommand{});
  const long swings = robot.planner.swings();
  for (; k <= 3000; ++k) robot.Step(k * kH);
  EXPECT_EQ(robot.planner.swings(), swings);
  EXPECT_EQ(robot.Swinging(), 0);
  EXPECT_NEAR(robot.planner.desired_forward_speed(), 0.0, 1e-12);
  EXPECT_EQ(robot.planner.gait(), Gait::kStand);
  // and a new command starts walking again.
  robot.planner.SetCommand(Walk(Gait::kCrawl, 0.1));
  for (; k <= 6000; ++k) robot.Step(k * kH);
  EXPECT_GT(robot.planner.swings(), swings);
  EXPECT_EQ(robot.planner.gait(), Gait::kCrawl);
}

TEST(GaitPlanner, YawRateTurnsTheHeading) {
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.2, 0.5));
  for (int k = 0; k <= 5000; ++k) robot.Step(k * kH);
  // Ramped at 1 rad/s² to 0.5 rad/s (0.125 rad lost in the ramp).
  EXPECT_NEAR(robot.planner.desired_yaw(), 0.5 * 5.0 - 0.125, 1e-3);
  const Vector3 x = robot.sample.q_WB.toRotationMatrix().col(0);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), std::remainder(0.5 * 5.0 - 0.125, 2 * M_PI), 1e-3);
  EXPECT_NEAR(robot.sample.w_WB.z(), 0.5, 1e-9);
}

TEST(GaitPlanner, CommandsAreClampedToTheLimits) {
  IdealRobot robot;
  MotionCommand c = Walk(Gait::kTrot, 5.0, -9.0);
  c.lateral_speed = std::nan("");
  robot.planner.SetCommand(c);
  EXPECT_DOUBLE_EQ(robot.planner.command().forward_speed, GaitParameters{}.max_speed);
  EXPECT_DOUBLE_EQ(robot.planner.command().lateral_speed, 0.0);
  EXPECT_DOUBLE_EQ(robot.planner.command().yaw_rate, -GaitParameters{}.max_yaw_rate);
}

TEST(GaitPlanner, RejectsBadParametersAndFeetOutsideTheFourQuadrants) {
  GaitParameters p;
  p.crawl.duty = 0.7;
  EXPECT_THROW(IdealRobot{p}, std::invalid_argument);
  std::vector<Vector3> feet = NominalFeet();
  feet[0].y() = -0.17;  // two right front feet
  EXPECT_THROW(GaitPlanner(GaitParameters{}, feet, std::vector<double>(4, kTouch), kHeight, 0.0),
               std::invalid_argument);
  feet.pop_back();
  EXPECT_THROW(GaitPlanner(GaitParameters{}, feet, std::vector<double>(3, kTouch), kHeight, 0.0),
               std::invalid_argument);
}

TEST(GaitPlanner, UpdateDoesNotAllocate) {
  IdealRobot robot;
  robot.planner.SetCommand(Walk(Gait::kTrot, 0.3));
  robot.Step(0.0);
  const CountAllocations allocations;
  for (int k = 1; k <= 2000; ++k) robot.Step(k * kH);
  EXPECT_EQ(allocations.count(), 0u);
}

}  // namespace
}  // namespace stance::estimator
