#include "testbed/testbed_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace mint::testbed {
namespace {

namespace fs = std::filesystem;

// std::filesystem's queries throw on a name the system refuses (too long,
// ...) with a message that names no testbed file: such a file is one that
// is not there, and the caller says which key named it.
bool file_exists(const fs::path& p) {
  std::error_code ignored;
  return fs::exists(p, ignored);
}
bool regular_file_exists(const fs::path& p) {
  std::error_code ignored;
  return fs::is_regular_file(p, ignored);
}

std::string resolve(const fs::path& base_dir, const std::string& p) {
  if (p.empty() || p.rfind("builtin:", 0) == 0 || fs::path(p).is_absolute() || p.rfind("/dev/", 0) == 0) return p;
  return (base_dir / p).lexically_normal().string();
}

// Every error names the file, the line and the field.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    std::ostringstream msg;
    msg << file_;
    if (at.IsDefined() && at.Mark().line >= 0) msg << ":" << at.Mark().line + 1;
    msg << ": " << what;
    throw TestbedError(msg.str());
  }

  // A key the file does not have: yaml-cpp's node for it is invalid and
  // throws (without the file) from any question but IsDefined().
  void present(const YAML::Node& node, const std::string& field) const {
    if (!node.IsDefined()) fail(node, field + " is missing");
  }

  double number(const YAML::Node& node, const std::string& field) const {
    present(node, field);
    if (!node.IsScalar()) fail(node, field + " must be a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(node, field + " must be a finite number, not '" + node.Scalar() + "'");
      return v;
    } catch (const YAML::BadConversion&) {
      fail(node, field + " must be a number, not '" + node.Scalar() + "'");
    }
  }

  double positive(const YAML::Node& node, const std::string& field) const {
    const double v = number(node, field);
    if (v <= 0) fail(node, field + " must be positive, not " + node.Scalar());
    return v;
  }

  // A whole number in [lo, hi]: a double out of an int's range must never
  // reach a cast (undefined behaviour, and a nonsense value if it survived).
  long long integer(const YAML::Node& node, const std::string& field, long long lo, long long hi) const {
    present(node, field);
    const double v = number(node, field);
    if (v != std::floor(v)) fail(node, field + " must be a whole number, not " + node.Scalar());
    if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(node,
           field + " must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", not " + node.Scalar());
    return static_cast<long long>(v);
  }

  // A mapping where one is needed (`arena: 5` is no arena).
  const YAML::Node& mapping(const YAML::Node& node, const std::string& field, const std::string& shape) const {
    present(node, field);
    if (!node.IsMap())
      fail(node, field + " must be a mapping " + shape + (node.IsScalar() ? ", not " + node.Scalar() : ""));
    return node;
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    present(node, field);
    if (!node.IsScalar() || node.Scalar().empty()) fail(node, field + " must be a non-empty string");
    return node.Scalar();
  }

  Point2 point(const YAML::Node& node, const std::string& field) const {
    present(node, field);
    if (!node.IsSequence() || node.size() != 2) fail(node, field + " must be a pair [x, y]");
    return {number(node[0], field + "[0]"), number(node[1], field + "[1]")};
  }

  void only_keys(const YAML::Node& map, const std::set<std::string>& known, const std::string& where) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (!known.count(key)) fail(kv.first, "unknown field '" + key + "' in " + where);
    }
  }

  // A ZeroMQ endpoint a client connects to: tcp://HOST:PORT or ipc://PATH.
  std::string endpoint(const YAML::Node& node, const std::string& field) const {
    present(node, field);
    const std::string e = text(node, field);
    const bool tcp = e.rfind("tcp://", 0) == 0, ipc = e.rfind("ipc://", 0) == 0;
    if ((!tcp && !ipc) || e.size() <= 6)
      fail(node, field + " must be a tcp://HOST:PORT or ipc://PATH endpoint, not " + e);
    const size_t colon = e.rfind(':');  // "tcp:" itself when no port is given
    const std::string port = e.substr(colon + 1);
    if (tcp && (colon < 6 || port.empty() || port.find_first_not_of("0123456789") != std::string::npos))
      fail(node, field + " " + e + " needs a port (tcp://HOST:PORT)");
    return e;
  }

  // The CURVE public key of `who`'s `field` server at `endpoint` (read
  // from key_node's file, resolved against dir into *key_file), or empty;
  // off loopback it is required (the servers refuse to serve unencrypted).
  std::string curve_key(const std::string& who, const std::string& field, const YAML::Node& endpoint_node,
                        const std::string& endpoint, const YAML::Node& key_node, const fs::path& dir,
                        std::string* key_file) const {
    const std::string key_field = field + "_public_key";
    std::string z85;
    if (key_node) {
      if (endpoint.empty()) fail(key_node, who + " has a " + key_field + " but no " + field);
      *key_file = resolve(dir, text(key_node, who + " " + key_field));
      try {
        z85 = zmqlink::read_curve_key(*key_file);
      } catch (const std::exception& e) {
        fail(key_node, who + " " + key_field + ": " + e.what());
      }
    }
    if (!endpoint.empty() && z85.empty() && !zmqlink::is_loopback_endpoint(endpoint))
      fail(endpoint_node,
           who + " " + field + " " + endpoint + " is not on this machine; it requires CURVE: give its " + key_field);
    return z85;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// Large enough for any camera; small enough that width * height fits an int.
constexpr long long kMaxImageSidePx = 16384;
// Room between two robots' bodies at their starts (inches).
constexpr double kStartMarginIn = 1.0;

// A calibration file written by `mint calibrate` names its camera
// (`camera: ID`): one made for another camera would place this one's robots
// wherever that one looked. Checked when the file is there to read.
void check_calibration_camera(const Reader& r, const YAML::Node& at, const CameraConfig& c) {
  if (!regular_file_exists(c.calibration_file)) return;
  YAML::Node calib;
  try {
    calib = YAML::LoadFile(c.calibration_file);
  } catch (const YAML::Exception& e) {
    r.fail(at, "camera " + c.id + " calibration " + c.calibration_file + " is not readable YAML: " + e.what());
  }
  if (!calib.IsMap() || !calib["camera"]) return;
  const YAML::Node& id = calib["camera"];
  if (!id.IsScalar() || id.Scalar() != c.id)
    r.fail(at, "camera " + c.id + " calibration " + c.calibration_file + " is for camera " +
                   (id.IsScalar() ? id.Scalar() : std::string("(not a name)")) + " (its line " +
                   std::to_string(id.Mark().line + 1) + "), not " + c.id);
}

CameraConfig parse_camera(const Reader& r, const YAML::Node& n, const fs::path& dir, const TestbedConfig& tb) {
  if (!n.IsMap()) r.fail(n, "each camera must be a mapping");
  r.only_keys(n,
              {"id", "source", "size", "center_in", "px_per_in", "yaw_deg", "tilt_deg", "calibration", "homography",
               "server", "server_public_key"},
              "a camera");
  CameraConfig c;
  c.line = n.Mark().line + 1;
  c.id = r.text(n["id"], "camera id");
  if (n["source"]) c.source = r.text(n["source"], "camera " + c.id + " source");
  if (c.source != "virtual" && c.source.rfind("/dev/", 0) != 0) c.source = resolve(dir, c.source);
  if (n["size"]) {
    const auto& s = n["size"];
    if (!s.IsSequence() || s.size() != 2) r.fail(s, "camera " + c.id + " size must be [width, height]");
    c.width_px = static_cast<int>(r.integer(s[0], "camera " + c.id + " width", 1, kMaxImageSidePx));
    c.height_px = static_cast<int>(r.integer(s[1], "camera " + c.id + " height", 1, kMaxImageSidePx));
  }
  c.center_in = n["center_in"] ? r.point(n["center_in"], "camera " + c.id + " center_in")
                               : Point2{tb.width_in / 2, tb.height_in / 2};
  if (n["px_per_in"]) c.px_per_in = r.positive(n["px_per_in"], "camera " + c.id + " px_per_in");
  if (n["yaw_deg"]) c.yaw_deg = r.number(n["yaw_deg"], "camera " + c.id + " yaw_deg");
  if (n["tilt_deg"]) c.tilt_deg = r.number(n["tilt_deg"], "camera " + c.id + " tilt_deg");
  if (n["calibration"]) {
    c.calibration_file = resolve(dir, r.text(n["calibration"], "camera " + c.id + " calibration"));
    check_calibration_camera(r, n["calibration"], c);
  }
  if (n["homography"]) {
    const auto& h = n["homography"];
    if (!h.IsSequence() || h.size() != 9)
      r.fail(h, "camera " + c.id + " homography must list 9 numbers (row-major 3x3)");
    std::array<double, 9> m{};
    for (size_t i = 0; i < 9; ++i) m[i] = r.number(h[i], "camera " + c.id + " homography");
    c.homography = m;
  }
  if (c.source != "virtual" && c.calibration_file.empty() && !c.homography)
    r.fail(n, "camera " + c.id + " is a real camera (" + c.source +
                  ") and needs a calibration file or homography (run ./mint calibrate)");
  if (n["server"]) c.server = r.endpoint(n["server"], "camera " + c.id + " server");
  c.server_public_z85 = r.curve_key("camera " + c.id, "server", n["server"], c.server, n["server_public_key"], dir,
                                    &c.server_public_key_file);
  return c;
}

// A robot's odometry calibration: each figure within 10 % of nominal.
void parse_odometry(const Reader& r, const YAML::Node& o, const std::string& who, RobotConfig& rc) {
  r.mapping(o, who + " odometry", "{left_scale, right_scale, wheelbase_mm}");
  r.only_keys(o, {"left_scale", "right_scale", "wheelbase_mm"}, who + " odometry");
  const auto scale = [&](const char* field, double& value) {
    if (!o[field]) return;
    value = r.positive(o[field], who + " odometry " + field);
    if (std::fabs(value - 1.0) > 0.1) r.fail(o[field], who + " odometry " + field + " must be within 10 % of 1");
  };
  scale("left_scale", rc.odometry.left_scale);
  scale("right_scale", rc.odometry.right_scale);
  if (o["wheelbase_mm"]) {
    rc.odometry.wheelbase_mm = r.positive(o["wheelbase_mm"], who + " odometry wheelbase_mm");
    const double nominal = nominal_wheelbase_mm(rc.protocol);
    if (std::fabs(rc.odometry.wheelbase_mm / nominal - 1.0) > 0.1)
      r.fail(o["wheelbase_mm"], who + " odometry wheelbase_mm must be within 10 % of the nominal " +
                                    std::to_string(static_cast<int>(nominal)) + " mm");
  }
  if (!rc.noded.empty())
    r.fail(
        o,
        who + " has a noded: its odometry calibration is the noded's (mint-noded --odometry), not the testbed file's");
}

// A robot's radio daemon (hybrid experiments).
RobotConfig::Radio parse_radio(const Reader& r, const YAML::Node& radio, const std::string& who, const fs::path& dir) {
  if (!radio.IsMap()) r.fail(radio, who + " radio must be a mapping {daemon: ENDPOINT, interface: IF}");
  r.only_keys(radio, {"daemon", "interface", "daemon_public_key"}, who + " radio");
  RobotConfig::Radio rr;
  rr.daemon = r.endpoint(radio["daemon"], who + " radio daemon");
  rr.interface = r.text(radio["interface"], who + " radio interface");
  rr.daemon_public_z85 = r.curve_key(who + " radio", "daemon", radio["daemon"], rr.daemon, radio["daemon_public_key"],
                                     dir, &rr.daemon_public_key_file);
  return rr;
}

RobotConfig parse_robot(const Reader& r, const YAML::Node& n, const fs::path& dir, const TestbedConfig& tb) {
  if (!n.IsMap()) r.fail(n, "each robot must be a mapping");
  r.only_keys(n,
              {"id", "tag", "tag_in", "radius_in", "link", "protocol", "baud", "start", "max_speed_mm_s", "noded",
               "noded_public_key", "odometry", "radio"},
              "a robot");
  RobotConfig rc;
  rc.line = n.Mark().line + 1;
  if (!n["id"]) r.fail(n, "a robot needs an id");
  rc.id = r.text(n["id"], "robot id");
  const std::string who = "robot " + rc.id;
  rc.tag = n["tag"] ? r.text(n["tag"], who + " tag") : "builtin:" + std::to_string(tb.robots.size());
  rc.tag_file = resolve(dir, rc.tag);
  if (rc.tag.rfind("builtin:", 0) != 0 && !file_exists(rc.tag_file))
    r.fail(n["tag"], who + " tag image " + rc.tag_file + " does not exist");
  if (n["tag_in"]) rc.tag_in = r.positive(n["tag_in"], who + " tag_in");
  if (n["radius_in"]) rc.radius_in = r.positive(n["radius_in"], who + " radius_in");
  if (n["link"]) {
    const std::string link = r.text(n["link"], who + " link");
    if (link != "virtual") {
      rc.link = LinkKind::Serial;
      rc.serial_device = link;
    }
  }
  if (n["noded"]) {
    rc.noded = r.endpoint(n["noded"], who + " noded");
    if (n["link"]) r.fail(n["link"], who + " has a noded: its link is the noded's (--robot), not the testbed file's");
    if (n["baud"]) r.fail(n["baud"], who + " has a noded: its baud is the noded's (--baud), not the testbed file's");
  }
  rc.noded_public_z85 =
      r.curve_key(who, "noded", n["noded"], rc.noded, n["noded_public_key"], dir, &rc.noded_public_key_file);
  if (n["protocol"]) {
    try {
      rc.protocol = parse_protocol(r.text(n["protocol"], who + " protocol"));
    } catch (const std::invalid_argument&) {
      r.fail(n["protocol"], who + " protocol must be sci or oi, not " + n["protocol"].Scalar());
    }
  }
  if (n["baud"]) rc.baud = static_cast<int>(r.integer(n["baud"], who + " baud", 1, 4000000));
  if (n["max_speed_mm_s"]) {
    rc.max_speed_mm_s = r.positive(n["max_speed_mm_s"], who + " max_speed_mm_s");
    if (rc.max_speed_mm_s > 500) r.fail(n["max_speed_mm_s"], who + " max_speed_mm_s exceeds the Roomba's 500 mm/s");
  }
  if (const auto& o = n["odometry"]) parse_odometry(r, o, who, rc);
  if (const auto& radio = n["radio"]) rc.radio = parse_radio(r, radio, who, dir);
  if (n["start"]) {
    rc.start_given = true;
    const auto& s = n["start"];
    if (!s.IsSequence() || (s.size() != 2 && s.size() != 3))
      r.fail(s, who + " start must be [x_in, y_in] or [x_in, y_in, heading_deg]");
    rc.start = {r.number(s[0], who + " start x"), r.number(s[1], who + " start y"),
                s.size() == 3 ? r.number(s[2], who + " start heading") * kPi / 180.0 : 0.0};
    if (rc.start.x < rc.radius_in || rc.start.x > tb.width_in - rc.radius_in || rc.start.y < rc.radius_in ||
        rc.start.y > tb.height_in - rc.radius_in)
      r.fail(s, who + " start is outside the arena (the robot's body must fit inside)");
    for (const auto& ob : tb.obstacles)
      if (inside(ob, {rc.start.x, rc.start.y})) r.fail(s, who + " starts inside an obstacle");
  } else if (rc.link == LinkKind::Virtual && rc.noded.empty()) {
    r.fail(n, who + " is virtual and needs a start position [x_in, y_in, heading_deg]");
  }
  return rc;
}

// Before anything moves: robots whose bodies overlap at their starts would
// collide at t = 0, and one noded (or one serial device) drives one robot.
void check_robots_apart(const Reader& r, const YAML::Node& robots, const TestbedConfig& tb) {
  for (size_t i = 0; i < tb.robots.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const RobotConfig &a = tb.robots[j], &b = tb.robots[i];
      if (!b.noded.empty() && b.noded == a.noded)
        r.fail(robots[i]["noded"], "robot " + b.id + " and robot " + a.id + " (line " + std::to_string(a.line) +
                                       ") are on one noded " + b.noded + ": a noded drives one robot");
      if (b.link == LinkKind::Serial && a.link == LinkKind::Serial && b.serial_device == a.serial_device)
        r.fail(robots[i]["link"], "robot " + b.id + " and robot " + a.id + " (line " + std::to_string(a.line) +
                                      ") share the serial link " + b.serial_device);
      if (!a.start_given || !b.start_given) continue;
      const double apart = std::hypot(b.start.x - a.start.x, b.start.y - a.start.y);
      const double needed = a.radius_in + b.radius_in + kStartMarginIn;
      if (apart < needed) {
        std::ostringstream msg;
        msg << "robot " << b.id << " starts " << apart << " in from robot " << a.id << " (line " << a.line
            << "): their bodies need " << needed << " in (two radii and " << kStartMarginIn << " in)";
        r.fail(robots[i]["start"], msg.str());
      }
    }
}

}  // namespace

