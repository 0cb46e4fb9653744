// Recordings (stance-spy record / replay): samples come back as written, in
// order, with their topic and time; damaged files are refused with the file,
// the record and the byte offset named.
#include "stance/bus/recording.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "stance/bus/msg_json.hpp"
#include "stance/bus/stamps.hpp"

namespace stance::bus {
namespace {

std::string TempPath(const char* name) { return ::testing::TempDir() + name; }

TEST(Recording, SamplesComeBackInOrderWithTopicTypeAndTime) {
  const std::string path = TempPath("roundtrip.rec");
  msg::RobotState state;
  BeginTick(state.header(), 7, 0.007);
  state.nq(12);
  state.q()[3] = -0.75;
  msg::ContactProblem problem;
  BeginTick(problem.header(), 8, 0.008);
  problem.nv(18);
  problem.n_contacts(4);
  problem.M()[17] = 2.5;
  {
    RecordWriter w(path);
    w.Add("stance/robot_state", state, 111);
    w.Add("stance/contact_problem", problem, 222);
    w.Close();
    EXPECT_EQ(w.count(), 2);
  }
  RecordReader r(path);
  RecordedSample s;
  ASSERT_TRUE(r.Next(s));
  EXPECT_EQ(s.topic, "stance/robot_state");
  EXPECT_EQ(s.taken_ns, 111);
  msg::RobotState state_back;
  ASSERT_TRUE(Decode(s, state_back));
  EXPECT_EQ(state_back.header().tick(), 7u);
  EXPECT_EQ(state_back.q()[3], -0.75);
  msg::ContactProblem wrong_type;
  EXPECT_FALSE(Decode(s, wrong_type));  // a RobotState is not a ContactProblem
  ASSERT_TRUE(r.Next(s));
  msg::ContactProblem problem_back;
  ASSERT_TRUE(Decode(s, problem_back));
  EXPECT_EQ(problem_back.M()[17], 2.5);
  EXPECT_EQ(ToJson(problem_back)["M"].size(), 18u * 18u);  // cut to nv × nv
  EXPECT_EQ(ToJson(problem_back)["n_contacts"], 4u);
  EXPECT_EQ(ToJson(problem_back)["mu"].size(), 4u);  // cut to n_contacts
  EXPECT_FALSE(r.Next(s));
}

TEST(Recording, TruncatedFileNamesTheRecordAndOffset) {
  const std::string path = TempPath("truncated.rec");
  {
    RecordWriter w(path);
    msg::JointCommand c;
    w.Add("stance/joint_command", c, 1);
    w.Add("stance/joint_command", c, 2);
    w.Close();
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(),
                                                                static_cast<long>(bytes.size() - 5));
  RecordReader r(path);
  RecordedSample s;
  ASSERT_TRUE(r.Next(s));
  try {
    r.Next(s);
    FAIL() << "expected RecordingError";
  } catch (const RecordingError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("record 1 at byte"), std::string::npos) << what;
  }
}

TEST(Recording, NotARecordingIsRefused) {
  const std::string path = TempPath("not_a_recording.rec");
  std::ofstream(path) << "hello\n";
  EXPECT_THROW(RecordReader{path}, RecordingError);
  EXPECT_THROW(RecordReader{TempPath("does_not_exist.rec")}, RecordingError);
}

}  // namespace
}  // namespace stance::bus
