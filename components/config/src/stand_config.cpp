// JSON → StandConfig (docs/stand-config.md).
#include "stance/config/stand_config.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "stance/core/data_files.hpp"
#include "stance/core/json_text.hpp"

namespace stance::config {
namespace {

using Json = nlohmann::json;

/// Reads one JSON object, remembering which keys were used, so that unknown
/// keys (typos) are reported.
class Reader {
 public:
  Reader(const Json& object, std::string path, const std::string& source)
      : object_(object), path_(std::move(path)), source_(source) {
    if (!object_.is_object()) Fail("", "expected an object");
  }
  ~Reader() = default;

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    std::string where = path_;
    if (!key.empty()) where += (where.empty() ? "" : ".") + key;
    throw ConfigError(source_ + ": " + (where.empty() ? "" : where + ": ") + message);
  }
  bool Has(const std::string& key) {
    used_.insert(key);
    return object_.contains(key);
  }
  const Json& Get(const std::string& key) {
    used_.insert(key);
    if (!object_.contains(key)) Fail(key, "missing");
    return object_.at(key);
  }
  double Number(const std::string& key, double fallback, double min = -HUGE_VAL,
                double max = HUGE_VAL) {
    if (!Has(key)) return fallback;
    const Json& v = object_.at(key);
    if (!v.is_number()) Fail(key, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < min || x > max) {
      Fail(key, "must be in [" + Format(min) + ", " + Format(max) + "], got " + Format(x));
    }
    return x;
  }
  bool Bool(const std::string& key, bool fallback) {
    if (!Has(key)) return fallback;
    if (!object_.at(key).is_boolean()) Fail(key, "expected true or false");
    return object_.at(key).get<bool>();
  }
  std::string String(const std::string& key) {
    const Json& v = Get(key);
    if (!v.is_string()) Fail(key, "expected a string");
    return v.get<std::string>();
  }
  Reader Object(const std::string& key) { return Reader(Get(key), Child(key), source_); }
  std::string Child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const std::string& source() const { return source_; }
  /// Throws on keys that were never asked for.
  void Done() const {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      if (used_.count(it.key()) == 0) Fail(it.key(), "unknown key");
    }
  }

 private:
  static std::string Format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }
  const Json& object_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

Vector3 ReadVector3(Reader& r, const std::string& key, const Vector3& fallback) {
  if (!r.Has(key)) return fallback;
  const Json& v = r.Get(key);
  if (!v.is_array() || v.size() != 3) r.Fail(key, "expected [x, y, z]");
  Vector3 out;
  for (int i = 0; i < 3; ++i) {
    if (!v[static_cast<std::size_t>(i)].is_number()) r.Fail(key, "expected numbers");
    out[i] = v[static_cast<std::size_t>(i)].get<double>();
  }
  return out;
}

void ReadFeet(Reader r, StandConfig& c) {
  if (r.Has("links")) {
    const Json& links = r.Get("links");
    if (!links.is_array()) r.Fail("links", "expected an array of link names");
    for (const Json& l : links) {
      if (!l.is_string()) r.Fail("links", "expected link names (strings)");
      c.feet.links.push_back(l.get<std::string>());
    }
  }
  c.feet.radius = r.Number("radius", 0.0, 0.0, 1.0);
  if (r.Has("centre")) c.feet.centre = ReadVector3(r, "centre", Vector3::Zero());
  r.Done();
}

/// `path` against the config's directory, unless it is absolute.
std::string Resolve(const std::string& path, const std::string& base_dir) {
  return (!path.empty() && path[0] == '/') || base_dir.empty() ? path : base_dir + "/" + path;
}

void ReadStanding(Reader r, StandConfig& c, const std::string& base_dir) {
  if (r.Has("joint_angles")) {
    Reader angles = r.Object("joint_angles");
    const Json& j = r.Get("joint_angles");
    for (auto it = j.begin(); it != j.end(); ++it) {
      c.joint_angles[it.key()] = angles.Number(it.key(), 0.0);
    }
    angles.Done();
  }
  if (r.Has("base_height")) c.base_height = r.Number("base_height", 0.0, 0.0, 100.0);
  if (r.Has("srdf")) c.srdf_path = Resolve(r.String("srdf"), base_dir);
  if (r.Has("group_state")) c.group_state = r.String("group_state");
  r.Done();
}

void ReadModelImport(Reader r, StandConfig& c) {
  if (r.Has("inertia_policy")) {
    const std::string policy = r.String("inertia_policy");
    if (!model::ParseInertiaPolicy(policy, &c.inertia_policy)) {
      r.Fail("inertia_policy", "expected \"repair\" or \"strict\", got \"" + policy + "\"");
    }
  }
  c.max_repair_change = r.Number("max_repair_change", c.max_repair_change, 0.0);
  r.Done();
}

