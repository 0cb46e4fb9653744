// The flags every stance node shares and its exit codes:
//
//   0  stopped cleanly (SIGINT/SIGTERM, or the run finished)
//   1  runtime failure (the node could not go on)
//   2  bad input: flags, config file, robot model (the message names which)
//   3  DDS setup failed (profiles file, participant, topics)
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "stance/bus/bus.hpp"

namespace stance::bus {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDds = 3;

/// Thrown for bad flags or config values; what() names the flag or field.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Handoff;

struct NodeOptions {
  BusOptions bus;
  /// Ownership strength of this instance's writers; also its id in the stamps.
  int strength = 10;
  /// Re-send the last output once after this long without a newer one [ms]; 0: never.
  double republish_ms = 0.0;
  /// Also re-send it as soon as the output topic's readers release a silent
  /// owner (Republisher::WatchOwner).
  bool republish_on_release = false;
  /// Instance name for logs and reports; default "<stage>#<strength>".
  std::string name;
  bool verbose = false;
  /// How long an input waits for its owner's sample of a tick another
  /// instance of the upstream stage has sent, before it takes that one and
  /// the other instance owns the input [ms] (OwnerArbiter).
  double takeover_ms = 3.0;
  /// The in-process hand-off between the stages of one process
  /// (handoff.hpp); null: every sample goes through DDS.
  std::shared_ptr<Handoff> handoff;
};

/// Adds --domain, --qos, --transport, --strength, --name, --security DIR,
/// --identity NAME (default: options.bus.identity as given, the program's own
/// identity), --verbose and --config FILE (CLI11's TOML/INI config: `key =
/// value` per flag name).
void AddNodeOptions(CLI::App& app, NodeOptions& options);
/// Adds --republish-ms and --republish-on-release (the controller stages: see Republisher).
void AddRepublishOption(CLI::App& app, NodeOptions& options);
/// A controller stage's command line: `identity` the default --identity
/// (--security: the stage's certificate and permissions), AddNodeOptions,
/// AddRepublishOption.
void AddStageOptions(CLI::App& app, NodeOptions& options, const char* identity);

/// The node's instance name: options.name or "<stage>#<strength>".
std::string InstanceName(const NodeOptions& options, const char* stage);
/// options.bus, the participant named "stance/<instance name>".
BusOptions ParticipantOptions(const NodeOptions& options, const char* stage);

/// `load()`, with what it throws (a config file's, a model's error: the
/// input's fault) rethrown as InputError, its message after `prefix`.
template <class Load>
auto AsInput(Load&& load, const std::string& prefix = "") -> decltype(load()) {
  try {
    return load();
  } catch (const std::exception& e) {
    throw InputError(prefix + e.what());
  }
}

}  // namespace stance::bus
