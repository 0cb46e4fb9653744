// A test-side stand-in for the controller chain: a participant of its own
// that answers every RobotState k with a JointCommand k, from its own thread
// (as a separate process would), with the stamps of every stage filled.
// The torques are either joint PD toward the standing posture, or the
// in-process controller (estimator → Phase I → Phase II → clamp, as
// stance-stand runs it). A policy per tick can drop the answer, change its
// tick, mode or torques, or delay it.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <unistd.h>

#include <gtest/gtest.h>

#include "clean_shm.hpp"
#include "stance/bus/bus.hpp"
#include "stance/bus/convert.hpp"
#include "stance/bus/stamps.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/estimator/estimator.hpp"
#include "stance/config/robot_setup.hpp"

namespace stance::testing {

/// What the fake actuation does with the state of one tick.
struct Answer {
  bool send = true;
  std::uint64_t tick = 0;  ///< Stamped tick (default: the state's).
  std::uint32_t mode = 0;
  std::uint32_t reason = 0;
  std::uint32_t phase1_status = 0;
  bool nan = false;   ///< Put a NaN into tau[0].
  int delay_us = 0;   ///< Sleep this long before writing.
};
/// Called for every state answered; edit `answer`.
using Policy = std::function<void(std::uint64_t tick, Answer& answer)>;

enum class Torques { kPd, kController };

class FakeActuation {
 public:
  FakeActuation(int domain, const config::RobotSetup& setup, Torques torques, Policy policy = {})
      : setup_(setup),
        torques_(torques),
        policy_(std::move(policy)),
        bus_(Options(domain)),
        ews_(setup.model),
        p1ws_(setup.model.nv(), setup.model.num_feet()),
        p2ws_(setup.model.nv(), setup.model.num_feet()) {
    nq_ = setup.model.nq();
    state_ = setup.model.MakeRobotState();
    sample_ = setup.motion.MakeSample();
    tau_ = VectorX::Zero(nq_);
    ep_.h = setup.config.h;
    ep_.ground.mu = setup.config.mu;
    ep_.ground.height = setup.config.simulator.ground_height;
    ep_.detection = setup.config.detection;
    ep_.gains = setup.config.gains;
    writer_ = bus_.MakeWriter<msg::JointCommand>();
    worker_ = std::thread([this] { Work(); });
    reader_ = bus_.MakeReader<msg::RobotState>(
        [this](const msg::RobotState& s, std::int64_t taken) {
          std::lock_guard<std::mutex> lock(mutex_);
          pending_ = s;
          pending_taken_ = taken;
          have_ = true;
          ++states_;
          cv_.notify_one();
        });
  }
  ~FakeActuation() {
    bus_.Stop();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
      cv_.notify_one();
    }
    worker_.join();
  }

  long states() const { return states_.load(); }
  long answered() const { return answered_.load(); }

 private:
  static bus::BusOptions Options(int domain) {
    bus::BusOptions o;
    o.domain = domain;
    o.name = "stance/test-actuation";
    return o;
  }

  void Work() {
    for (;;) {
      msg::RobotState s;
      std::int64_t taken = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return have_ || quit_; });
        if (quit_) return;
        s = pending_;
        taken = pending_taken_;
        have_ = false;
      }
      Respond(s, taken);
    }
  }

  void Respond(const msg::RobotState& s, std::int64_t taken) {
    msg::JointCommand c;
    c.header() = s.header();
    bus::StampReceived(c.header(), bus::Stage::kEstimator, taken, 1);
    Compute(s);
    bus::StampPublished(c.header(), bus::Stage::kEstimator);
    for (bus::Stage st : {bus::Stage::kPhase1, bus::Stage::kPhase2, bus::Stage::kActuation}) {
      bus::StampReceived(c.header(), st, bus::NowNs(), 1);
      bus::StampPublished(c.header(), st);
    }
    stance::testing::Answer a;
    a.tick = s.header().tick();
    if (policy_) policy_(s.header().tick(), a);
    if (!a.send) return;
    c.header().tick(a.tick);
    c.mode(a.mode);
    c.reason(a.reason);
    c.phase1_status(a.phase1_status);
    c.phase2_status(a.phase1_status);
    c.nq(static_cast<std::uint32_t>(nq_));
    for (Index j = 0; j < nq_; ++j) c.tau()[static_cast<std::size_t>(j)] = tau_[j];
    if (a.nan) c.tau()[0] = std::numeric_limits<double>::quiet_NaN();
    if (a.delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(a.delay_us));
    bus::StampPublished(c.header(), bus::Stage::kActuation);
    writer_.Write(c);
    ++answered_;
  }

  void Compute(const msg::RobotState& s) {
    if (!bus::Ok(bus::FromMessage(s, nq_, state_))) {
      tau_.setZero();
      return;
    }
    const VectorX& limit = setup_.model.effort_limits();
    if (torques_ == Torques::kPd) {
      const VectorX& q0 = setup_.nominal.q;
      for (Index j = 0; j < nq_; ++j) {
        tau_[j] = 60.0 * (q0[j] - state_.q[j]) - 1.0 * state_.v[6 + j];
      }
    } else {
      setup_.motion.Evaluate(state_.time, sample_);
      bool solved = false;
      if (estimator::Estimate(setup_.model, ep_, state_, sample_, ews_, problem_) ==
          estimator::EstimateStatus::kOk) {
        if (ews_.contact_set_changed()) {
          p1ws_.ResetWarmStart();
          p2ws_.ResetWarmStart();
        }
        contact::Phase1Solver::Solve(problem_, {}, p1ws_, r1_);
        if (r1_.status == contact::PhaseStatus::kSolved) {
          solved = true;
          tau_ = r1_.x;
          if (setup_.config.phase2 && problem_.contacts() > 0) {
            contact::Phase2Solver::Solve(problem_, r1_, {}, p2ws_, r2_);
            if (r2_.status == contact::PhaseStatus::kSolved ||
                r2_.status == contact::PhaseStatus::kFallback) {
              tau_ = r2_.x;
            }
          }
        }
      }
      if (!solved || !tau_.allFinite()) tau_.setZero();
    }
    for (Index j = 0; j < nq_; ++j) {
      if (std::isfinite(limit[j])) tau_[j] = std::clamp(tau_[j], -limit[j], limit[j]);
    }
  }

  const config::RobotSetup& setup_;
  Torques torques_;
  Policy policy_;
  bus::Bus bus_;
  bus::Writer<msg::JointCommand> writer_;
  bus::Reader<msg::RobotState> reader_;
  Index nq_ = 0;
  RobotState state_;
  estimator::EstimatorParameters ep_;
  estimator::Workspace ews_;
  estimator::MotionSample sample_;
  contact::ContactProblem problem_;
  contact::Phase1Workspace p1ws_;
  contact::Phase2Workspace p2ws_;
  contact::Phase1Result r1_;
  contact::Phase2Result r2_;
  VectorX tau_;

  std::mutex mutex_;
  std::condition_variable cv_;
  msg::RobotState pending_;
  std::int64_t pending_taken_ = 0;
  bool have_ = false;
  bool quit_ = false;
  std::atomic<long> states_{0}, answered_{0};
  std::thread worker_;
};

}  // namespace stance::testing