void ReadMotion(Reader r, StandConfig& c) {
  const std::string type = r.String("type");
  if (type == "stand") {
    c.motion = MotionType::kStand;
  } else if (type == "sway") {
    c.motion = MotionType::kSway;
    c.sway.amplitude = r.Number("amplitude", c.sway.amplitude, 1e-6, 1.0);
    c.sway.frequency = r.Number("frequency", c.sway.frequency, 0.0, 100.0);
    c.sway.ramp = r.Number("ramp", c.sway.ramp, 0.0, 1e6);
    c.sway.direction = ReadVector3(r, "direction", c.sway.direction);
  } else if (type == "crawl" || type == "trot") {
    const bool crawl = type == "crawl";
    SetMotionType(crawl ? MotionType::kCrawl : MotionType::kTrot, c);
    MotionCommand& w = c.walk;
    estimator::GaitParameters& g = c.gait;
    w.forward_speed = r.Number("speed", w.forward_speed, -g.max_speed, g.max_speed);
    w.lateral_speed = r.Number("lateral_speed", 0.0, -g.max_speed, g.max_speed);
    w.yaw_rate = r.Number("yaw_rate", 0.0, -g.max_yaw_rate, g.max_yaw_rate);
    w.base_height = r.Number("base_height", 0.0, 0.0, 10.0);
    c.walk_start = r.Number("start", c.walk_start, 0.0, 1e6);
    estimator::GaitTiming& timing = crawl ? g.crawl : g.trot;
    timing.period = r.Number("period", timing.period, 0.05, 100.0);
    timing.duty = r.Number("duty", timing.duty, crawl ? 0.76 : 0.05, 0.99);
    g.step_height = r.Number("step_height", g.step_height, 0.0, 1.0);
    g.max_acceleration = r.Number("max_acceleration", g.max_acceleration, 1e-3, 100.0);
    g.max_lead = r.Number("max_lead", g.max_lead, 1e-4, 1.0);
    g.placement_gain = r.Number("placement_gain", g.placement_gain, 0.0, 10.0);
    g.crawl_shift = r.Number("crawl_shift", g.crawl_shift, 0.0, 1.0);
    c.walk_base_gains.kp = r.Number("base_kp", c.walk_base_gains.kp, 0.0);
    c.walk_base_gains.kd = r.Number("base_kd", c.walk_base_gains.kd, 0.0);
  } else {
    r.Fail("type", "expected \"stand\", \"sway\", \"crawl\" or \"trot\", got \"" + type + "\"");
  }
  r.Done();
}

void ReadControl(Reader r, StandConfig& c) {
  c.h = r.Number("h", c.h, 1e-5, 0.1);
  c.gains.kp = r.Number("kp", c.gains.kp, 0.0);
  c.gains.kd = r.Number("kd", c.gains.kd, 0.0);
  c.phase2 = r.Bool("phase2", c.phase2);
  if (r.Has("max_horizontal_acceleration")) {
    c.max_horizontal_acceleration = r.Number("max_horizontal_acceleration", 0.0, 0.0, 1e6);
  }
  if (r.Has("phase1_objective")) {
    const std::string name = r.String("phase1_objective");
    const auto& names = contact::Phase1ObjectiveNames();
    const auto it = names.find(name);
    if (it == names.end()) {
      r.Fail("phase1_objective", "expected \"tracking\" or \"paper\", got \"" + name + "\"");
    }
    c.phase1_objective = it->second;
  }
  if (r.Has("contact_detection")) {
    Reader d = r.Object("contact_detection");
    estimator::ContactDetection& cd = c.detection;
    cd.activate_gap = d.Number("activate_gap", cd.activate_gap);
    cd.release_gap = d.Number("release_gap", cd.release_gap, cd.activate_gap);
    cd.max_approach_speed = d.Number("max_approach_speed", cd.max_approach_speed, 0.0);
    cd.max_activate_speed = d.Number("max_activate_speed", cd.max_activate_speed, 0.0);
    cd.release_speed = d.Number("release_speed", cd.release_speed, 0.0);
    d.Done();
  }
  r.Done();
}

void ReadSimulator(Reader r, StandConfig& c) {
  sim::SimulatorParameters& s = c.simulator;
  s.substeps = static_cast<int>(r.Number("substeps", s.substeps, 1, 1000));
  s.contact.modulus = r.Number("modulus", s.contact.modulus, 1.0);
  s.contact.damping = r.Number("damping", s.contact.damping, 0.0);
  s.contact.tangential_stiffness =
      r.Number("tangential_stiffness", s.contact.tangential_stiffness, 1.0);
  s.contact.tangential_damping = r.Number("tangential_damping", s.contact.tangential_damping, 0.0);
  s.joint_damping = r.Number("joint_damping", s.joint_damping, 0.0);
  s.joint_limit_stops = r.Bool("joint_limit_stops", s.joint_limit_stops);
  r.Done();
}

