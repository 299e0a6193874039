// The ns-independent session: binding nodes to robots, moves, the lockstep
// tick's node updates and arrival callbacks, and the mint.jsonl records.
#include <cppunit/extensions/HelperMacros.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <sstream>

#include "mobility-agent/kinematic_agent.hpp"
#include "ns2-mint/session.hpp"

using namespace mint;
using namespace mint::ns2;
using nlohmann::json;

namespace {

agent::TestbedConfig example_testbed() {
  agent::TestbedConfig tb;
  tb.file = "/tmp/testbed.yaml";
  tb.width_in = 144;
  tb.height_in = 120;
  for (const char* id : {"r0", "r1"}) {
    agent::RobotConfig r;
    r.id = id;
    r.start = {id[1] == '0' ? 20.0 : 100.0, 20, 0};
    tb.robots.push_back(r);
  }
  return tb;
}

struct Fixture {
  std::ostringstream* log = new std::ostringstream;  // owned by the session
  Session session{example_testbed(), std::make_unique<agent::KinematicAgent>(example_testbed()),
                  std::unique_ptr<std::ostream>(log)};

  std::vector<json> records(const std::string& type) const {
    std::vector<json> out;
    std::istringstream in(log->str());
    std::string line;
    while (std::getline(in, line)) {
      json j = json::parse(line);
      if (j["type"] == type) out.push_back(j);
    }
    return out;
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ArgumentError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

class SessionTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(SessionTest);
  CPPUNIT_TEST(header_describes_testbed);
  CPPUNIT_TEST(attach_places_node_at_robot);
  CPPUNIT_TEST(move_tick_and_arrival_callback);
  CPPUNIT_TEST(binding_errors);
  CPPUNIT_TEST(operator_stop_ends_moves_and_refuses_new_ones_as_outcomes);
  CPPUNIT_TEST(fit_field_sets_the_scale);
  CPPUNIT_TEST(replayed_leg_fidelity_and_lateness);
  CPPUNIT_TEST(end_of_experiment_ends_replayed_legs_under_way);
  CPPUNIT_TEST_SUITE_END();

 public:
  void header_describes_testbed() {
    Fixture f;
    const auto header = f.records("testbed");
    CPPUNIT_ASSERT_EQUAL(size_t(1), header.size());
    CPPUNIT_ASSERT_EQUAL(144.0, header[0]["arena"]["width_in"].get<double>());
    CPPUNIT_ASSERT_EQUAL(std::string("ground-truth"), header[0]["pose_source"].get<std::string>());
    CPPUNIT_ASSERT_EQUAL(size_t(2), header[0]["robots"].size());
  }

  void attach_places_node_at_robot() {
    Fixture f;
    const NodeUpdate u = f.session.attach(3, "r1", 0.0);
    CPPUNIT_ASSERT_EQUAL(3, u.node);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(800.0, u.x_m, 1e-9);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(160.0, u.y_m, 1e-9);
    CPPUNIT_ASSERT_EQUAL(std::string("800 160 0"), f.session.position(3));
    CPPUNIT_ASSERT_EQUAL(std::string("r1"), f.session.robot_of(3));
  }

  void move_tick_and_arrival_callback() {
    Fixture f;
    f.session.attach(0, "r0", 0.0);
    f.session.on_arrival(0, "done");
    const auto id = f.session.move(0, {"400", "160", "80"}, 0.0);  // 30 in at 10 in/s (254 mm/s)
    CPPUNIT_ASSERT_EQUAL(agent::RequestId(1), id);
    CPPUNIT_ASSERT_EQUAL(agent::RequestId(2), f.session.move(0, {"400", "160", "80"}, 0.0));
    std::vector<ArrivalCallback> callbacks;
    double t = 0;
    NodeUpdate last;
    while (callbacks.size() < 2 && t < 10) {
      t += 0.05;
      const TickResult r = f.session.tick(t);
      if (!r.updates.empty()) last = r.updates.back();
      if (t > 1.0 && t < 2.0 && !r.updates.empty()) CPPUNIT_ASSERT_DOUBLES_EQUAL(80.0, r.updates.back().vx_m_s, 1e-6);
      callbacks.insert(callbacks.end(), r.callbacks.begin(), r.callbacks.end());
    }
    // Request 1 was superseded by request 2, which arrived after 3 s.
    CPPUNIT_ASSERT_EQUAL(size_t(2), callbacks.size());
    CPPUNIT_ASSERT_EQUAL(std::string("1"), callbacks[0].args[0]);
    CPPUNIT_ASSERT_EQUAL(std::string("superseded"), callbacks[0].args[1]);
    CPPUNIT_ASSERT_EQUAL(std::string("done"), callbacks[1].script);
    CPPUNIT_ASSERT(callbacks[1].args == (std::vector<std::string>{"2", "arrived", "400", "160"}));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(3.0, t, 0.051);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(400.0, last.x_m, 1e-9);
    const auto poses = f.records("pose");
    CPPUNIT_ASSERT(poses.size() >= 59);
    CPPUNIT_ASSERT_EQUAL(std::string("ground-truth"), poses.back()["source"].get<std::string>());
    CPPUNIT_ASSERT_EQUAL(size_t(2), f.records("request").size());
    const auto outcomes = f.records("outcome");
    CPPUNIT_ASSERT_EQUAL(size_t(2), outcomes.size());
    CPPUNIT_ASSERT(outcomes[1]["arrived"].get<bool>());
  }

  void binding_errors() {
    Fixture f;
    CPPUNIT_ASSERT_EQUAL(std::string("node 0 has no robot: call \"$node mint-attach ROBOT\" first"), error_of([&] {
                           f.session.move(0, {"100", "100"}, 0.0);
                         }));
    CPPUNIT_ASSERT_EQUAL(std::string("unknown robot \"r7\": the testbed /tmp/testbed.yaml has r0, r1"),
                         error_of([&] { f.session.attach(0, "r7", 0.0); }));
    f.session.attach(0, "r0", 0.0);
    CPPUNIT_ASSERT_EQUAL(std::string("robot r0 already carries node 0"),
                         error_of([&] { f.session.attach(1, "r0", 0.0); }));
    CPPUNIT_ASSERT_EQUAL(std::string("node 5 has no robot: call \"$node mint-attach ROBOT\" first"),
                         error_of([&] { f.session.on_arrival(5, "x"); }));
  }

  // The browser view's stop: the move driving ends "operator stop"; a move
  // asked for while it latches is no Tcl error but ends the same way at the
  // next tick, where the robot stands; after resume moves drive again.
  void operator_stop_ends_moves_and_refuses_new_ones_as_outcomes() {
    Fixture f;
    f.session.attach(0, "r0", 0.0);
    f.session.on_arrival(0, "done");
    f.session.move(0, {"400", "160", "80"}, 0.0);
    f.session.tick(1.0);
    f.session.operator_stop("test");
    TickResult r = f.session.tick(1.05);
    CPPUNIT_ASSERT_EQUAL(size_t(1), r.callbacks.size());
    CPPUNIT_ASSERT_EQUAL(std::string("operator stop"), r.callbacks[0].args[1]);
    const std::string stood = f.session.position(0);
    const auto refused = f.session.move(0, {"160", "400", "80"}, 1.5);  // no throw
    r = f.session.tick(1.55);
    CPPUNIT_ASSERT_EQUAL(size_t(1), r.callbacks.size());
    CPPUNIT_ASSERT_EQUAL(std::to_string(refused), r.callbacks[0].args[0]);
    CPPUNIT_ASSERT_EQUAL(std::string("operator stop"), r.callbacks[0].args[1]);
    for (double t = 1.6; t < 3.0; t += 0.05) f.session.tick(t);
    CPPUNIT_ASSERT_EQUAL(stood, f.session.position(0));
    const auto outcomes = f.records("outcome");
    CPPUNIT_ASSERT_EQUAL(size_t(2), outcomes.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.5, outcomes[1]["t"].get<double>(), 1e-9);
    CPPUNIT_ASSERT(!outcomes[1]["arrived"].get<bool>());
    f.session.operator_resume("test");
    f.session.move(0, {"400", "160", "80"}, 3.0);
    std::vector<ArrivalCallback> callbacks;
    for (double t = 3.05; callbacks.empty() && t < 10; t += 0.05) callbacks = f.session.tick(t).callbacks;
    CPPUNIT_ASSERT_EQUAL(size_t(1), callbacks.size());
    CPPUNIT_ASSERT_EQUAL(std::string("arrived"), callbacks[0].args[1]);
  }

  // scale: {fit_field_m: [1150, 950]}: the header says the fitted scale, and
  // a virtual camera's footprint is in it.
  void fit_field_sets_the_scale() {
    agent::TestbedConfig tb = example_testbed();
    tb.scale.fit_field_m = Point2{1150, 950};
    agent::CameraConfig cam;
    cam.id = "cam0";
    cam.center_in = {27, 36};
    cam.yaw_deg = 90;
    tb.cameras.push_back(cam);
    auto* log = new std::ostringstream;
    Session s(tb, std::make_unique<agent::KinematicAgent>(tb), std::unique_ptr<std::ostream>(log));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(950.0 / 104.6, s.testbed().scale.sim_m_per_arena_in, 1e-9);
    const json header = json::parse(log->str().substr(0, log->str().find('\n')));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(950.0 / 104.6, header["scale"]["sim_m_per_arena_in"].get<double>(), 1e-6);
    const auto& footprint = header["cameras"][0]["footprint_in"];
    CPPUNIT_ASSERT_EQUAL(size_t(4), footprint.size());
    // 640 x 480 px at 8.89 px/in turned 90 deg: 54 in wide (x), 72 in high (y).
    double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
    for (const auto& p : footprint) {
      xmin = std::min(xmin, p[0].get<double>()), xmax = std::max(xmax, p[0].get<double>());
      ymin = std::min(ymin, p[1].get<double>()), ymax = std::max(ymax, p[1].get<double>());
    }
    CPPUNIT_ASSERT_DOUBLES_EQUAL(54.0, xmax - xmin, 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(72.0, ymax - ymin, 0.01);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(27.0, (xmax + xmin) / 2, 1e-6);
  }

  // A replayed leg: its outcome carries when it was due and how late it
  // was; the fidelity record covers the run.
  void replayed_leg_fidelity_and_lateness() {
    Fixture f;
    f.session.attach(0, "r0", 0.0);
    f.session.fidelity().set_initial(0, 0.0, {160, 160});
    const auto id = f.session.move(0, {"400", "160", "80"}, 0.0);  // 240 m at 80 m/s: due at 3 s
    f.session.fidelity().add_leg(0, 0.0, {400, 160}, 80.0, false);
    f.session.fidelity().expect(id, 0, 3.0);
    for (double t = 0.05; t < 5.0; t += 0.05) f.session.tick(t);
    const auto outcomes = f.records("outcome");
    CPPUNIT_ASSERT_EQUAL(size_t(1), outcomes.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(3.0, outcomes[0]["due_s"].get<double>(), 1e-9);
    CPPUNIT_ASSERT(outcomes[0]["late_s"].get<double>() < 0.2);  // the model turns nothing here
    const std::string table = f.session.finish_fidelity(5.0);
    CPPUNIT_ASSERT(table.find("fidelity of the replay") != std::string::npos);
    const auto fid = f.records("fidelity");
    CPPUNIT_ASSERT_EQUAL(size_t(1), fid.size());
    CPPUNIT_ASSERT(fid[0]["max_m"].get<double>() < 20.0);  // the kinematic model drives the plan
    CPPUNIT_ASSERT_EQUAL(std::string("r0"), fid[0]["robot"].get<std::string>());
    f.session.finish_fidelity(6.0);
    CPPUNIT_ASSERT_EQUAL(size_t(1), f.records("fidelity").size());  // written once
  }

  void end_of_experiment_ends_replayed_legs_under_way() {
    Fixture f;
    f.session.attach(0, "r0", 0.0);
    f.session.attach(1, "r1", 0.0);
    f.session.fidelity().set_initial(0, 0.0, {160, 160});
    f.session.fidelity().set_initial(1, 0.0, {800, 160});
    const auto quick = f.session.move(0, {"400", "160", "80"}, 0.0);  // arrives at about 3 s
    f.session.fidelity().add_leg(0, 0.0, {400, 160}, 80.0, false);
    f.session.fidelity().expect(quick, 0, 3.0);
    const auto slow = f.session.move(1, {"800", "800", "20"}, 0.0);  // 640 m at 20 m/s: due at 32 s
    f.session.fidelity().add_leg(1, 0.0, {800, 800}, 20.0, false);
    f.session.fidelity().expect(slow, 1, 32.0);
    for (double t = 0.05; t < 5.0; t += 0.05) f.session.tick(t);
    CPPUNIT_ASSERT_EQUAL(std::string(""), f.session.outcome_of(slow));
    f.session.end_replay_moves(5.0);
    const auto outcomes = f.records("outcome");
    CPPUNIT_ASSERT_EQUAL(size_t(2), outcomes.size());  // the arrived one is not ended again
    const json& ended = outcomes[1];
    CPPUNIT_ASSERT_EQUAL(slow, ended["id"].get<long>());
    CPPUNIT_ASSERT_EQUAL(std::string("superseded"), ended["reason"].get<std::string>());  // not blocked: under way
    CPPUNIT_ASSERT_EQUAL(std::string("end of the experiment"), ended["ended_by"].get<std::string>());
    CPPUNIT_ASSERT_EQUAL(1, ended["node"].get<int>());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(32.0, ended["due_s"].get<double>(), 1e-9);
    CPPUNIT_ASSERT(ended["y_m"].get<double>() > 160.0 && ended["y_m"].get<double>() < 800.0);  // where it was
    CPPUNIT_ASSERT_EQUAL(std::string("superseded"), f.session.outcome_of(slow));
    f.session.end_replay_moves(6.0);
    CPPUNIT_ASSERT_EQUAL(size_t(2), f.records("outcome").size());  // once
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(SessionTest);
