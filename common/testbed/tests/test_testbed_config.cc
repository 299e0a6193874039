// The testbed file: the shipped example loads; every malformed file is
// rejected with the file, the line and the field named.
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "testbed/testbed_config.hpp"

using mint::testbed::AgentKind;
using mint::testbed::load_testbed;
using mint::testbed::TestbedError;

namespace {

// A testbed file in a fresh temporary directory.
class TempTestbed {
 public:
  explicit TempTestbed(const std::string& text) {
    char dir[] = "/tmp/mint-testbed-XXXXXX";
    dir_ = mkdtemp(dir);
    path_ = dir_ + "/testbed.yaml";
    std::ofstream(path_) << text;
  }
  ~TempTestbed() {
    std::remove(path_.c_str());
    rmdir(dir_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string dir_, path_;
};

const char* kMinimal =
    "arena: {width_in: 144, height_in: 120}\n"
    "robots:\n"
    "  - {id: r0, link: virtual, start: [24, 24, 90]}\n";

std::string error_of(const std::string& text) {
  TempTestbed tb(text);
  try {
    load_testbed(tb.path());
  } catch (const TestbedError& e) {
    return e.what();
  }
  return "";
}

mint::testbed::TestbedConfig load_from(const std::string& text) {
  TempTestbed tb(text);
  return load_testbed(tb.path());
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace

class TestbedConfigTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(TestbedConfigTest);
  CPPUNIT_TEST(example_loads);
  CPPUNIT_TEST(defaults_and_units);
  CPPUNIT_TEST(a_tag_is_named_as_the_file_writes_it);
  CPPUNIT_TEST(missing_file);
  CPPUNIT_TEST(malformed_yaml_names_line);
  CPPUNIT_TEST(bad_number_names_field_and_line);
  CPPUNIT_TEST(unknown_field);
  CPPUNIT_TEST(missing_robot_id_names_file_and_line);
  CPPUNIT_TEST(a_file_name_the_system_refuses_is_a_missing_file);
  CPPUNIT_TEST(robot_outside_arena);
  CPPUNIT_TEST(robot_in_obstacle);
  CPPUNIT_TEST(duplicate_robot);
  CPPUNIT_TEST(real_camera_needs_calibration);
  CPPUNIT_TEST(over_limit_speed);
  CPPUNIT_TEST(camera_served_by_a_camera_server);
  CPPUNIT_TEST(bad_camera_server_fields_name_the_line);
  CPPUNIT_TEST(camera_server_key_is_read);
  CPPUNIT_TEST(remote_agent_off_loopback_needs_its_key);
  CPPUNIT_TEST(odometry_calibration);
  CPPUNIT_TEST(robots_overlapping_at_their_starts);
  CPPUNIT_TEST(two_robots_on_one_noded);
  CPPUNIT_TEST(calibration_for_another_camera);
  CPPUNIT_TEST(floor_markers_layout);
  CPPUNIT_TEST(scalar_where_a_mapping_is_needed);
  CPPUNIT_TEST(values_that_do_not_fit_their_type);
  CPPUNIT_TEST_SUITE_END();

 public:
  void example_loads() {
    const auto tb = load_testbed(MINT_EXAMPLES_DIR "/testbed-virtual.yaml");
    CPPUNIT_ASSERT_EQUAL(144.0, tb.width_in);
    CPPUNIT_ASSERT_EQUAL(120.0, tb.height_in);
    CPPUNIT_ASSERT_EQUAL(size_t(6), tb.cameras.size());
    CPPUNIT_ASSERT(tb.find_robot("r0") != nullptr);
    CPPUNIT_ASSERT(tb.find_robot("nope") == nullptr);
    CPPUNIT_ASSERT_EQUAL(size_t(1), tb.obstacles.size());
    CPPUNIT_ASSERT(!tb.has_real_cameras());
    // The hardware template: the same arena and scale (diamond.tcl runs on
    // it), real cameras with their calibration files, robots behind nodeds.
    const auto hw = load_testbed(MINT_EXAMPLES_DIR "/testbed-hardware.yaml");
    CPPUNIT_ASSERT(hw.has_real_cameras());
    CPPUNIT_ASSERT_EQUAL(tb.width_in, hw.width_in);
    CPPUNIT_ASSERT_EQUAL(tb.height_in, hw.height_in);
    CPPUNIT_ASSERT_EQUAL(tb.scale.sim_m_per_arena_in, hw.scale.sim_m_per_arena_in);
    for (const auto& c : hw.cameras) {
      CPPUNIT_ASSERT(c.source.rfind("/dev/video", 0) == 0);
      CPPUNIT_ASSERT(c.calibration_file.find("/examples/calibration/") != std::string::npos);
    }
    for (const char* id : {"r0", "r1"}) CPPUNIT_ASSERT(!hw.find_robot(id)->noded.empty());
  }

  void defaults_and_units() {
    TempTestbed f(kMinimal);
    const auto tb = load_testbed(f.path());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.05, tb.cycle_s, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(8.0, tb.scale.sim_m_per_arena_in, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(3.14159265 / 2, tb.robots[0].start.theta, 1e-6);  // degrees in the file
    CPPUNIT_ASSERT_EQUAL(std::string("builtin:0"), tb.robots[0].tag);
    CPPUNIT_ASSERT(tb.agent == AgentKind::Embedded && tb.agent_endpoint.empty());
  }

  // Camera servers read copies of the testbed file in other directories:
  // the tag's name (what the agent asks them for) must not depend on it.
  void a_tag_is_named_as_the_file_writes_it() {
    const std::string text =
        "arena: {width_in: 144, height_in: 120}\n"
        "robots:\n"
        "  - {id: r0, link: virtual, tag: r0-top.png, start: [24, 24, 90]}\n";
    TempTestbed here(text), there(text);
    std::vector<std::string> images;
    for (const TempTestbed* t : {&here, &there}) {
      const std::string dir = t->path().substr(0, t->path().rfind('/'));
      images.push_back(dir + "/r0-top.png");
      std::ofstream(images.back()) << "image";
    }
    const auto a = load_testbed(here.path()), b = load_testbed(there.path());
    for (const auto& image : images) std::remove(image.c_str());
    CPPUNIT_ASSERT_EQUAL(std::string("r0-top.png"), a.robots[0].tag);
    CPPUNIT_ASSERT_EQUAL(a.robots[0].tag, b.robots[0].tag);
    CPPUNIT_ASSERT_EQUAL(images[0], a.robots[0].tag_image());
    CPPUNIT_ASSERT_EQUAL(images[1], b.robots[0].tag_image());
    CPPUNIT_ASSERT_EQUAL(std::string("builtin:0"), load_testbed(TempTestbed(kMinimal).path()).robots[0].tag_image());
  }

  void missing_file() {
    try {
      load_testbed("/nonexistent/testbed.yaml");
      CPPUNIT_FAIL("no error");
    } catch (const TestbedError& e) {
      CPPUNIT_ASSERT(contains(e.what(), "/nonexistent/testbed.yaml does not exist"));
    }
  }

  void malformed_yaml_names_line() {
    const std::string e = error_of("arena: {width_in: 144, height_in: 120}\nrobots:\n  - {id: r0, start: [1, 2\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:"));
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "malformed YAML"));
  }