const char* pose_source_name(PoseSource p) {
  switch (p) {
    case PoseSource::Sift:
      return "sift";
    case PoseSource::Model:
      return "model";
    case PoseSource::GroundTruth:
      return "ground-truth";
  }
  return "sift";
}

PoseSource parse_pose_source(const std::string& text) {
  for (PoseSource p : {PoseSource::Sift, PoseSource::Model, PoseSource::GroundTruth})
    if (text == pose_source_name(p)) return p;
  throw std::invalid_argument("unknown pose_source '" + text + "' (expected sift, model or ground-truth)");
}

bool TestbedConfig::has_real_cameras() const {
  return std::any_of(cameras.begin(), cameras.end(), [](const CameraConfig& c) { return c.source != "virtual"; });
}

const RobotConfig* TestbedConfig::find_robot(const std::string& id) const {
  for (const auto& r : robots)
    if (r.id == id) return &r;
  return nullptr;
}

namespace {

// The steps of load_testbed, in the order the file is checked (the first
// error found is the one reported).

YAML::Node read_root(const Reader& r) {
  const std::string& file = r.file();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    std::ostringstream msg;
    msg << file << ":" << e.mark.line + 1 << ": malformed YAML: " << e.msg;
    throw TestbedError(msg.str());
  } catch (const YAML::Exception& e) {
    throw TestbedError(file + ": cannot read: " + e.what());
  }
  if (!root.IsMap())
    throw TestbedError(file + ": a testbed file is a YAML mapping (arena, scale, cameras, robots, ...)");
  r.only_keys(root,
              {"arena", "scale", "cycle_ms", "default_speed_mm_s", "cameras", "robots", "obstacles", "agent",
               "agent_public_key", "client_keys", "pose_source", "error_model", "seed", "camera_server_timeout_ms",
               "noded_timeout_ms", "markers"},
              "the testbed file");
  return root;
}

