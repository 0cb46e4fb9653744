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

/// Runs a stand of `seconds` at 1 kHz in which foot 0 creeps along x at
/// `speed` [m/s] and, at `jump_at` [s], moves `jump` [m] in one tick.
StandMonitor Creep(const Criteria& c, double seconds, double speed, double jump_at = -1.0,
                   double jump = 0.0) {
  StandMonitor m(c, 0.3, 4);
  World w;
  const long ticks = std::lround(seconds * 1000.0);
  double x = 0.0;
  for (long k = 1; k <= ticks; ++k) {
    w.state.time = 1e-3 * static_cast<double>(k);
    x += speed * 1e-3;
    if (jump_at >= 0.0 && k == std::lround(jump_at * 1000.0)) x += jump;
    w.feet[0].p_WP = Vector3(x, 0, 0);
    EXPECT_TRUE(m.Update(w.state, w.feet));
  }
  return m;
}

TEST(StandMonitor, SlipIsBoundedOverTheSlipWindowNotSummedOverALongStand) {
  Criteria c;
  c.settle = 0.0;
  // 2 mm of creep over 30 s, as the 30-minute soak had over its whole run:
  // 0.6-0.67 mm over the last 9-10 s, within the 1 mm criterion; the stance's total is
  // reported apart.
  const StandMonitor m = Creep(c, 30.0, 2e-3 / 30.0);
  EXPECT_NEAR(m.max_foot_slip_stance(), 2e-3, 1e-6);
  EXPECT_GE(m.max_foot_slip(), 0.9 * 2e-3 / 3.0);
  EXPECT_LE(m.max_foot_slip(), 2e-3 / 3.0 + 1e-6);
  EXPECT_DOUBLE_EQ(m.slip_window(), 10.0);
  std::string reason;
  EXPECT_EQ(m.Finish("", &reason), Verdict::kStood) << reason;

  c.slip_window = 0.0;  // the whole stance, as before
  const StandMonitor whole = Creep(c, 30.0, 2e-3 / 30.0);
  EXPECT_NEAR(whole.max_foot_slip(), 2e-3, 1e-6);
  EXPECT_EQ(whole.Finish("", &reason), Verdict::kOutOfBounds);
  EXPECT_EQ(reason, "foot slip");
}

TEST(StandMonitor, ASlipWithinOneWindowLateInALongStandIsOutOfBounds) {
  Criteria c;
  c.settle = 0.0;
  const StandMonitor m = Creep(c, 30.0, 0.0, 25.0, 1.5e-3);
  EXPECT_NEAR(m.max_foot_slip(), 1.5e-3, 1e-12);
  std::string reason;
  EXPECT_EQ(m.Finish("", &reason), Verdict::kOutOfBounds);
  EXPECT_EQ(reason, "foot slip");
}

TEST(StandMonitor, ANewStanceRestartsTheSlipWindow) {
  Criteria c;
  c.settle = 0.0;
  c.slip_window = 1.0;
  StandMonitor m(c, 0.3, 4);
  World w;
  w.state.time = 0.001;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  w.feet[0].touching = false;  // lifted and put down 5 cm on
  w.state.time = 0.002;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  w.feet[0].touching = true;
  w.feet[0].p_WP = Vector3(0.05, 0, 0);
  w.state.time = 0.003;
  ASSERT_TRUE(m.Update(w.state, w.feet));
  EXPECT_EQ(m.stances(), 5) << "4 at the window's first tick, then foot 0's touchdown";
  EXPECT_DOUBLE_EQ(m.max_foot_slip(), 0.0);
  EXPECT_DOUBLE_EQ(m.max_foot_slip_stance(), 0.0);
}

}  // namespace
}  // namespace stance::sim
