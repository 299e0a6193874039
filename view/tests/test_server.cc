// The view's HTTP server over a run directory: the page and the log in
// chunks, the token off loopback, controls guarded against other origins,
// and the live stream passing new records (poses thinned to the latest per
// robot) as the log grows.
#include <cppunit/extensions/HelperMacros.h>

#include <httplib.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "view/server.hpp"

using mint::view::ServerOptions;
using mint::view::ViewServer;

namespace {

struct RunDir {
  std::string path = "/tmp/mint-view-server-" + std::to_string(getpid());
  RunDir() {
    std::system(("mkdir -p " + path).c_str());
    std::ofstream(path + "/mint.jsonl")
        << R"({"t":0,"type":"testbed","cycle_ms":20,"arena":{"width_in":144,"height_in":120}})"
        << "\n";
  }
  ~RunDir() { std::system(("rm -rf " + path).c_str()); }
  void append(const std::string& line) {
    std::ofstream out(path + "/mint.jsonl", std::ios::app);
    out << line << "\n";
  }
};

ServerOptions options_for(const RunDir& dir) {
  ServerOptions o;
  o.run_dir = dir.path;
  o.port = 0;
  return o;
}

// A scripted run's controls, recording what the server asked for.
struct FakeControl : mint::view::RunControl {
  mint::view::RunState s;
  int stops = 0;
  mint::view::RunState state() const override { return s; }
  std::string stop() override {
    ++stops;
    s.stopped = true;
    return "";
  }
  std::string resume() override {
    s.stopped = false;
    return "";
  }
  std::string set_pace(mint::view::Pace p) override {
    s.pace = p;
    return "";
  }
};

}  // namespace

class ServerTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ServerTest);
  CPPUNIT_TEST(serves_the_page_and_the_log);
  CPPUNIT_TEST(bad_offset_is_a_400_naming_it);
  CPPUNIT_TEST(token_is_required_off_loopback_and_checked);
  CPPUNIT_TEST(controls_need_the_header_and_a_live_run);
  CPPUNIT_TEST(stream_passes_new_records_and_thins_poses);
  CPPUNIT_TEST_SUITE_END();

 public:
  void serves_the_page_and_the_log() {
    RunDir dir;
    ViewServer server(options_for(dir), nullptr);
    server.start();
    httplib::Client client("127.0.0.1", server.port());
    auto page = client.Get("/");
    CPPUNIT_ASSERT(page && page->status == 200);
    CPPUNIT_ASSERT(page->body.find("view.js") != std::string::npos);
    auto js = client.Get("/view.js");
    CPPUNIT_ASSERT(js && js->status == 200 && js->body.find("EventSource") != std::string::npos);
    auto log = client.Get("/api/log?from=0");
    CPPUNIT_ASSERT(log && log->status == 200);
    CPPUNIT_ASSERT(log->body.find("\"type\":\"testbed\"") != std::string::npos);
    const std::string next = log->get_header_value("X-Next-Offset");
    CPPUNIT_ASSERT_EQUAL(std::to_string(log->body.size()), next);
    dir.append(R"({"t":1,"type":"request","id":1})");
    auto more = client.Get(("/api/log?from=" + next).c_str());
    CPPUNIT_ASSERT_EQUAL(std::string("{\"t\":1,\"type\":\"request\",\"id\":1}\n"), more->body);
    auto info = client.Get("/api/info");
    CPPUNIT_ASSERT(info->body.find("\"live\":false") != std::string::npos);
  }

  void bad_offset_is_a_400_naming_it() {
    RunDir dir;
    ViewServer server(options_for(dir), nullptr);
    server.start();
    httplib::Client client("127.0.0.1", server.port());
    auto res = client.Get("/api/log?from=abc");
    CPPUNIT_ASSERT(res && res->status == 400);
    CPPUNIT_ASSERT(res->body.find("from must be a byte offset, not 'abc'") != std::string::npos);
    auto frac = client.Get("/api/stream?fraction=2");
    CPPUNIT_ASSERT(frac && frac->status == 400);
  }

  void token_is_required_off_loopback_and_checked() {
    RunDir dir;
    ServerOptions open = options_for(dir);
    open.bind = "0.0.0.0";
    ViewServer refused(open, nullptr);
    CPPUNIT_ASSERT_THROW(refused.start(), std::runtime_error);
    ServerOptions guarded = options_for(dir);
    guarded.token = "s3cret";
    ViewServer server(guarded, nullptr);
    server.start();
    CPPUNIT_ASSERT(server.url().find("?token=s3cret") != std::string::npos);
    httplib::Client client("127.0.0.1", server.port());
    CPPUNIT_ASSERT_EQUAL(403, client.Get("/api/log")->status);
    CPPUNIT_ASSERT_EQUAL(403, client.Get("/api/log?token=wrong")->status);
    CPPUNIT_ASSERT_EQUAL(200, client.Get("/api/log?token=s3cret")->status);
    CPPUNIT_ASSERT_EQUAL(200, client.Get("/", {{"X-Mint-Token", "s3cret"}})->status);
  }

  void controls_need_the_header_and_a_live_run() {
    RunDir dir;
    FakeControl control;
    control.s.live = true;
    control.s.can_pace = true;
    ViewServer server(options_for(dir), &control);
    server.start();
    httplib::Client client("127.0.0.1", server.port());
    CPPUNIT_ASSERT_EQUAL(403, client.Post("/api/stop")->status);  // a plain cross-origin form post
    CPPUNIT_ASSERT_EQUAL(0, control.stops);
    const httplib::Headers h{{"X-Mint-Control", "1"}};
    auto res = client.Post("/api/stop", h, "", "text/plain");
    CPPUNIT_ASSERT_EQUAL(200, res->status);
    CPPUNIT_ASSERT(res->body.find("\"stopped\":true") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(1, control.stops);
    CPPUNIT_ASSERT_EQUAL(409, client.Post("/api/pace?mode=slow", h, "", "text/plain")->status);
    CPPUNIT_ASSERT_EQUAL(200, client.Post("/api/pace?mode=pause", h, "", "text/plain")->status);
    CPPUNIT_ASSERT(control.s.pace == mint::view::Pace::Paused);

    ViewServer replay(options_for(dir), nullptr);
    replay.start();
    httplib::Client replay_client("127.0.0.1", replay.port());
    CPPUNIT_ASSERT_EQUAL(409, replay_client.Post("/api/stop", h, "", "text/plain")->status);
  }

  void stream_passes_new_records_and_thins_poses() {
    RunDir dir;
    FakeControl control;
    control.s.live = true;
    ViewServer server(options_for(dir), &control);
    server.start();
    std::string received;
    std::thread writer([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::string batch;
      for (int i = 0; i < 50; ++i)
        batch += R"({"t":)" + std::to_string(i) + R"(,"type":"pose","robot":"r0","x_in":)" + std::to_string(i) + "}\n";
      batch += R"({"t":50,"type":"outcome","id":1,"robot":"r0"})";
      dir.append(batch);
    });
    httplib::Client client("127.0.0.1", server.port());
    const auto t0 = std::chrono::steady_clock::now();
    client.Get("/api/stream?from=0", [&](const char* data, size_t n) {
      received.append(data, n);
      const bool enough = received.find("\"type\":\"outcome\"") != std::string::npos;
      return !enough && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5);
    });
    writer.join();
    CPPUNIT_ASSERT(received.find("event: state") != std::string::npos);
    CPPUNIT_ASSERT(received.find("\"type\":\"testbed\"") != std::string::npos);
    CPPUNIT_ASSERT(received.find("\"type\":\"outcome\"") != std::string::npos);
    // The 50 poses arrived in one read of the log: only the latest is sent.
    std::size_t poses = 0;
    for (std::size_t at = received.find("\"type\":\"pose\""); at != std::string::npos;
         at = received.find("\"type\":\"pose\"", at + 1))
      ++poses;
    CPPUNIT_ASSERT_EQUAL(std::size_t(1), poses);
    CPPUNIT_ASSERT(received.find("\"x_in\":49") != std::string::npos);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ServerTest);