void parse_arena(const Reader& r, const YAML::Node& root, TestbedConfig& tb) {
  const auto& arena = root["arena"];
  if (!arena) r.fail(root, "missing 'arena: {width_in, height_in}'");
  r.mapping(arena, "arena", "{width_in, height_in}");
  r.only_keys(arena, {"width_in", "height_in"}, "arena");
  tb.width_in = r.positive(arena["width_in"], "arena width_in");
  tb.height_in = r.positive(arena["height_in"], "arena height_in");
}

void parse_scale(const Reader& r, const YAML::Node& s, TestbedConfig& tb) {
  r.mapping(s, "scale", "{sim_m_per_arena_in, origin_sim_m} or {fit_field_m}");
  r.only_keys(s, {"sim_m_per_arena_in", "origin_sim_m", "fit_field_m"}, "scale");
  if (s["fit_field_m"]) {
    if (s["sim_m_per_arena_in"] || s["origin_sim_m"])
      r.fail(s, "scale fit_field_m replaces sim_m_per_arena_in and origin_sim_m: give one or the other");
    const Point2 field = r.point(s["fit_field_m"], "scale fit_field_m");
    if (!(field.x > 0 && field.y > 0)) r.fail(s["fit_field_m"], "scale fit_field_m needs a positive width and height");
    tb.scale.fit_field_m = field;
  }
  if (s["sim_m_per_arena_in"])
    tb.scale.sim_m_per_arena_in = r.positive(s["sim_m_per_arena_in"], "scale sim_m_per_arena_in");
  if (s["origin_sim_m"]) tb.scale.origin_sim_m = r.point(s["origin_sim_m"], "scale origin_sim_m");
}

