// The Phase II stage on the bus: ContactProblem + Phase I's ContactSolution
// of the same tick in, the smoothed ContactSolution out.
//
// The two inputs travel on different topics and may arrive in either order
// (and on different Fast DDS threads). They are paired by tick number: a
// problem waits for its Phase I solution and vice versa; an input of an
// older tick than the newest taken on either topic (or one far ahead of it,
// bus::TickGate) is stale and dropped; a held input replaced on its topic, or
// overtaken by a newer tick on the other, could not be paired (mismatched;
// bus::TickJoin). Both are counted and reported, never mixed.
#pragma once

#include <memory>

#include "stance/bus/bus.hpp"
#include "stance/bus/node_options.hpp"
#include "stance/bus/stage_output.hpp"
#include "stance/bus/stage_report.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/msg/stance.h"

namespace stance::nodes {

/// The stage: its inputs stance/contact_problem and stance/phase1_solution
/// (one instance of each producer, as bus::MakeStageInput picks it), its
/// output stance/phase2_solution and its stage report. Solves on the thread
/// of the input that completes a tick, allocation-free, from construction
/// until Stop() or destruction.
class Phase2Node {
 public:
  /// `dds` must outlive the node.
  Phase2Node(bus::Bus& dds, const bus::NodeOptions& options, const contact::Phase2Parameters& params);
  ~Phase2Node();  // Stop()
  Phase2Node(const Phase2Node&) = delete;
  Phase2Node& operator=(const Phase2Node&) = delete;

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
  bus::Reader<msg::ContactSolution> solutions_;
};

}  // namespace stance::nodes
