// mint-roomba-sim end to end: the tool prints its pty's slave path, the
// driver drives it on the wall clock, SIGTERM ends it cleanly; bad
// arguments are refused with a message.
#include <cppunit/extensions/HelperMacros.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "roomba/driver.hpp"
#include "roomba/fd_transport.hpp"

#ifndef MINT_ROOMBA_SIM
#error "MINT_ROOMBA_SIM must name the mint-roomba-sim executable"
#endif

using namespace mint;
using namespace mint::roomba;

extern char** environ;

namespace {

struct Child {
  pid_t pid = -1;
  int out = -1;  // its stdout
  int err = -1;  // its stderr
};

Child spawn(const std::vector<std::string>& args) {
  int out[2], err[2];
  CPPUNIT_ASSERT(pipe(out) == 0 && pipe(err) == 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err[1], 2);
  posix_spawn_file_actions_addclose(&fa, out[0]);
  posix_spawn_file_actions_addclose(&fa, err[0]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Child c;
  CPPUNIT_ASSERT_EQUAL(0, posix_spawn(&c.pid, args[0].c_str(), &fa, nullptr, argv.data(), environ));
  posix_spawn_file_actions_destroy(&fa);
  close(out[1]);
  close(err[1]);
  c.out = out[0];
  c.err = err[0];
  return c;
}

std::string read_line(int fd) {
  std::string line;
  char ch;
  while (read(fd, &ch, 1) == 1 && ch != '\n') line += ch;
  return line;
}

int wait_exit(pid_t pid) {
  int status = 0;
  for (int i = 0; i < 300; ++i) {  // at most 3 s
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);  // our own child only
  waitpid(pid, &status, 0);
  return -2;
}

}  // namespace

class SimToolTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(SimToolTest);
  CPPUNIT_TEST(driver_drives_the_tool_over_its_pty);
  CPPUNIT_TEST(bad_arguments_are_refused);
  CPPUNIT_TEST_SUITE_END();

 public:
  void driver_drives_the_tool_over_its_pty() {
    Child sim = spawn({MINT_ROOMBA_SIM, "--protocol", "sci", "--seed", "3", "--start", "10,20,0"});
    const std::string slave = read_line(sim.out);
    CPPUNIT_ASSERT_MESSAGE(slave, is_pty_slave(slave));
    {
      WallClock clock;
      DriverConfig cfg;
      cfg.initial_pose = {10, 20, 0};
      cfg.reply_timeout_s = 1.0;  // a loaded test machine may starve the tool for a while
      cfg.controller_timeout_s = 2.0;
      Driver driver(clock, open_serial(slave, 57600), cfg);
      driver.enqueue_translate(3, 150);
      bool moved = false;
      for (const double end = clock.now() + 10; clock.now() < end;) {
        driver.poll();
        moved = moved || driver.state() == DriverState::Moving;
        if ((moved && driver.pending_steps() == 0) || driver.state() == DriverState::Failed) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      CPPUNIT_ASSERT_MESSAGE(driver.failure_reason(), driver.state() == DriverState::Idle);
      CPPUNIT_ASSERT_DOUBLES_EQUAL(13.0, driver.pose().x, 0.1);
    }
    kill(sim.pid, SIGTERM);
    CPPUNIT_ASSERT_EQUAL(0, wait_exit(sim.pid));
    close(sim.out);
    close(sim.err);
  }

  void bad_arguments_are_refused() {
    Child sim = spawn({MINT_ROOMBA_SIM, "--start", "1,x,0"});
    CPPUNIT_ASSERT_EQUAL(2, wait_exit(sim.pid));
    const std::string message = read_line(sim.err);
    CPPUNIT_ASSERT_MESSAGE(message, message.find("--start needs a number, got 'x'") != std::string::npos);
    close(sim.out);
    close(sim.err);
  }
};
CPPUNIT_TEST_SUITE_REGISTRATION(SimToolTest);