// cycle_ms and default_speed_mm_s.
void parse_pace(const Reader& r, const YAML::Node& root, TestbedConfig& tb) {
  if (root["cycle_ms"]) {
    tb.cycle_s = r.positive(root["cycle_ms"], "cycle_ms") / 1000.0;
    if (tb.cycle_s < 0.005 || tb.cycle_s > 1.0) r.fail(root["cycle_ms"], "cycle_ms must be between 5 and 1000");
  }
  if (root["default_speed_mm_s"]) {
    tb.default_speed_mm_s = r.positive(root["default_speed_mm_s"], "default_speed_mm_s");
    if (tb.default_speed_mm_s > 500)
      r.fail(root["default_speed_mm_s"], "default_speed_mm_s exceeds the Roomba's 500 mm/s");
  }
}

void parse_obstacles(const Reader& r, const YAML::Node& obs, TestbedConfig& tb) {
  if (!obs.IsSequence()) r.fail(obs, "obstacles must be a list of {polygon_in: [[x, y], ...]}");
  for (const auto& o : obs) {
    r.mapping(o, "an obstacle", "{polygon_in: [[x, y], ...]}");
    r.only_keys(o, {"polygon_in"}, "an obstacle");
    const auto& poly = o["polygon_in"];
    if (!poly.IsSequence() || poly.size() < 3) r.fail(o, "an obstacle polygon_in needs at least 3 points");
    Polygon p;
    for (const auto& pt : poly) p.push_back(r.point(pt, "obstacle point"));
    tb.obstacles.push_back(p);
  }
}

