#pragma once
// The testbed file (YAML): arena, scale, cameras, robots, obstacles.
// load_testbed() validates everything and throws TestbedError naming the
// file, line and field of the first problem.
//
// Its own library (mint_testbed_config, depending on common/ and yaml-cpp
// only) because every process of a testbed reads this file: the agent and
// ns2-mint, but also mint-camera-server and mint-calibrate, which must not
// link the controller, the planner or the noded to do so. Dependency order:
// common -> proto -> testbed config -> {roomba, tracker, planning} ->
// mobility-agent -> ns2-mint.
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/curve_keys.hpp"
#include "mint/geometry.hpp"
#include "testbed/robot_model.hpp"

namespace mint::testbed {

class TestbedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the embedded agent reports (`pose_source:`): Sift, the closed loop
// (drivers, virtual Roombas, virtual cameras, tracker); Model, the same loop
// with the tracker's measured error model instead of rendering and SIFT;
// GroundTruth, the kinematic model, no cameras.
enum class PoseSource { Sift, Model, GroundTruth };
// "sift" / "model" / "ground-truth": the file's and mint.jsonl's spelling.
const char* pose_source_name(PoseSource p);

// How the agent reaches a robot (`link:`): a virtual Roomba in process
// ("virtual", the default) or a serial device (any other text: its path).
enum class LinkKind { Virtual, Serial };

// Where the mobility agent runs (`agent:`): inside ns ("embedded", the
// default), or a running mint-agent at an endpoint (tcp://, ipc://).
enum class AgentKind { Embedded, Remote };
// Throws std::invalid_argument naming the text and the accepted spellings.
PoseSource parse_pose_source(const std::string& text);

struct ScaleConfig {
  double sim_m_per_arena_in = 8.0;  // miniaturization factor
  Point2 origin_sim_m;              // simulation coordinates of arena (0, 0)
  // `fit_field_m: [W, H]` instead of the two above: fitted so that a W x H
  // field from (0, 0) fills the part of the arena robots reach (ns2-mint/fit.hpp).
  std::optional<Point2> fit_field_m;
};

struct CameraConfig {
  std::string id;
  std::string source = "virtual";  // "virtual", a V4L2 device, a video file, an image pattern
  int width_px = 640;
  int height_px = 480;
  // Where a virtual camera looks (ignored for real ones, which need calibration):
  Point2 center_in;         // arena point under the image centre
  double px_per_in = 8.89;  // ground resolution
  double yaw_deg = 0.0;     // rotation of the image about the optical axis
  double tilt_deg = 0.0;    // tilt of the optical axis from vertical
  // Calibration: a file written by `mint calibrate`, or an inline homography
  // (row-major 3x3, image pixels -> arena inches).
  std::string calibration_file;
  std::optional<std::array<double, 9>> homography;
  // Served by a camera server process (`server: tcp://127.0.0.1:5560` or
  // ipc://...): the agent does not open the camera, it sends the server ROIs
  // and pools the feature pairs it returns. The fields above are then the
  // server's (it reads this same file). Off loopback the server requires
  // CURVE: `server_public_key: FILE` (its public key, Z85).
  std::string server;                  // empty: the agent opens the camera itself
  std::string server_public_key_file;  // resolved path, empty when none
  std::string server_public_z85;       // the key read from it
  int line = 0;                        // line in the testbed file, for later error messages
};

struct RobotConfig {
  std::string id;
  // The tag as the testbed file writes it: an image file, or "builtin:N"
  // for a generated tag. This name is its identity in the tracker and on
  // the wire, the same in every process reading a copy of the file (camera
  // servers on other machines keep it in another directory).
  std::string tag;
  std::string tag_file;  // where its image is read from: resolved against the testbed file ("": tag itself)
  const std::string& tag_image() const { return tag_file.empty() ? tag : tag_file; }
  double tag_in = 8.0;           // printed tag edge length
  double radius_in = 6.7;        // Roomba body radius (13.4 in diameter)
  LinkKind link = LinkKind::Virtual;
  std::string serial_device;  // LinkKind::Serial: its path (/dev/ttyUSB0, a by-id link)
  Protocol protocol = Protocol::Sci;  // sci (Roomba 400) or oi (500/600/Create)
  int baud = 0;                  // 0 = protocol default (SCI 57600, OI 115200)
  Pose2 start;                   // virtual robots: where they stand at t = 0 (theta in rad)
  double max_speed_mm_s = 500.0;
  // Driven through a mint-noded process (`noded: tcp://127.0.0.1:5580` or
  // ipc://...): the noded opens the robot or hosts its virtual Roomba (then
  // `link` is not given and `start` is optional: the noded's own); the
  // agent talks to it through roomba::NodedClient. Off loopback the noded
  // requires CURVE: `noded_public_key: FILE` (its public key, Z85).
  std::string noded;                  // empty: the agent drives the robot in process
  std::string noded_public_key_file;  // resolved path, empty when none
  std::string noded_public_z85;       // the key read from it
  bool start_given = false;           // `start` in the file (a noded robot may leave it out)
  // Tyre wear measured against the camera (testbed/robot_model.hpp):
  // `odometry: {left_scale, right_scale, wheelbase_mm}`; nominal when absent.
  OdometryCalibration odometry;
  // A real radio under the node this robot carries (hybrid experiments,
  // radio/): `radio: {daemon: ENDPOINT, interface: IF}` names the
  // mint-radiod beside the robot and the interface it drives; off loopback
  // also `daemon_public_key: FILE`.
  struct Radio {
    std::string daemon;
    std::string interface;
    std::string daemon_public_key_file;
    std::string daemon_public_z85;
  };
  std::optional<Radio> radio;
  int line = 0;
};

struct TestbedConfig {
  // Any robot with a radio: the experiment is hybrid (real time only).
  bool has_radios() const {
    for (const auto& r : robots)
      if (r.radio) return true;
    return false;
  }
  std::string file;          // absolute path of the testbed file
  double width_in = 144.0;   // arena x extent
  double height_in = 120.0;  // arena y extent
  ScaleConfig scale;
  double cycle_s = 0.05;  // one tracking/control tick
  double default_speed_mm_s = 200.0;
  std::vector<CameraConfig> cameras;
  std::vector<RobotConfig> robots;
  std::vector<Polygon> obstacles;  // static, arena inches
  AgentKind agent = AgentKind::Embedded;
  std::string agent_endpoint;  // AgentKind::Remote: tcp://host:port or ipc://path of a running mint-agent
  // Off loopback the mint-agent serves with CURVE: `agent_public_key: FILE`
  // (its DIR/agent.public).
  std::string agent_public_key_file;  // resolved path, empty when none
  std::string agent_public_z85;       // the key read from it
  // `client_keys: DIR`: the agent's (and ns2-mint's) CURVE identity toward
  // daemons that serve only allow-listed clients (--allow-client-key
  // DIR/client.public): DIR/client.public and DIR/client.secret (0600).
  std::string client_keys_dir;                      // resolved, empty when none
  std::optional<zmqlink::CurveKeyPair> client_keys;  // read from it
  // Wall-clock deadline of one round of requests to the camera servers: a
  // server that has not answered by then is missing for that cycle.
  int camera_server_timeout_ms = 250;
  // Wall-clock deadline of one request to a robot's noded: a noded that has
  // not answered by then is lost, and its robot Failed.
  int noded_timeout_ms = 1000;
  PoseSource pose_source = PoseSource::Sift;
  // pose_source: model: `error_model: FILE` (resolved; empty: the built-in
  // tracker/error_model.yaml) and its line, for errors found reading it.
  std::string error_model_file;
  int error_model_line = 0;
  // `markers: FILE`: the layout of the ArUco markers lying on the floor
  // (mint-calibrate --markers' file; resolved). Given, each camera is checked
  // now and then against them: a camera whose markers are away from where its
  // calibration puts them has moved. Empty: no such check.
  std::string markers_file;
  int markers_line = 0;
  unsigned seed = 1;

  const RobotConfig* find_robot(const std::string& id) const;
  // A camera that is not virtual (here or at a camera server) sees only the
  // present: the testbed must run on the wall clock (ns-2's RealTime
  // scheduler). Serial robots need real cameras to be seen, so a hardware
  // testbed always has one.
  bool has_real_cameras() const;
};

// Parses and validates a testbed file; relative paths inside it (tags,
// calibration files) are resolved against the file's directory.
TestbedConfig load_testbed(const std::string& path);

}  // namespace mint::testbed

// The agent and ns2-mint spelled these mint::agent:: when the file was the
// agent's; the aliases keep that code unchanged across the move.
namespace mint::agent {
using testbed::AgentKind;
using testbed::CameraConfig;
using testbed::LinkKind;
using testbed::load_testbed;
using testbed::PoseSource;
using testbed::RobotConfig;
using testbed::ScaleConfig;
using testbed::TestbedConfig;
using testbed::TestbedError;
}  // namespace mint::agent
