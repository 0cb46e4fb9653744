// stance-interop-publisher: the Fast DDS side of the Cyclone DDS interop test.
//
//   publish  writes RobotState samples on stance/robot_state through
//            stance::bus (the writer QoS of deploy/qos/stance_profiles.xml),
//            tick k carrying a pattern every field of which depends on k
//            (RobotStatePattern below), until SIGINT/SIGTERM or --max-seconds.
//   check    reads the JSON lines stance-cyclone-echo printed and checks each
//            sample against the pattern of its tick, so the test proves that
//            Cyclone decoded the data, not only that the endpoints matched.
//
// Exit codes as the stance nodes: 0 ok, 1 failure (check: a mismatch),
// 2 bad input, 3 DDS setup failed.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <nlohmann/json.hpp>

#include "stance/bus/bus.hpp"
#include "stance/bus/node.hpp"
#include "stance/bus/stamps.hpp"

namespace {

using stance::bus::InputError;
using stance::bus::Log;
using stance::bus::LogLevel;
using Json = nlohmann::json;

constexpr std::uint32_t kNq = 24;  // every array entry is used, so all bytes are checked
constexpr std::uint32_t kNf = 8;
constexpr std::uint32_t kStrength = 10;
constexpr std::int64_t kBigStamp = 1'000'000'000'000LL;  // beyond 32 bits

/// The expected content of tick k. Every field depends on k and on its index,
/// so a shifted, truncated or misaligned decode cannot pass. published_ns[0]
/// is the real stamp (checked > 0 only).
struct RobotStatePattern {
  static double SimTime(std::uint64_t k) { return 0.001 * static_cast<double>(k); }
  static std::int64_t Received(std::uint64_t k, int s) {
    return kBigStamp + 10 * static_cast<std::int64_t>(k) + s;
  }
  // Negative, to check the sign of 64-bit integers (only stage 0's stamp is real).
  static std::int64_t Published(std::uint64_t k, int s) {
    return -(5 * static_cast<std::int64_t>(k) + s);
  }
  static std::uint32_t Instance(int s) { return s == 0 ? kStrength : 100 + s; }
  static std::uint32_t StepStatus(std::uint64_t k) { return static_cast<std::uint32_t>(k % 3); }
  static double PWB(std::uint64_t k, int i) {
    return i == 0 ? 0.5 + 0.001 * static_cast<double>(k) : (i == 1 ? -0.25 : 0.42);
  }
  static double QWB(int i) { return 0.1 * (i + 1); }
  static double Q(std::uint64_t k, int i) { return 0.001 * static_cast<double>(k) + 0.1 * i; }
  static double V(std::uint64_t k, int i) { return -0.002 * static_cast<double>(k) + i; }
  static double FootForce(std::uint64_t k, int j) { return 100.0 * static_cast<double>(k) + j; }
  static int Touching(std::uint64_t k, int f) { return static_cast<int>((k + f) % 2); }
  static int Slipping(std::uint64_t k, int f) { return f == static_cast<int>(k % kNf) ? 1 : 0; }

  static void Fill(std::uint64_t k, stance::msg::RobotState& m) {
    m = stance::msg::RobotState();
    stance::bus::BeginTick(m.header(), k, SimTime(k));
    for (int s = 0; s < 5; ++s) {
      m.header().received_ns()[s] = Received(k, s);
      m.header().published_ns()[s] = Published(k, s);
      m.header().instance()[s] = Instance(s);
    }
    m.nq(kNq);
    m.nf(kNf);
    m.timing(1);
    m.step_status(StepStatus(k));
    for (int i = 0; i < 3; ++i) m.p_WB()[i] = PWB(k, i);
    for (int i = 0; i < 4; ++i) m.q_WB()[i] = QWB(i);
    for (int i = 0; i < 24; ++i) m.q()[i] = Q(k, i);
    for (int i = 0; i < 30; ++i) m.v()[i] = V(k, i);
    for (int j = 0; j < 24; ++j) m.foot_force()[j] = FootForce(k, j);
    for (int f = 0; f < 8; ++f) {
      m.foot_touching()[f] = static_cast<std::uint8_t>(Touching(k, f));
      m.foot_slipping()[f] = static_cast<std::uint8_t>(Slipping(k, f));
    }
    stance::bus::StampPublished(m.header(), stance::bus::Stage::kSimulator);
  }

