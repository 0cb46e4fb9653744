// stance-stand: runs the in-process closed loop (simulator → estimator →
// Phase I → Phase II → actuation) for the robot a config describes.
//
// Reads:  --config FILE (JSON, docs/stand-config.md; default deploy/robots/quadruped.json)
//         or --urdf FILE alone (every other value defaulted), [--srdf FILE]
// Writes: one line per model repair, then a progress line per simulated
//         second on stderr, and one JSON summary line on stdout.
// Exit:   0 the robot stood (every criterion held), 1 it did not (fell, out of
//         bounds, diverged), 2 bad input (flags, config, URDF).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <set>
#include <string>

#include "stance/core/cli_checks.hpp"
#include "stance/model/robot_description.hpp"
#include "stance/config/stand_config.hpp"
#include "stance/stand/stand_loop.hpp"

namespace {

/// The command line, and which of the walk's flags were given.
struct StandCommandLine {
  std::string config_path = stance::config::DefaultConfigPath();
  double duration = -1.0;
  bool quiet = false;
  std::string motion;
  std::string urdf, srdf, group_state, policy;
  double foot_radius = 0.0;
  double speed = 0.0, lateral = 0.0, yaw_rate = 0.0;
  std::string telemetry;
  bool config_given = false, speed_given = false, lateral_given = false, yaw_rate_given = false;
};

/// Parses the command line into `c`; returns -1 to go on, else the exit code
/// (--help's, or 2 for a bad flag).
int ParseCommandLine(int argc, char** argv, StandCommandLine& c) {
  CLI::App app{"stance-stand: closed-loop standing test of a legged robot in one process"};
  CLI::Option* config_option =
      app.add_option("--config", c.config_path, "Stand config (JSON)")->capture_default_str();
  app.add_option("--urdf", c.urdf,
                 "Robot URDF; without --config every other value is defaulted (feet: collision "
                 "spheres of the terminal links, base height: feet just touching)");
  app.add_option("--srdf", c.srdf, "SRDF whose group state is the standing posture");
  app.add_option("--group-state", c.group_state, "The SRDF's group state (default: standing)");
  app.add_option("--inertia-policy", c.policy,
                 "Non-physical inertias: repair them or refuse the URDF")
      ->check(CLI::IsMember({"repair", "strict"}));
  app.add_option("--foot-radius", c.foot_radius, "Foot sphere radius [m] (feet.radius)")
      ->check(stance::cli::Positive());
  app.add_option("--duration", c.duration, "Override the config's duration [s]");
  app.add_option("--motion", c.motion,
                 "Override the config's desired motion: stand, sway, crawl or trot")
      ->check(CLI::IsMember(stance::config::MotionTypeNames()));
  CLI::Option* speed_option =
      app.add_option("--speed", c.speed, "Walk: forward speed [m/s] (crawl 0.1, trot 0.3)");
  CLI::Option* lateral_option =
      app.add_option("--lateral-speed", c.lateral, "Walk: leftward speed [m/s] (0)");
  CLI::Option* yaw_option = app.add_option("--yaw-rate", c.yaw_rate, "Walk: yaw rate [rad/s] (0)");
  app.add_flag("--quiet", c.quiet, "No progress lines");
  app.add_option("--telemetry", c.telemetry,
                 "Write one CSV row per tick: t, the base position and the desired one (x, y, z), "
                 "contacts, torque fraction of the limit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  c.config_given = config_option->count() > 0;
  c.speed_given = speed_option->count() > 0;
  c.lateral_given = lateral_option->count() > 0;
  c.yaw_rate_given = yaw_option->count() > 0;
  return -1;
}

/// The stand config: --config's (or the defaults of --urdf alone) with the
/// flags' overrides. Throws ConfigError for walk flags without a walk.
stance::config::StandConfig ConfigOf(const StandCommandLine& c) {
  stance::config::StandConfig config = !c.urdf.empty() && !c.config_given
                                          ? stance::config::DefaultStandConfig(c.urdf)
                                          : stance::config::LoadStandConfigFile(c.config_path);
  if (!c.urdf.empty()) config.model_path = c.urdf;
  if (!c.srdf.empty()) config.srdf_path = c.srdf;
  if (!c.group_state.empty()) config.group_state = c.group_state;
  if (!c.policy.empty()) stance::model::ParseInertiaPolicy(c.policy, &config.inertia_policy);
  if (c.foot_radius > 0.0) config.feet.radius = c.foot_radius;
  if (c.duration >= 0.0) config.duration = c.duration;
  if (!c.motion.empty()) {
    stance::config::SetMotionType(stance::config::MotionTypeNames().at(c.motion), config);
  }
  if ((c.speed_given || c.lateral_given || c.yaw_rate_given) &&
      !stance::config::Walks(config.motion)) {
    throw stance::config::ConfigError(
        "--speed, --lateral-speed and --yaw-rate need a walking motion (--motion crawl|trot)");
  }
  if (c.speed_given) config.walk.forward_speed = c.speed;
  if (c.lateral_given) config.walk.lateral_speed = c.lateral;
  if (c.yaw_rate_given) config.walk.yaw_rate = c.yaw_rate;
  return config;
}

/// The model's warnings and repairs, the posture's warnings and the robot's
/// size, on stderr.
void PrintModel(const stance::stand::StandLoop& loop) {
  const stance::model::RobotDescription& description = loop.model().description();
  std::set<std::string> repair_lines;
  for (const stance::model::ModelRepair& r : description.repairs) {
    repair_lines.insert(stance::model::ToString(r));
  }
  for (const std::string& w : description.warnings) {
    if (repair_lines.count(w) == 0)
      std::fprintf(stderr, "stance-stand: warning: %s\n", w.c_str());
  }
  for (const stance::model::ModelRepair& r : description.repairs) {
    std::fprintf(stderr, "stance-stand: model repair: %s\n", stance::model::ToString(r).c_str());
  }
  for (const std::string& w : loop.warnings()) {
    std::fprintf(stderr, "stance-stand: warning: %s\n", w.c_str());
  }
  std::fprintf(stderr, "stance-stand: %s, %ld joints, %ld feet, %.2f kg, nominal height %.4f m\n",
               loop.model().name().c_str(), static_cast<long>(loop.model().nq()),
               static_cast<long>(loop.model().num_feet()), loop.model().total_mass(),
               loop.nominal_height());
}

/// Runs the loop with progress lines (unless quiet) and the telemetry CSV
/// when asked for; false when writing the CSV failed (said on stderr).
/// Throws ConfigError when the CSV cannot be opened.
bool RunLoop(stance::stand::StandLoop& loop, const StandCommandLine& c,
             stance::stand::StandReport& report) {
  auto print = [quiet = c.quiet](const stance::stand::Progress& p) {
    if (quiet) return;
    std::fprintf(stderr,
                 "t %6.2f s  height error %+8.5f m  tilt %6.3f deg  feet %d/%d  "
                 "max torque %5.1f%%  failures %ld  x %+7.3f m  v %+6.3f m/s\n",
                 p.time, p.base_height_error, p.tilt_deg, p.contacts_predicted, p.contacts_true,
                 100.0 * p.max_torque_fraction, p.solver_failures, p.base_x, p.forward_speed);
  };
  FILE* csv = nullptr;
  if (!c.telemetry.empty()) {
    csv = std::fopen(c.telemetry.c_str(), "w");
    if (csv == nullptr) {
      throw stance::config::ConfigError("--telemetry: cannot write " + c.telemetry);
    }
    std::fprintf(csv, "t,base_x,base_y,base_z,ref_x,ref_y,ref_z,contacts,torque_fraction\n");
  }
  const auto row = [csv](const stance::stand::TickRecord& r) {
    std::fprintf(csv, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.4f\n", r.time, r.p_WB.x(),
                 r.p_WB.y(), r.p_WB.z(), r.p_WB_ref.x(), r.p_WB_ref.y(), r.p_WB_ref.z(),
                 r.contacts, r.max_torque_fraction);
  };
  report = csv != nullptr ? loop.Run(print, row) : loop.Run(print);
  if (csv != nullptr && (std::ferror(csv) != 0 || std::fclose(csv) != 0)) {
    std::fprintf(stderr, "stance-stand: --telemetry: writing %s failed\n", c.telemetry.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  StandCommandLine c;
  const int parsed = ParseCommandLine(argc, argv, c);
  if (parsed >= 0) return parsed;

  stance::stand::StandReport report;
  try {
    const stance::config::StandConfig config = ConfigOf(c);
    stance::stand::StandLoop loop(config);
    PrintModel(loop);
    if (!RunLoop(loop, c, report)) return 1;
    if (report.verdict != stance::sim::Verdict::kStood && config.joint_angles.empty() &&
        config.srdf_path.empty()) {
      std::fprintf(stderr,
                   "stance-stand: hint: no standing posture was given, so the robot stood in its "
                   "URDF zero pose (joints at 0, or just inside their limits); give one: --srdf "
                   "FILE, or standing.srdf or standing.joint_angles in a --config\n");
    }
  } catch (const stance::config::ConfigError& e) {
    std::fprintf(stderr, "stance-stand: %s\n", e.what());
    return 2;
  } catch (const stance::model::ModelError& e) {
    std::fprintf(stderr, "stance-stand: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "stance-stand: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // The input in use: --urdf replaces the config's model (and the config
    // is then only read when given).
    const std::string& input = c.urdf.empty() ? c.config_path : c.urdf;
    std::fprintf(stderr, "stance-stand: %s: internal error: %s\n", input.c_str(), e.what());
    return 1;
  }
  std::printf("%s\n", stance::stand::ToJson(report).c_str());
  return report.verdict == stance::sim::Verdict::kStood ? 0 : 1;
}
