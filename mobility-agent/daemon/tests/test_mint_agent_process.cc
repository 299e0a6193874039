// The mint-agent executable as its own process: started on a testbed file,
// driven by a RemoteAgent over ipc://, stopped by SIGTERM; bad set-ups exit
// non-zero before serving.
#include <cppunit/extensions/HelperMacros.h>

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mobility-agent/daemon/remote_agent.hpp"
#include "tests/support/child_process.hpp"

using namespace mint::agent;
namespace fs = std::filesystem;

namespace {

using mint::testsupport::Child;
using mint::testsupport::TempDir;

std::string write_testbed(const fs::path& dir) {
  const auto file = dir / "testbed.yaml";
  std::ofstream(file) << "arena: {width_in: 144, height_in: 120}\n"
                         "pose_source: ground-truth\n"
                         "robots:\n"
                         "  - {id: r0, tag: \"builtin:0\", start: [20, 20, 0]}\n";
  return file.string();
}

// Retries the Hello until the freshly started process answers.
std::unique_ptr<RemoteAgent> connect_when_up(const std::string& endpoint) {
  RemoteAgentOptions options;
  options.timeout_ms = 250;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    try {
      return std::make_unique<RemoteAgent>(endpoint, options);
    } catch (const std::runtime_error&) {
      if (std::chrono::steady_clock::now() > give_up) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

}  // namespace

class MintAgentProcessTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(MintAgentProcessTest);
  CPPUNIT_TEST(serves_a_move_and_stops_on_sigterm);
  CPPUNIT_TEST(refuses_unencrypted_non_loopback_bind);
  CPPUNIT_TEST(bad_testbed_file_exits_nonzero);
  CPPUNIT_TEST_SUITE_END();

 public:
  void serves_a_move_and_stops_on_sigterm() {
    TempDir dir;
    const std::string endpoint = "ipc://" + (dir.path / "agent.sock").string();
    Child agent({MINT_AGENT_BIN, "--testbed", write_testbed(dir.path), "--bind", endpoint}, dir.path / "agent.log");
    {  // an assertion that fails here leaves the agent to Child's destructor (SIGKILL)
      auto remote = connect_when_up(endpoint);
      CPPUNIT_ASSERT(PoseOrigin::GroundTruth == remote->pose_source());
      remote->submit({1, "r0", {45.4, 20}, 254.0, 0.0});  // 25.4 in at 10 in/s: ~2.5 s
      MoveOutcome outcome;
      for (int k = 1; k <= 200 && remote->busy(); ++k)
        for (const auto& o : remote->advance_to(k * 0.05).outcomes) outcome = o;
      CPPUNIT_ASSERT(outcome.arrived);
      CPPUNIT_ASSERT_EQUAL(1L, outcome.id);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(45.4, outcome.final_pose.x, 0.1);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(2.5, outcome.t_s, 0.1);
    }
    agent.signal(SIGTERM);
    CPPUNIT_ASSERT_EQUAL(0, agent.wait_exit());
  }

  void refuses_unencrypted_non_loopback_bind() {
    TempDir dir;
    Child agent({MINT_AGENT_BIN, "--testbed", write_testbed(dir.path), "--bind", "tcp://0.0.0.0:5599"},
                dir.path / "agent.log");
    CPPUNIT_ASSERT_EQUAL(1, agent.wait_exit());
  }

  void bad_testbed_file_exits_nonzero() {
    TempDir dir;
    Child missing({MINT_AGENT_BIN, "--testbed", (dir.path / "missing.yaml").string()}, dir.path / "missing.log");
    CPPUNIT_ASSERT_EQUAL(1, missing.wait_exit());
    Child bad_flag({MINT_AGENT_BIN, "--no-such-flag"}, dir.path / "flag.log");
    CPPUNIT_ASSERT_EQUAL(2, bad_flag.wait_exit());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(MintAgentProcessTest);