void parse_cameras(const Reader& r, const YAML::Node& cams, const fs::path& dir, TestbedConfig& tb) {
  if (!cams.IsSequence()) r.fail(cams, "cameras must be a list");
  std::set<std::string> ids;
  for (const auto& c : cams) {
    tb.cameras.push_back(parse_camera(r, c, dir, tb));
    if (!ids.insert(tb.cameras.back().id).second) r.fail(c, "camera id " + tb.cameras.back().id + " is used twice");
  }
}

void parse_robots(const Reader& r, const YAML::Node& root, const fs::path& dir, TestbedConfig& tb) {
  const auto& robots = root["robots"];
  if (!robots || !robots.IsSequence() || robots.size() == 0) r.fail(root, "the testbed needs a non-empty 'robots' list");
  for (const auto& rb : robots) {
    RobotConfig rc = parse_robot(r, rb, dir, tb);
    if (tb.find_robot(rc.id)) r.fail(rb, "robot id " + rc.id + " is used twice");
    tb.robots.push_back(rc);
  }
  check_robots_apart(r, robots, tb);
}

// agent, agent_public_key and client_keys: where the agent runs and the
// CURVE keys to reach it.
void parse_agent(const Reader& r, const YAML::Node& root, const fs::path& dir, TestbedConfig& tb) {
  if (root["agent"]) {
    if (r.text(root["agent"], "agent") != "embedded") {
      tb.agent = AgentKind::Remote;
      tb.agent_endpoint = r.endpoint(root["agent"], "agent (embedded, or a running mint-agent's)");
    }
  }
  tb.agent_public_z85 = r.curve_key("the testbed", "agent", root["agent"], tb.agent_endpoint,
                                    root["agent_public_key"], dir, &tb.agent_public_key_file);
  if (root["client_keys"]) {
    tb.client_keys_dir = resolve(dir, r.text(root["client_keys"], "client_keys"));
    try {
      tb.client_keys = zmqlink::read_curve_keypair(tb.client_keys_dir, "client");
    } catch (const std::exception& e) {
      r.fail(root["client_keys"], std::string("client_keys: ") + e.what());
    }
  }
}

