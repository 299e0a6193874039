// Real-time mode: the wrapped testbed runs on its own thread on the wall
// clock; the simulation drains only what is due; every pose carries the
// wall time of its capture; a testbed that throws stops the loop with a
// fault report instead of taking the simulation down.
#include <cppunit/extensions/HelperMacros.h>

#include <poll.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "mobility-agent/kinematic_agent.hpp"
#include "mobility-agent/realtime_agent.hpp"
#include "mobility-agent/tests/one_robot_testbed.hpp"

using namespace mint;
using namespace mint::agent;

using testing::one_robot;

namespace {

// Fails on its third cycle.
class BrokenTestbed final : public MobilityAgent {
 public:
  void submit(const MoveRequest&) override {}
  StepReport advance_to(double) override {
    if (++calls_ == 3) throw std::runtime_error("camera cam0 is gone");
    return {};
  }
  std::optional<PoseReport> last_pose(const std::string&) const override { return std::nullopt; }
  bool busy() const override { return true; }
  PoseOrigin pose_source() const override { return PoseOrigin::GroundTruth; }
  void operator_stop(const std::string&) override { stopped_ = true; }
  void operator_resume(const std::string&) override { stopped_ = false; }
  bool operator_stopped() const override { return stopped_; }

 private:
  int calls_ = 0;
  bool stopped_ = false;
};

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

bool readable(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  return poll(&p, 1, timeout_ms) == 1 && (p.revents & POLLIN);
}

}  // namespace

class RealTimeAgentTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(RealTimeAgentTest);
  CPPUNIT_TEST(runs_on_the_wall_clock_and_stamps_captures);
  CPPUNIT_TEST(drains_only_what_is_due);
  CPPUNIT_TEST(a_failing_testbed_is_reported_not_fatal);
  CPPUNIT_TEST(the_ready_descriptor_wakes_a_waiting_loop);
  CPPUNIT_TEST(a_full_outbox_drops_poses_keeps_outcomes_and_says_so);
  CPPUNIT_TEST_SUITE_END();

 public:
  void runs_on_the_wall_clock_and_stamps_captures() {
    RealTimeAgent agent(std::make_unique<KinematicAgent>(one_robot()), 0.05);
    agent.advance_to(0.0);  // starts the clock: simulation 0 = now
    const double wall0 = monotonic_now_s();
    // 10 in at 254 mm/s: 1 s of driving (straight ahead, no turn).
    agent.submit({1, "r0", {30, 20}, 254.0, 0.0});
    bool arrived = false;
    double arrived_at_wall = 0;
    int poses = 0;
    for (int i = 0; i < 300 && !arrived; ++i) {
      sleep_s(0.01);
      const double t = monotonic_now_s() - wall0;
      const StepReport r = agent.advance_to(t);
      for (const PoseReport& p : r.poses) {
        ++poses;
        CPPUNIT_ASSERT(p.t_s <= t + 1e-6);
        CPPUNIT_ASSERT_MESSAGE("captured_wall_s stamped", p.captured_wall_s >= wall0 - 0.01);
        CPPUNIT_ASSERT(p.captured_wall_s <= monotonic_now_s());
        // Cycles on the 50 ms grid.
        CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, std::remainder(p.t_s, 0.05), 1e-6);
      }
      for (const MoveOutcome& o : r.outcomes) {
        arrived = o.arrived;
        arrived_at_wall = monotonic_now_s() - wall0;
      }
    }
    CPPUNIT_ASSERT(arrived);
    CPPUNIT_ASSERT(poses >= 15);
    CPPUNIT_ASSERT_MESSAGE("arrived after " + std::to_string(arrived_at_wall) + " s of wall clock",
                           arrived_at_wall > 0.9 && arrived_at_wall < 1.6);
  }

  void drains_only_what_is_due() {
    RealTimeAgent agent(std::make_unique<KinematicAgent>(one_robot()), 0.05);
    agent.advance_to(0.0);
    agent.submit({1, "r0", {40, 20}, 254.0, 0.0});
    sleep_s(0.5);
    // The wall clock is at 0.5 s, but the simulation only asks up to 0.2 s.
    const StepReport early = agent.advance_to(0.2);
    CPPUNIT_ASSERT(!early.poses.empty());
    for (const PoseReport& p : early.poses) CPPUNIT_ASSERT(p.t_s <= 0.2 + 1e-6);
    const StepReport later = agent.advance_to(0.45);
    CPPUNIT_ASSERT(!later.poses.empty());
    for (const PoseReport& p : later.poses) CPPUNIT_ASSERT(p.t_s > 0.2 && p.t_s <= 0.45 + 1e-6);
  }

  void a_failing_testbed_is_reported_not_fatal() {
    RealTimeAgent agent(std::make_unique<BrokenTestbed>(), 0.02);
    agent.advance_to(0.0);
    sleep_s(0.2);
    const StepReport r = agent.advance_to(1.0);
    bool fault = false;
    for (const AgentEvent& e : r.events)
      fault = fault || (e.kind == EventKind::Fault && e.detail.find("camera cam0 is gone") != std::string::npos);
    CPPUNIT_ASSERT(fault);
    CPPUNIT_ASSERT(!agent.busy());
  }

  // A simulation that stops draining (a long Tcl handler, a stopped
  // process) does not grow the outbox without bound: old cycles' poses go,
  // the move's outcome stays, and an "overflow" event says what was lost.
  void a_full_outbox_drops_poses_keeps_outcomes_and_says_so() {
    RealTimeAgent agent(std::make_unique<KinematicAgent>(one_robot()), 0.01, 5);
    agent.advance_to(0.0);
    agent.submit({1, "r0", {25, 20}, 254.0, 0.0});  // 5 in: well under a second
    sleep_s(1.5);                                   // ~150 cycles, nobody draining
    const StepReport r = agent.advance_to(100.0);
    CPPUNIT_ASSERT_MESSAGE("dropped " + std::to_string(agent.dropped_cycles()), agent.dropped_cycles() > 20);  // cycles with a report: the move and static poses
    bool arrived = false, overflow = false;
    for (const MoveOutcome& o : r.outcomes) arrived = arrived || (o.id == 1 && o.arrived);
    for (const AgentEvent& e : r.events)
      overflow = overflow || (e.kind == EventKind::Overflow && e.detail.find("dropped") != std::string::npos);
    CPPUNIT_ASSERT_MESSAGE("the outcome survives the overflow", arrived);
    CPPUNIT_ASSERT_MESSAGE("the overflow is reported", overflow);
    CPPUNIT_ASSERT_MESSAGE(std::to_string(r.poses.size()) + " poses kept", r.poses.size() <= 5 * 2);
    const StepReport again = agent.advance_to(101.0);
    for (const AgentEvent& e : again.events) CPPUNIT_ASSERT_MESSAGE("reported once", e.kind != EventKind::Overflow);
  }

  // ns-2's RealTime scheduler sleeps in Tcl's notifier on this descriptor:
  // it must wake as a cycle's report is queued, stay quiet once everything
  // was taken, and stay readable while a queued report is not yet due.
  void the_ready_descriptor_wakes_a_waiting_loop() {
    RealTimeAgent agent(std::make_unique<KinematicAgent>(one_robot()), 0.05);
    const int fd = agent.reports_ready_fd();
    CPPUNIT_ASSERT(fd >= 0);
    CPPUNIT_ASSERT_EQUAL(-1, KinematicAgent(one_robot()).reports_ready_fd());  // lockstep: nothing to wait on
    agent.advance_to(0.0);  // the start-up catch-up is taken at once
    CPPUNIT_ASSERT_MESSAGE("nothing queued after the catch-up was taken", !readable(fd, 0));
    const double wall0 = monotonic_now_s();
    agent.submit({1, "r0", {40, 20}, 254.0, 0.0});
    CPPUNIT_ASSERT_MESSAGE("the first cycle (due at 50 ms) wakes the loop", readable(fd, 1000));
    const double woke_after_s = monotonic_now_s() - wall0;
    CPPUNIT_ASSERT_MESSAGE("woke after " + std::to_string(woke_after_s) + " s", woke_after_s < 0.5);
    sleep_s(0.2);  // several cycles queued
    const StepReport partial = agent.advance_to(0.05);
    CPPUNIT_ASSERT(!partial.poses.empty());
    CPPUNIT_ASSERT_MESSAGE("later cycles still queued", readable(fd, 0));
    const StepReport rest = agent.advance_to(monotonic_now_s() - wall0 + 0.05);
    CPPUNIT_ASSERT(!rest.poses.empty());
    for (const PoseReport& p : rest.poses) CPPUNIT_ASSERT(p.t_s > 0.05);
    // 20 in at 254 mm/s: arrived after 2 s; from then on nothing happens,
    // so nothing wakes the loop.
    bool arrived = false;
    for (int i = 0; i < 60 && !arrived; ++i) {
      if (!readable(fd, 100)) continue;
      for (const MoveOutcome& o : agent.advance_to(monotonic_now_s() - wall0 + 0.05).outcomes) arrived = o.arrived;
    }
    CPPUNIT_ASSERT(arrived);
    agent.advance_to(monotonic_now_s() - wall0 + 0.05);
    CPPUNIT_ASSERT_MESSAGE("an idle testbed does not wake the loop", !readable(fd, 200));
    CPPUNIT_ASSERT(!agent.busy());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(RealTimeAgentTest);
