// libFuzzer: raw CDR bytes of each IDL type (what a stage takes off the
// wire), deserialized by the fastddsgen type, converted as the stage
// converts it, and for a contact problem solved by Phase I and Phase II.
// The first byte picks the type. Deserialization may refuse the bytes; the
// conversion must refuse what is not usable; nothing may crash.
//
// STANCE_FUZZ_WRITE_SEEDS=DIR writes one valid sample of each type there
// and exits (deploy/fuzz.sh makes the seed corpus so).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "stance/bus/convert.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/msg/stancePubSubTypes.h"

namespace {

using namespace stance;
using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class Msg, class Type>
bool Deserialize(const std::uint8_t* data, std::size_t size, Msg& out) {
  Type type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {  // fastcdr throws NotEnoughMemoryException on short input: a refusal
    return false;
  }
}

template <class Msg, class Type>
void WriteSeed(const std::string& dir, std::uint8_t tag, Msg& m, const char* name) {
  Type type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return;
  const std::string path = dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(&tag, 1, 1, f);
  std::fwrite(payload.data, 1, payload.length, f);
  std::fclose(f);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("STANCE_FUZZ_WRITE_SEEDS");
  if (dir == nullptr) return 0;
  msg::RobotState state;
  state.nq(12);
  state.q_WB()[0] = 1.0;
  WriteSeed<msg::RobotState, msg::RobotStatePubSubType>(dir, 0, state, "robot_state");
  msg::ContactProblem problem;
  contact::ContactProblem p;
  p.h = 1e-3;
  p.M = MatrixX::Identity(18, 18);
  p.f = VectorX::Zero(18);
  p.f[2] = -9.81;
  p.v = VectorX::Zero(18);
  p.qdd_des = VectorX::Zero(12);
  p.N = MatrixX::Zero(18, 1);
  p.N(2, 0) = 1.0;
  p.S = MatrixX::Zero(18, 1);
  p.S(0, 0) = 1.0;
  p.T = MatrixX::Zero(18, 1);
  p.T(1, 0) = 1.0;
  p.mu = VectorX::Constant(1, 0.8);
  bus::ToMessage(p, {0}, problem);
  WriteSeed<msg::ContactProblem, msg::ContactProblemPubSubType>(dir, 1, problem, "contact_problem");
  msg::ContactSolution solution;
  solution.phase(1);
  solution.nq(12);
  solution.n_contacts(1);
  WriteSeed<msg::ContactSolution, msg::ContactSolutionPubSubType>(dir, 2, solution, "contact_solution");
  msg::JointCommand command;
  command.nq(12);
  WriteSeed<msg::JointCommand, msg::JointCommandPubSubType>(dir, 3, command, "joint_command");
  msg::MotionCommand motion;
  WriteSeed<msg::MotionCommand, msg::MotionCommandPubSubType>(dir, 4, motion, "motion_command");
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t tag = data[0] % 5;
  ++data;
  --size;
  switch (tag) {
    case 0: {
      static msg::RobotState m;
      if (!Deserialize<msg::RobotState, msg::RobotStatePubSubType>(data, size, m)) return 0;
      RobotState state;
      bus::FromMessage(m, 12, state);
      return 0;
    }
    case 1: {
      static msg::ContactProblem m;
      if (!Deserialize<msg::ContactProblem, msg::ContactProblemPubSubType>(data, size, m)) return 0;
      contact::ContactProblem p;
      if (m.status() != 0 || !bus::Ok(bus::FromMessage(m, p))) return 0;
      static contact::Phase1Workspace ws1(msg::MAX_DOF, msg::MAX_CONTACTS);
      static contact::Phase2Workspace ws2(msg::MAX_DOF, msg::MAX_CONTACTS);
      contact::Phase1Result r1;
      contact::Phase1Solver::Solve(p, contact::Phase1Parameters{}, ws1, r1);
      contact::Phase2Result r2;
      contact::Phase2Solver::Solve(p, r1, contact::Phase2Parameters{}, ws2, r2);
      if (r2.status == contact::PhaseStatus::kSolved && !r2.x.allFinite()) __builtin_trap();
      return 0;
    }
    case 2: {
      static msg::ContactSolution m;
      if (!Deserialize<msg::ContactSolution, msg::ContactSolutionPubSubType>(data, size, m)) return 0;
      contact::Phase1Result r;
      bus::FromMessage(m, r);
      return 0;
    }
    case 3: {
      static msg::JointCommand m;
      Deserialize<msg::JointCommand, msg::JointCommandPubSubType>(data, size, m);
      return 0;
    }
    default: {
      static msg::MotionCommand m;
      if (!Deserialize<msg::MotionCommand, msg::MotionCommandPubSubType>(data, size, m)) return 0;
      MotionCommand c;
      bus::FromMessage(m, c);
      return 0;
    }
  }
}