  void bad_number_names_field_and_line() {
    const std::string e =
        error_of("arena: {width_in: 144, height_in: 120}\ncycle_ms: fast\nrobots:\n  - {id: r0, start: [24, 24, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: cycle_ms must be a number, not 'fast'"));
  }

  void missing_robot_id_names_file_and_line() {
    // Found by the fuzzer: yaml-cpp threw "invalid node" without the file.
    const std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\n"
        "robots:\n"
        "  - {link: virtual, start: [24, 24, 90]}\n");
    CPPUNIT_ASSERT_MESSAGE(
        e, e.find("testbed.yaml:3") != std::string::npos && e.find("a robot needs an id") != std::string::npos);
  }

  void a_file_name_the_system_refuses_is_a_missing_file() {
    // Found by the fuzzer: std::filesystem threw "File name too long"
    // without the testbed file; the tag is simply not there.
    const std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\n"
        "robots:\n"
        "  - {id: r0, tag: \"" + std::string(5000, 'x') + "\", link: virtual, start: [24, 24, 90]}\n");
    CPPUNIT_ASSERT_MESSAGE(e.substr(0, 300), contains(e, "testbed.yaml:3") && contains(e, "robot r0 tag image") &&
                                                 contains(e, "does not exist"));
  }

  void unknown_field() {
    const std::string e = error_of(std::string(kMinimal) + "camras: []\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: unknown field 'camras'"));
  }

  void robot_outside_arena() {
    const std::string e =
        error_of("arena: {width_in: 144, height_in: 120}\nrobots:\n  - {id: r0, start: [2, 24, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":3: robot r0 start is outside the arena"));
  }

  void robot_in_obstacle() {
    const std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\nobstacles:\n  - {polygon_in: [[10, 10], [40, 10], [40, 40]]}\n"
        "robots:\n  - {id: r0, start: [35, 20, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "robot r0 starts inside an obstacle"));
  }

  void duplicate_robot() {
    const std::string e = error_of(std::string(kMinimal) + "  - {id: r0, start: [60, 60, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: robot id r0 is used twice"));
  }

  void real_camera_needs_calibration() {
    const std::string e = error_of(std::string(kMinimal) + "cameras:\n  - {id: c0, source: /dev/video0}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "camera c0 is a real camera (/dev/video0) and needs a calibration"));
  }

  void over_limit_speed() {
    const std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\nrobots:\n"
        "  - {id: r0, start: [24, 24, 0], max_speed_mm_s: 700}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "exceeds the Roomba's 500 mm/s"));
  }

  void camera_served_by_a_camera_server() {
    TempTestbed tb(std::string(kMinimal) +
                   "camera_server_timeout_ms: 800\ncameras:\n"
                   "  - {id: c0}\n"
                   "  - {id: c1, server: \"tcp://127.0.0.1:5561\"}\n"
                   "  - {id: c2, server: \"ipc:///tmp/mint-cams.sock\"}\n");
    const auto cfg = load_testbed(tb.path());
    CPPUNIT_ASSERT_EQUAL(800, cfg.camera_server_timeout_ms);
    CPPUNIT_ASSERT(cfg.cameras[0].server.empty());
    CPPUNIT_ASSERT_EQUAL(std::string("tcp://127.0.0.1:5561"), cfg.cameras[1].server);
    CPPUNIT_ASSERT_EQUAL(std::string("ipc:///tmp/mint-cams.sock"), cfg.cameras[2].server);
    CPPUNIT_ASSERT(cfg.cameras[1].server_public_z85.empty());
  }

  void bad_camera_server_fields_name_the_line() {
    const std::string head = std::string(kMinimal) + "cameras:\n  - {id: c0}\n";
    std::string e = error_of(head + "  - {id: c1, server: \"udp://127.0.0.1:5561\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: camera c1 server must be a tcp://HOST:PORT or ipc://PATH endpoint"));
    e = error_of(head + "  - {id: c1, server: \"tcp://127.0.0.1\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: camera c1 server tcp://127.0.0.1 needs a port"));
    e = error_of(head + "  - {id: c1, server: \"tcp://10.1.2.3:5560\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: camera c1 server tcp://10.1.2.3:5560 is not on this machine") &&
                                  contains(e, "server_public_key"));
    e = error_of(head + "  - {id: c1, server: \"tcp://10.1.2.3:5560\", server_public_key: no-such.public}\n");
    CPPUNIT_ASSERT_MESSAGE(
        e, contains(e, ":6: camera c1 server_public_key: ") && contains(e, "no-such.public: cannot read"));
    e = error_of(head + "  - {id: c1, server_public_key: k.public}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: camera c1 has a server_public_key but no server"));
    e = error_of(head + "camera_server_timeout_ms: 0\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: camera_server_timeout_ms must be positive"));
  }

  void camera_server_key_is_read() {
    char dir[] = "/tmp/mint-testbed-key-XXXXXX";
    const std::string d = mkdtemp(dir);
    const std::string key = d + "/cam.public";
    std::ofstream(key) << std::string(40, 'a') << "\n";
    TempTestbed tb(std::string(kMinimal) +
                   "cameras:\n  - {id: c1, server: \"tcp://10.1.2.3:5560\", server_public_key: " + key + "}\n");
    const auto cfg = load_testbed(tb.path());
    CPPUNIT_ASSERT_EQUAL(std::string(40, 'a'), cfg.cameras[0].server_public_z85);
    CPPUNIT_ASSERT_EQUAL(key, cfg.cameras[0].server_public_key_file);
    std::remove(key.c_str());
    rmdir(d.c_str());
  }

  void remote_agent_off_loopback_needs_its_key() {
    std::string e = error_of(std::string(kMinimal) + "agent: \"tcp://10.1.2.3:5570\"\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":4: the testbed agent tcp://10.1.2.3:5570 is not on this machine") &&
                                  contains(e, "agent_public_key"));
    e = error_of(std::string(kMinimal) + "agent: \"tcp://127.0.0.1\"\n");
    CPPUNIT_ASSERT_MESSAGE(e,
                           contains(e, ":4: agent (embedded, or a running mint-agent's) tcp://127.0.0.1 needs a port"));
    e = error_of(std::string(kMinimal) + "agent_public_key: agent.public\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "the testbed has a agent_public_key but no agent"));
    char dir[] = "/tmp/mint-testbed-key-XXXXXX";
    const std::string d = mkdtemp(dir);
    const std::string key = d + "/agent.public";
    std::ofstream(key) << std::string(40, 'k') << "\n";
    TempTestbed tb(std::string(kMinimal) + "agent: \"tcp://10.1.2.3:5570\"\nagent_public_key: " + key + "\n");
    const auto cfg = load_testbed(tb.path());
    CPPUNIT_ASSERT(cfg.agent == AgentKind::Remote);
    CPPUNIT_ASSERT_EQUAL(std::string("tcp://10.1.2.3:5570"), cfg.agent_endpoint);
    CPPUNIT_ASSERT_EQUAL(std::string(40, 'k'), cfg.agent_public_z85);
    std::remove(key.c_str());
    rmdir(d.c_str());
    TempTestbed local(std::string(kMinimal) + "agent: \"tcp://127.0.0.1:5570\"\n");
    CPPUNIT_ASSERT(load_testbed(local.path()).agent_public_z85.empty());
  }

  void odometry_calibration() {
    TempTestbed tb(
        "arena: {width_in: 144, height_in: 120}\nrobots:\n"
        "  - {id: r0, start: [24, 24, 90], odometry: {left_scale: 0.995, right_scale: 1.004, wheelbase_mm: 259.5}}\n"
        "  - {id: r1, start: [84, 24, 90]}\n");
    const auto cfg = load_testbed(tb.path());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.995, cfg.robots[0].odometry.left_scale, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.004, cfg.robots[0].odometry.right_scale, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(259.5, cfg.robots[0].odometry.wheelbase_mm, 1e-12);
    CPPUNIT_ASSERT(cfg.robots[1].odometry.is_nominal());
    std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\nrobots:\n"
        "  - {id: r0, start: [24, 24, 90], odometry: {left_scale: 1.3}}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":3: robot r0 odometry left_scale must be within 10 % of 1"));
    e = error_of(
        "arena: {width_in: 144, height_in: 120}\nrobots:\n"
        "  - {id: r0, start: [24, 24, 90], odometry: {wheel_scale: 1.0}}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "unknown field 'wheel_scale' in robot r0 odometry"));
  }

  // Checked before anything moves (issue 11.6): each an error naming the file and line.
  void robots_overlapping_at_their_starts() {
    const std::string head = "arena: {width_in: 144, height_in: 120}\nrobots:\n  - {id: r0, start: [24, 24, 90]}\n";
    // Two radii of 6.7 in and the 1 in margin: 14.4 in between centres.
    std::string e = error_of(head + "  - {id: r1, start: [36, 24, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:4: robot r1 starts 12 in from robot r0 (line 3)"));
    CPPUNIT_ASSERT_MESSAGE(e, error_of(head + "  - {id: r1, start: [39, 24, 0]}\n").empty());
    // Smaller robots may stand closer; a noded robot without a start is not placed.
    CPPUNIT_ASSERT(error_of("arena: {width_in: 144, height_in: 120}\nrobots:\n"
                            "  - {id: r0, start: [24, 24, 90], radius_in: 4}\n"
                            "  - {id: r1, start: [34, 24, 90], radius_in: 4}\n"
                            "  - {id: r2, noded: \"tcp://127.0.0.1:5580\"}\n")
                       .empty());
  }

  void two_robots_on_one_noded() {
    std::string e = error_of(
        "arena: {width_in: 144, height_in: 120}\nrobots:\n"
        "  - {id: r0, noded: \"tcp://127.0.0.1:5580\"}\n"
        "  - {id: r1, noded: \"tcp://127.0.0.1:5581\"}\n"
        "  - {id: r2, noded: \"tcp://127.0.0.1:5580\"}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e,
                                       "testbed.yaml:5: robot r2 and robot r0 (line 3) are on one noded "
                                       "tcp://127.0.0.1:5580"));
    e = error_of(
        "arena: {width_in: 144, height_in: 120}\ncameras:\n"
        "  - {id: c0, source: /dev/video0, homography: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\nrobots:\n"
        "  - {id: r0, link: /dev/ttyUSB0, start: [24, 24, 0]}\n"
        "  - {id: r1, link: /dev/ttyUSB0, start: [84, 24, 0]}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":6: robot r1 and robot r0 (line 5) share the serial link /dev/ttyUSB0"));
  }

  void calibration_for_another_camera() {
    TempTestbed tb(std::string(kMinimal) +
                   "cameras:\n  - {id: cam1, source: /dev/video1, calibration: cam.calib.yml}\n");
    const std::string calib = tb.path().substr(0, tb.path().rfind('/')) + "/cam.calib.yml";
    std::ofstream(calib) << "camera: cam0\nsize: [640, 480]\nhomography: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
    std::string e;
    try {
      load_testbed(tb.path());
    } catch (const TestbedError& ex) {
      e = ex.what();
    }
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:5: camera cam1 calibration " + calib +
                                              " is for camera cam0 (its line 1), not cam1"));
    std::ofstream(calib) << "camera: cam1\nsize: [640, 480]\nhomography: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
    CPPUNIT_ASSERT_EQUAL(calib, load_testbed(tb.path()).cameras[0].calibration_file);
    std::remove(calib.c_str());
  }

  void floor_markers_layout() {
    CPPUNIT_ASSERT(load_from(kMinimal).markers_file.empty());  // no layout: no marker check
    TempTestbed tb(std::string(kMinimal) + "markers: floor.yml\n");
    std::string e;
    try {
      load_testbed(tb.path());
    } catch (const TestbedError& ex) {
      e = ex.what();
    }
    const std::string layout = tb.path().substr(0, tb.path().rfind('/')) + "/floor.yml";
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:4: markers " + layout + " does not exist"));
    std::ofstream(layout) << "dictionary: DICT_4X4_50\nmarkers: []\n";
    const auto loaded = load_testbed(tb.path());
    CPPUNIT_ASSERT_EQUAL(layout, loaded.markers_file);
    CPPUNIT_ASSERT_EQUAL(4, loaded.markers_line);
    std::remove(layout.c_str());
  }

  void scalar_where_a_mapping_is_needed() {
    const std::string robots = "robots:\n  - {id: r0, start: [24, 24, 90]}\n";
    std::string e = error_of("arena: 5\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:1: arena must be a mapping {width_in, height_in}, not 5"));
    e = error_of("arena: {width_in: 144, height_in: 120}\nscale: 8\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: scale must be a mapping"));
    e = error_of("arena: {width_in: 144, height_in: 120}\nobstacles: [7]\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: an obstacle must be a mapping"));
    e = error_of("arena: {width_in: 144, height_in: 120}\nrobots:\n  - {id: r0, start: [24, 24, 90], odometry: 1}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, ":3: robot r0 odometry must be a mapping"));
  }

  void values_that_do_not_fit_their_type() {
    const std::string arena = "arena: {width_in: 144, height_in: 120}\n";
    const std::string robots = "robots:\n  - {id: r0, start: [24, 24, 90]}\n";
    // A string where a number is expected.
    std::string e = error_of("arena: {width_in: wide, height_in: 120}\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:1: arena width_in must be a number, not 'wide'"));
    // A negative size.
    e = error_of(arena + "cameras:\n  - {id: c0, size: [-640, 480]}\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:3: camera c0 width must be between 1 and 16384, not -640"));
    // Past an int: never cast.
    e = error_of(arena + "cameras:\n  - {id: c0, size: [1e12, 480]}\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:3: camera c0 width must be between 1 and 16384, not 1e12"));
    e = error_of(arena + "seed: 1e20\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: seed must be between 0 and 4294967295, not 1e20"));
    e = error_of(arena + "seed: -3\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: seed must be between 0 and 4294967295, not -3"));
    e = error_of(arena + "seed: 2.5\n" + robots);
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:2: seed must be a whole number, not 2.5"));
    e = error_of(arena + "robots:\n  - {id: r0, start: [24, 24, 90], baud: 99999999999}\n");
    CPPUNIT_ASSERT_MESSAGE(e, contains(e, "testbed.yaml:3: robot r0 baud must be between 1 and 4000000"));
    CPPUNIT_ASSERT_EQUAL(4294967295u, load_testbed(TempTestbed(arena + "seed: 4294967295\n" + robots).path()).seed);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(TestbedConfigTest);