  /// Empty when the line matches the pattern of its tick; else what differs.
  static std::string Check(const Json& j) {
    std::ostringstream why;
    auto expect = [&why](bool ok, const std::string& what) {
      if (!ok && why.tellp() < 400) why << what << "; ";
    };
    auto array = [&](const char* name, std::size_t n, auto expected) {
      if (!j.contains(name) || !j[name].is_array() || j[name].size() != n) {
        expect(false, std::string(name) + ": expected an array of " + std::to_string(n));
        return;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const auto want = expected(static_cast<int>(i));
        const bool same = j[name][i].is_number() &&
                          j[name][i].get<decltype(want)>() == want;
        std::ostringstream what;
        what.precision(17);
        what << name << "[" << i << "] = " << j[name][i].dump() << ", expected " << want;
        expect(same, what.str());
      }
    };
    if (!j.is_object() || !j.contains("tick") || !j["tick"].is_number_unsigned()) {
      return "no tick";
    }
    const std::uint64_t k = j["tick"].get<std::uint64_t>();
    expect(j.value("type", "") == "stance::msg::RobotState", "type is not stance::msg::RobotState");
    expect(j.value("sim_time", -1.0) == SimTime(k), "sim_time");
    array("received_ns", 5, [k](int s) { return Received(k, s); });
    if (j.contains("published_ns") && j["published_ns"].is_array() &&
        j["published_ns"].size() == 5) {
      expect(j["published_ns"][0].get<std::int64_t>() > 0, "published_ns[0] is not a stamp");
      for (int s = 1; s < 5; ++s) {
        expect(j["published_ns"][s].get<std::int64_t>() == Published(k, s),
               "published_ns[" + std::to_string(s) + "]");
      }
    } else {
      expect(false, "published_ns: expected an array of 5");
    }
    array("instance", 5, [](int s) { return Instance(s); });
    expect(j.value("nq", 0u) == kNq, "nq");
    expect(j.value("nf", 0u) == kNf, "nf");
    expect(j.value("timing", 0u) == 1u, "timing");
    expect(j.value("step_status", 99u) == StepStatus(k), "step_status");
    array("p_WB", 3, [k](int i) { return PWB(k, i); });
    array("q_WB", 4, [](int i) { return QWB(i); });
    array("q", kNq, [k](int i) { return Q(k, i); });
    array("v", kNq + 6, [k](int i) { return V(k, i); });
    array("foot_force", 3 * kNf, [k](int i) { return FootForce(k, i); });
    array("foot_touching", kNf, [k](int f) { return Touching(k, f); });
    array("foot_slipping", kNf, [k](int f) { return Slipping(k, f); });
    return why.str();
  }
};

int Publish(const stance::bus::BusOptions& options, const std::string& topic_qos,
            const std::string& topic, double period_s, double max_seconds) {
  stance::bus::Signals signals;  // first: every thread inherits the blocked mask
  // The topic profiles (robot_state_writer, ...) come from the stance file;
  // the participant profile from options.qos_file (loaded by Bus).
  namespace dds = eprosima::fastdds::dds;
  if (!topic_qos.empty() && topic_qos != options.qos_file &&
      dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(topic_qos) !=
          eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw stance::bus::BusError(topic_qos + ": Fast DDS could not load this XML profiles file");
  }
  stance::bus::Bus bus(options);
  auto writer = bus.MakeWriter<stance::msg::RobotState>(topic);
  if (!writer) throw stance::bus::BusError("could not create the writer on " + topic);
  Log(LogLevel::kInfo, "publishing %s on domain %d with profile '%s' of %s, every %.3f s",
      topic.c_str(), options.domain, options.transport.c_str(), bus.qos_file().c_str(), period_s);

  stance::msg::RobotState sample;
  const std::int64_t start = stance::bus::NowNs();
  int matched = 0;
  std::uint64_t k = 0;
  for (;; ++k) {
    RobotStatePattern::Fill(k, sample);
    writer.Write(sample);
    if (const int m = writer.matched(); m != matched) {
      matched = m;
      Log(LogLevel::kInfo, "tick %llu: %d matched reader(s)", static_cast<unsigned long long>(k),
          matched);
    }
    if (signals.Wait(period_s) != 0) break;
    if (static_cast<double>(stance::bus::NowNs() - start) * 1e-9 > max_seconds) {
      Log(LogLevel::kWarn, "stopping after --max-seconds %.1f", max_seconds);
      break;
    }
  }
  Log(LogLevel::kInfo, "wrote ticks 0..%llu, %llu write failures",
      static_cast<unsigned long long>(k), static_cast<unsigned long long>(writer.failures()));
  return stance::bus::kExitOk;
}

int Check(const std::string& file, std::size_t min_samples) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open file");
  std::string line;
  std::size_t samples = 0, bad = 0, gaps = 0, lineno = 0;
  std::uint64_t first = 0, last = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    Json j = Json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      std::printf("%s:%zu: not JSON: %.200s\n", file.c_str(), lineno, line.c_str());
      ++bad;
      continue;
    }
    const std::string why = RobotStatePattern::Check(j);
    if (!why.empty()) {
      std::printf("%s:%zu: %s\n", file.c_str(), lineno, why.c_str());
      ++bad;
      continue;
    }
    const std::uint64_t k = j["tick"].get<std::uint64_t>();
    if (samples > 0 && k <= last) {
      std::printf("%s:%zu: tick %llu after tick %llu (not increasing)\n", file.c_str(), lineno,
                  static_cast<unsigned long long>(k), static_cast<unsigned long long>(last));
      ++bad;
      continue;
    }
    if (samples == 0) first = k;
    if (samples > 0 && k != last + 1) ++gaps;
    last = k;
    ++samples;
  }
  std::printf("{\"samples\":%zu,\"bad\":%zu,\"first_tick\":%llu,\"last_tick\":%llu,\"gaps\":%zu}\n",
              samples, bad, static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(last), gaps);
  if (bad > 0 || samples < min_samples) {
    std::printf("FAIL: %zu samples match the pattern (need %zu), %zu do not\n", samples,
                min_samples, bad);
    return stance::bus::kExitFailure;
  }
  return stance::bus::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fast DDS side of the Cyclone DDS interop test: publishes patterned RobotState "
               "samples, or checks what stance-cyclone-echo printed against the pattern."};
  app.require_subcommand(1);

  stance::bus::BusOptions options;
  options.transport = "udp_loopback";
  options.name = "stance/interop-publisher";
  std::string topic_qos = STANCE_DEFAULT_QOS_FILE;
  std::string topic = stance::bus::TopicOf<stance::msg::RobotState>::kDefaultTopic;
  double period_ms = 2.0, max_seconds = 30.0;
  auto* publish = app.add_subcommand("publish", "publish RobotState ticks 0, 1, ... until a signal");
  publish->add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  publish->add_option("--qos", options.qos_file, "Fast DDS XML file with the participant profile")
      ->required();
  publish->add_option("--transport", options.transport, "participant profile")
      ->capture_default_str();
  publish->add_option("--topic-qos", topic_qos, "Fast DDS XML file with the topic profiles")
      ->capture_default_str();
  publish->add_option("--topic", topic, "topic")->capture_default_str();
  publish->add_option("--period-ms", period_ms, "time between samples [ms]")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  publish->add_option("--max-seconds", max_seconds, "stop after this long at the latest")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  std::string file;
  std::size_t min_samples = 10;
  auto* check = app.add_subcommand("check", "check stance-cyclone-echo's JSON lines");
  check->add_option("file", file, "JSON lines")->required();
  check->add_option("--min", min_samples, "samples needed")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : stance::bus::kExitBadInput;
  }
  stance::bus::SetLogIdentity("interop-publisher", LogLevel::kInfo);
  return stance::bus::RunGuarded([&]() {
    if (*publish) return Publish(options, topic_qos, topic, period_ms * 1e-3, max_seconds);
    return Check(file, min_samples);
  });
}
