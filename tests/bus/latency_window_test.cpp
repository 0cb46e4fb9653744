#include "stance/bus/latency_window.hpp"

#include <gtest/gtest.h>

namespace stance::bus {
namespace {

TEST(LatencyWindow, NearestRankStatisticsOverTheLastValues) {
  LatencyWindow w(100);
  for (int i = 1; i <= 250; ++i) w.Add(i);  // keeps 151..250
  const LatencySummary s = w.Summarize();
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.min, 151);
  EXPECT_EQ(s.median, 200);
  EXPECT_EQ(s.p99, 249);
  EXPECT_EQ(s.max, 250);
}

TEST(LatencyWindow, EmptyIsAllZero) {
  LatencyWindow w(10);
  const LatencySummary s = w.Summarize();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max, 0.0);
}

}  // namespace
}  // namespace stance::bus
