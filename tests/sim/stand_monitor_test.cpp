// StandMonitor: landing, the window after settle, the criteria and the fall.
#include "stance/sim/stand_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace stance::sim {
namespace {

using config::Criteria;

struct World {
  RobotState state;
  std::vector<sim::FootContact> feet = std::vector<sim::FootContact>(4);
  World() {
    state.p_WB = Vector3(0, 0, 0.3);
    for (auto& f : feet) f.touching = true;
  }
};

TEST(StandMonitor, WindowBeginsSettleAfterLandingAndKeepsTheMaxima) {
  Criteria c;
  c.settle = 0.01;
  StandMonitor m(c, 0.3, 4);
  World w;
  w.feet[3].touching = false;
  w.state.time = 0.001;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  EXPECT_FALSE(m.landed());
  w.feet[3].touching = true;
  w.state.time = 0.002;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  EXPECT_TRUE(m.landed());
  EXPECT_DOUBLE_EQ(m.touchdown_time(), 0.002);
  EXPECT_FALSE(m.in_window());
  w.state.p_WB.z() = 0.32;  // before the window: not counted
  w.state.time = 0.005;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  w.state.p_WB.z() = 0.305;
  w.state.time = 0.012;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  EXPECT_TRUE(m.in_window());
  EXPECT_DOUBLE_EQ(m.window_start(), 0.012);
  w.feet[0].p_WP = Vector3(0.0003, 0.0004, 0);
  w.state.p_WB.z() = 0.302;
  w.state.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180.0, Vector3::UnitX()));
  w.state.time = 0.013;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  EXPECT_NEAR(m.max_height_error(), 0.005, 1e-12);
  EXPECT_NEAR(m.max_tilt_deg(), 0.5, 1e-9);
  EXPECT_NEAR(m.max_foot_slip(), 0.0005, 1e-12);
  std::string reason;
  EXPECT_EQ(m.Finish("", &reason), Verdict::kStood) << reason;
  EXPECT_EQ(m.Finish("torque above its limit; ", &reason), Verdict::kOutOfBounds);
  EXPECT_EQ(reason, "torque above its limit");
}

TEST(StandMonitor, CriteriaAndFall) {
  Criteria c;
  c.settle = 0.0;
  StandMonitor m(c, 0.3, 4);
  World w;
  w.state.p_WB.z() = 0.285;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  std::string reason;
  EXPECT_EQ(m.Finish("", &reason), Verdict::kOutOfBounds);
  EXPECT_EQ(reason, "base height error");
  w.state.p_WB.z() = 0.2;
  w.state.time = 0.5;
  EXPECT_FALSE(m.Update(w.state, w.feet));
  EXPECT_TRUE(m.fell());
  EXPECT_EQ(m.Finish("", &reason), Verdict::kFell);
  EXPECT_NE(reason.find("fell at t = 0.5"), std::string::npos) << reason;
}

TEST(StandMonitor, NeverLandedIsAFall) {
  StandMonitor m(Criteria{}, 0.3, 4);
  World w;
  w.feet[0].touching = false;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  std::string reason;
  EXPECT_EQ(m.Finish("", &reason), Verdict::kFell);
  EXPECT_EQ(reason, "the feet never all touched the ground");
}

}  // namespace
}  // namespace stance::sim
