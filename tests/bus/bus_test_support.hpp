// What the Bus tests share: waiting for a condition, the options of a test
// participant, and two JointCommand writers of different strength with a
// reader counting whose samples it gets.
#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "stance/bus/bus.hpp"
#include "wait_for.hpp"

namespace stance::bus::testing {

using stance::testing::KnowsWriters;
using stance::testing::WaitFor;

/// The DDS domain of this test binary (each binary defines its own, so that
/// binaries run side by side do not see each other).
extern const int kTestDomain;

/// A test participant on kTestDomain.
inline BusOptions Options(const char* name, const std::string& qos_file = "") {
  BusOptions o;
  o.domain = kTestDomain;
  o.name = name;
  o.qos_file = qos_file;
  return o;
}

/// Two writers of JointCommand with strengths 10 (weak) and 20 (strong), and
/// a reader counting whose samples it gets (instance stamp of actuation).
struct TwoWriters {
  explicit TwoWriters(const std::string& qos)
      : weak_bus(Options("weak", qos)), strong_bus(Options("strong", qos)), sub(Options("sub", qos)) {
    sub.MakeReader<msg::JointCommand>([this](const msg::JointCommand& c, std::int64_t) {
      (c.header().instance()[4] == 20 ? from_strong : from_weak)++;
    });
    weak = weak_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 10);
    strong = strong_bus.MakeWriter<msg::JointCommand>(TopicOf<msg::JointCommand>::kDefaultTopic, 20);
    w.header().instance()[4] = 10;
    s.header().instance()[4] = 20;
  }
  bool Matched() {
    return WaitFor([&] { return weak.matched() > 0 && strong.matched() > 0; }, 10.0);
  }
  Bus weak_bus, strong_bus, sub;
  std::atomic<int> from_weak{0}, from_strong{0};
  Writer<msg::JointCommand> weak, strong;
  msg::JointCommand w, s;
};

}  // namespace stance::bus::testing