// pose_source and its error_model; the kinematic model drives no noded.
void parse_fidelity(const Reader& r, const YAML::Node& root, const fs::path& dir, TestbedConfig& tb) {
  if (root["pose_source"]) {
    const std::string text = r.text(root["pose_source"], "pose_source");
    try {
      tb.pose_source = parse_pose_source(text);
    } catch (const std::invalid_argument&) {
      r.fail(root["pose_source"], "pose_source must be sift, model or ground-truth, not " + text);
    }
  }
  if (const auto& m = root["error_model"]) {
    if (tb.pose_source != PoseSource::Model)
      r.fail(m, std::string("error_model is the file of pose_source: model, and pose_source is ") +
                    pose_source_name(tb.pose_source));
    tb.error_model_file = resolve(dir, r.text(m, "error_model"));
    if (!regular_file_exists(tb.error_model_file))
      r.fail(m, "error_model " + tb.error_model_file +
                    " does not exist (make one with ./mint bench tracking "
                    "--write-error-model FILE)");
    tb.error_model_line = m.Mark().line + 1;
  }
  if (const auto& m = root["markers"]) {
    tb.markers_file = resolve(dir, r.text(m, "markers"));
    if (!fs::is_regular_file(tb.markers_file))
      r.fail(m, "markers " + tb.markers_file +
                    " does not exist (the floor markers' layout, as given to mint-calibrate --markers)");
    tb.markers_line = m.Mark().line + 1;
  }
  // The kinematic model moves its robots without drivers: a noded would sit there unused.
  if (tb.pose_source == PoseSource::GroundTruth)
    for (size_t i = 0; i < tb.robots.size(); ++i)
      if (!tb.robots[i].noded.empty())
        r.fail(root["robots"][i], "robot " + tb.robots[i].id +
                                      " has a noded, which pose_source: ground-truth (the kinematic model) does not "
                                      "drive; use pose_source: sift");
}

