#include "view/stop_nodeds.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

extern char** environ;

namespace mint::view {
namespace {

std::string mint_stop_path() {
  if (const char* dir = std::getenv("MINT_BIN_DIR"); dir && *dir) return std::string(dir) + "/mint-stop";
  std::vector<char> exe(4096);
  const ssize_t n = readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  if (n <= 0) return "mint-stop";
  const std::string self(exe.data(), static_cast<std::size_t>(n));
  return self.substr(0, self.find_last_of('/')) + "/../bin/mint-stop";  // build/ns-2.35/ns or build/bin/mint-view
}

}  // namespace

std::string stop_nodeds(const std::string& testbed_file, double timeout_s) {
  const std::string tool = mint_stop_path();
  if (access(tool.c_str(), X_OK) != 0) return "no " + tool + " to reach the nodeds: stop the robots by hand";
  std::vector<char*> argv{const_cast<char*>(tool.c_str()), const_cast<char*>(testbed_file.c_str()), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    return "could not start " + tool + ": stop the robots by hand";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return tool + " did not finish within " + std::to_string(timeout_s) + " s: stop the robots by hand";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "mint-stop sent STOP_NOW to the testbed's nodeds";
  return tool + " failed (status " + std::to_string(status) + "): stop the robots by hand";
}

}  // namespace mint::view