void ReadCriteria(Reader r, StandConfig& c) {
  Criteria& k = c.criteria;
  k.height = r.Number("height", k.height, 0.0);
  k.tilt_deg = r.Number("tilt_deg", k.tilt_deg, 0.0, 180.0);
  k.slip = r.Number("slip", k.slip, 0.0);
  k.slip_window = r.Number("slip_window", k.slip_window, 0.0);
  k.settle = r.Number("settle", k.settle, 0.0);
  k.fall_height = r.Number("fall_height", k.fall_height, 0.0);
  k.fall_tilt_deg = r.Number("fall_tilt_deg", k.fall_tilt_deg, 0.0, 180.0);
  k.speed_tolerance = r.Number("speed_tolerance", k.speed_tolerance, 0.0);
  k.heading_drift_deg = r.Number("heading_drift_deg", k.heading_drift_deg, 0.0, 180.0);
  r.Done();
}

}  // namespace

bool Walks(MotionType type) { return type == MotionType::kCrawl || type == MotionType::kTrot; }

void SetMotionType(MotionType type, StandConfig& c) {
  const bool was_walking = Walks(c.motion);
  const bool changed = type != c.motion;
  c.motion = type;
  if (!Walks(type)) return;
  const bool crawl = type == MotionType::kCrawl;
  c.walk.gait = crawl ? Gait::kCrawl : Gait::kTrot;
  if (changed) c.walk.forward_speed = crawl ? 0.1 : 0.3;
  if (!was_walking) {
    // A walking robot's stance criteria (a later "criteria" object overrides).
    c.criteria.tilt_deg = 5.0;
    c.criteria.slip = 0.005;
    c.criteria.height = 0.02;
  }
}

const std::map<std::string, MotionType>& MotionTypeNames() {
  static const std::map<std::string, MotionType> names{{"stand", MotionType::kStand},
                                                       {"sway", MotionType::kSway},
                                                       {"crawl", MotionType::kCrawl},
                                                       {"trot", MotionType::kTrot}};
  return names;
}

const char* ToString(MotionType type) {
  switch (type) {
    case MotionType::kStand:
      return "stand";
    case MotionType::kSway:
      return "sway";
    case MotionType::kCrawl:
      return "crawl";
    case MotionType::kTrot:
      return "trot";
  }
  return "unknown";
}

StandConfig ParseStandConfig(const std::string& json_text, const std::string& source,
                             const std::string& base_dir) {
  Json json;
  std::string error;
  if (!ParseJsonText(json_text, json, error)) {
    throw ConfigError(source + ": not valid JSON: " + error);
  }
  StandConfig c;
  c.source = source;
  Reader r(json, "", source);
  const std::string model = r.String("model");
  c.model_path = Resolve(model, base_dir);
  if (r.Has("model_import")) ReadModelImport(r.Object("model_import"), c);
  if (r.Has("feet")) ReadFeet(r.Object("feet"), c);
  if (r.Has("standing")) ReadStanding(r.Object("standing"), c, base_dir);
  if (r.Has("ground")) {
    Reader g = r.Object("ground");
    c.mu = g.Number("friction", c.mu, 0.0, 10.0);
    g.Done();
  }
  c.duration = r.Number("duration", c.duration, 0.0, 1e6);
  c.drop_height = r.Number("drop_height", c.drop_height, 0.0, 10.0);
  if (r.Has("motion")) ReadMotion(r.Object("motion"), c);
  if (r.Has("control")) ReadControl(r.Object("control"), c);
  if (r.Has("simulator")) ReadSimulator(r.Object("simulator"), c);
  if (r.Has("criteria")) ReadCriteria(r.Object("criteria"), c);
  r.Done();
  c.simulator.h = c.h;
  c.simulator.contact.mu = c.mu;
  return c;
}

StandConfig LoadStandConfigFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ConfigError(path + ": cannot open the file");
  std::ostringstream text;
  text << file.rdbuf();
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseStandConfig(text.str(), path, dir);
}

StandConfig DefaultStandConfig(const std::string& urdf_path) {
  StandConfig c = ParseStandConfig(Json{{"model", urdf_path}}.dump(), urdf_path, "");
  c.source = "defaults for " + urdf_path;
  return c;
}

std::string DefaultConfigPath() { return DataFile("robots/quadruped.json"); }

}  // namespace stance::config
