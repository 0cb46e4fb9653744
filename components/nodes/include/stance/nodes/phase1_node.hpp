// The Phase I stage on the bus: ContactProblem in, ContactSolution out.
//
// Pure math: it knows nothing about the robot. Each problem is solved in the
// reader's callback (one thread hop per stage) with a workspace sized once
// for the message capacities, so the tick allocates nothing (with Lemke).
// A problem the estimator marked bad, or that does not convert, is answered
// with status bad input, so the tick is not lost downstream.
#pragma once

#include <functional>
#include <memory>

#include "stance/bus/bus.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/stage_output.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/msg/stance.h"

namespace stance::nodes {

/// The stage: its input stance/contact_problem (one instance of the
/// estimator, as bus::MakeStageInput picks it), its output
/// stance/phase1_solution and its stage report; from construction until
/// Stop() or destruction.
class Phase1Node {
 public:
  /// Another solver of the same QP (a reference: Ipopt, Dantzig), in place of
  /// Lemke: fills `result` for `problem`.
  using Solver = std::function<void(const contact::ContactProblem& problem,
                                    const contact::Phase1Parameters& params,
                                    contact::Phase1Result& result)>;

  /// `dds` must outlive the node; `solver` empty: Lemke (contact::Phase1Solver).
  Phase1Node(bus::Bus& dds, const bus::NodeOptions& options, const contact::Phase1Parameters& params,
             Solver solver = {});
  ~Phase1Node();  // Stop()
  Phase1Node(const Phase1Node&) = delete;
  Phase1Node& operator=(const Phase1Node&) = delete;

  bus::StageReporter& report();
  bus::StageOutput<msg::ContactSolution>& out();
  /// Stops the participant's callbacks (bus::Bus::Stop): nothing is written
  /// after it returns. Idempotent.
  void Stop();

 private:
  class Stage;
  bus::Bus& dds_;
  std::unique_ptr<Stage> stage_;
  bus::Reader<msg::ContactProblem> problems_;
};

}  // namespace stance::nodes
