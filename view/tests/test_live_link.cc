// LiveLink: operator commands reach the run's thread at its next cycle,
// a stop the run does not take in time falls back (and still latches when
// the run comes back), pause holds the run until it is lifted, real-time
// pacing keeps simulated time to the wall clock, and the end answers waiters.
#include <cppunit/extensions/HelperMacros.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "view/live_link.hpp"

using mint::view::LiveLink;
using mint::view::Pace;

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Calls {
  std::atomic<int> stops{0}, resumes{0}, fallbacks{0};
  std::atomic<int> keep_on{0}, keep_off{0}, pictures{0};
  LiveLink::Handlers handlers() {
    LiveLink::Handlers h;
    h.stop = [this] { ++stops; };
    h.resume = [this] { ++resumes; };
    h.stop_without_run = [this] {
      ++fallbacks;
      return std::string("stopped the nodeds");
    };
    h.keep_camera = [this](bool on) { ++(on ? keep_on : keep_off); };
    h.camera_jpeg = [this](const std::string& camera, std::string& jpeg) -> std::string {
      if (camera != "cam0") return "no camera '" + camera + "'";
      ++pictures;
      jpeg = "JPEG of " + camera;
      return "";
    };
    return h;
  }
};

}  // namespace

class LiveLinkTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(LiveLinkTest);
  CPPUNIT_TEST(stop_is_applied_by_the_run_thread_and_latches);
  CPPUNIT_TEST(unanswered_stop_falls_back_and_still_latches);
  CPPUNIT_TEST(pause_holds_the_run_until_lifted);
  CPPUNIT_TEST(stop_reaches_a_paused_run);
  CPPUNIT_TEST(real_time_pace_follows_the_wall_clock);
  CPPUNIT_TEST(real_time_runs_cannot_be_paced);
  CPPUNIT_TEST(end_answers_and_refuses);
  CPPUNIT_TEST(camera_rois_are_kept_only_while_a_page_asks);
  CPPUNIT_TEST(camera_request_reaches_a_paused_run);
  CPPUNIT_TEST_SUITE_END();

 public:
  // The camera panel: the run's thread answers; the tracker is told to keep
  // ROIs at the first request and to stop kCameraInterestS after the last.
  void camera_rois_are_kept_only_while_a_page_asks() {
    Calls calls;
    LiveLink link(true, Pace::Fast, 5.0, calls.handlers());
    std::atomic<bool> done{false};
    std::thread run([&] {
      for (double t = 0; !done; t += 0.05) {
        link.serve(t);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    CPPUNIT_ASSERT_EQUAL(0, calls.keep_on.load());  // no page asked: nothing kept
    std::string jpeg;
    CPPUNIT_ASSERT_EQUAL(std::string(), link.camera_jpeg("cam0", jpeg));
    CPPUNIT_ASSERT_EQUAL(std::string("JPEG of cam0"), jpeg);
    CPPUNIT_ASSERT_EQUAL(1, calls.keep_on.load());
    std::string none;
    CPPUNIT_ASSERT_EQUAL(std::string("no camera 'cam9'"), link.camera_jpeg("cam9", none));
    CPPUNIT_ASSERT(none.empty());
    CPPUNIT_ASSERT_EQUAL(1, calls.keep_on.load());  // still asked: kept on, not toggled
    const double asked = now_s();
    while (calls.keep_off.load() == 0 && now_s() - asked < LiveLink::kCameraInterestS + 2.0)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double off_after = now_s() - asked;
    done = true;
    run.join();
    CPPUNIT_ASSERT_EQUAL(1, calls.keep_off.load());
    CPPUNIT_ASSERT(off_after >= LiveLink::kCameraInterestS - 0.1 && off_after < LiveLink::kCameraInterestS + 1.0);
    CPPUNIT_ASSERT_EQUAL(1, calls.pictures.load());  // cam9 was refused by the handler
  }

  void camera_request_reaches_a_paused_run() {
    Calls calls;
    LiveLink link(true, Pace::Paused, 5.0, calls.handlers());
    std::thread run([&] { link.serve(1.0); });  // holds while paused
    std::string jpeg;
    const double t0 = now_s();
    CPPUNIT_ASSERT_EQUAL(std::string(), link.camera_jpeg("cam0", jpeg));
    CPPUNIT_ASSERT(now_s() - t0 < 1.0);
    CPPUNIT_ASSERT_EQUAL(std::string("JPEG of cam0"), jpeg);
    CPPUNIT_ASSERT_EQUAL(std::string(), link.set_pace(Pace::Fast));
    run.join();
  }

  void stop_is_applied_by_the_run_thread_and_latches() {
    Calls calls;
    LiveLink link(true, Pace::Fast, 5.0, calls.handlers());
    std::atomic<bool> done{false};
    std::thread run([&] {
      for (double t = 0; !done; t += 0.05) {
        link.serve(t);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    CPPUNIT_ASSERT_EQUAL(std::string(), link.stop());
    CPPUNIT_ASSERT_EQUAL(1, calls.stops.load());
    CPPUNIT_ASSERT(link.state().stopped);
    CPPUNIT_ASSERT_EQUAL(std::string(), link.stop());  // already latched: no second halt
    CPPUNIT_ASSERT_EQUAL(1, calls.stops.load());
    CPPUNIT_ASSERT_EQUAL(std::string(), link.resume());
    CPPUNIT_ASSERT_EQUAL(1, calls.resumes.load());
    CPPUNIT_ASSERT(!link.state().stopped);
    CPPUNIT_ASSERT_EQUAL(0, calls.fallbacks.load());
    done = true;
    run.join();
  }

  void unanswered_stop_falls_back_and_still_latches() {
    Calls calls;
    LiveLink link(true, Pace::Fast, 0.1, calls.handlers());
    const std::string answer = link.stop();  // no run thread serving
    CPPUNIT_ASSERT(answer.find("did not answer") != std::string::npos);
    CPPUNIT_ASSERT(answer.find("stopped the nodeds") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(1, calls.fallbacks.load());
    CPPUNIT_ASSERT_EQUAL(0, calls.stops.load());
    link.serve(1.0);  // the run comes back: the latch is applied
    CPPUNIT_ASSERT_EQUAL(1, calls.stops.load());
    CPPUNIT_ASSERT(link.state().stopped);
  }

  void pause_holds_the_run_until_lifted() {
    Calls calls;
    LiveLink link(true, Pace::Fast, 5.0, calls.handlers());
    CPPUNIT_ASSERT_EQUAL(std::string(), link.set_pace(Pace::Paused));
    auto served = std::async(std::launch::async, [&] { link.serve(2.0); });
    CPPUNIT_ASSERT(served.wait_for(std::chrono::milliseconds(200)) == std::future_status::timeout);
    CPPUNIT_ASSERT_EQUAL(std::string(), link.set_pace(Pace::Fast));
    CPPUNIT_ASSERT(served.wait_for(std::chrono::seconds(2)) == std::future_status::ready);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, link.state().sim_time_s, 1e-12);
  }

  void stop_reaches_a_paused_run() {
    Calls calls;
    LiveLink link(true, Pace::Paused, 5.0, calls.handlers());
    auto served = std::async(std::launch::async, [&] { link.serve(0.0); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CPPUNIT_ASSERT_EQUAL(std::string(), link.stop());
    CPPUNIT_ASSERT_EQUAL(1, calls.stops.load());
    CPPUNIT_ASSERT(served.wait_for(std::chrono::milliseconds(100)) == std::future_status::timeout);  // still paused
    link.set_pace(Pace::Fast);
    served.get();
  }

  void real_time_pace_follows_the_wall_clock() {
    Calls calls;
    LiveLink link(true, Pace::RealTime, 5.0, calls.handlers());
    const double t0 = now_s();
    for (int i = 0; i <= 10; ++i) link.serve(3.0 + 0.03 * i);  // 0.3 s of simulation
    const double took = now_s() - t0;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.3, took, 0.1);
  }

  void real_time_runs_cannot_be_paced() {
    Calls calls;
    LiveLink link(false, Pace::Paused, 5.0, calls.handlers());
    CPPUNIT_ASSERT(link.state().pace == Pace::RealTime);
    CPPUNIT_ASSERT(link.set_pace(Pace::Paused).find("cannot be paced") != std::string::npos);
    const double t0 = now_s();
    link.serve(100.0);  // never waits: the wall clock paces it
    CPPUNIT_ASSERT(now_s() - t0 < 0.05);
  }

  void end_answers_and_refuses() {
    Calls calls;
    LiveLink link(true, Pace::Fast, 10.0, calls.handlers());
    auto answer = std::async(std::launch::async, [&] { return link.stop(); });  // nobody serves
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    link.end();
    CPPUNIT_ASSERT(answer.wait_for(std::chrono::seconds(1)) == std::future_status::ready);
    CPPUNIT_ASSERT(answer.get().find("the run ended first") == 0);
    CPPUNIT_ASSERT_EQUAL(std::string("the run is over"), link.stop());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(LiveLinkTest);