// A reply timeout in ms, 1 ms .. 1 min.
int timeout_ms(const Reader& r, const YAML::Node& t, const std::string& field) {
  const double ms = r.positive(t, field);
  if (ms < 1 || ms > 60000) r.fail(t, field + " must be between 1 and 60000");
  return static_cast<int>(ms);
}

}  // namespace

TestbedConfig load_testbed(const std::string& path) {
  if (!file_exists(path)) throw TestbedError("testbed file " + path + " does not exist");
  const fs::path abs = fs::absolute(path).lexically_normal();
  const Reader r(abs.string());
  const YAML::Node root = read_root(r);

  TestbedConfig tb;
  tb.file = abs.string();
  const fs::path dir = abs.parent_path();
  parse_arena(r, root, tb);
  if (const auto& s = root["scale"]) parse_scale(r, s, tb);
  parse_pace(r, root, tb);
  if (const auto& obs = root["obstacles"]) parse_obstacles(r, obs, tb);
  if (const auto& cams = root["cameras"]) parse_cameras(r, cams, dir, tb);
  parse_robots(r, root, dir, tb);
  parse_agent(r, root, dir, tb);
  parse_fidelity(r, root, dir, tb);
  if (const auto& t = root["camera_server_timeout_ms"])
    tb.camera_server_timeout_ms = timeout_ms(r, t, "camera_server_timeout_ms");
  if (const auto& t = root["noded_timeout_ms"]) tb.noded_timeout_ms = timeout_ms(r, t, "noded_timeout_ms");
  if (root["seed"]) tb.seed = static_cast<unsigned>(r.integer(root["seed"], "seed", 0, 4294967295LL));
  return tb;
}

}  // namespace mint::testbed
