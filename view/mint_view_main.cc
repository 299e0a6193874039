// mint-view: serves the browser view of a finished run (`./mint view
// out/NAME`) until Ctrl-C or SIGTERM.
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "mint/cli_args.hpp"
#include "view/server.hpp"

namespace {

const char* const kUsage = R"(usage: mint-view RUN_DIR [options]
Serves the browser view of a run: RUN_DIR holds its mint.jsonl and trace.tr
(./mint run writes them into out/NAME). Open the printed URL; Ctrl-C ends it.
  --bind ADDR      address to listen on (default 127.0.0.1); any other than
                   loopback needs --token
  --port N         port (default 8470; 0 = any free port)
  --token TEXT     every request must carry it (the printed URL does)
  --url-file FILE  also write the URL into FILE (for scripts and tests)
)";

}  // namespace

int main(int argc, char** argv) {
  mint::view::ServerOptions options;
  std::string url_file;
  try {
    mint::cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.help()) {
        std::cout << kUsage;
        return 0;
      }
      if (args.take("--bind", options.bind) || args.take("--token", options.token) || args.take("--url-file", url_file))
        continue;
      if (args.flag() == "--port") {
        options.port = static_cast<int>(args.integer(0, 65535));
      } else if (args.flag().rfind("--", 0) != 0 && options.run_dir.empty()) {
        options.run_dir = args.flag();
      } else {
        throw args.unknown();
      }
    }
    if (options.run_dir.empty()) throw mint::cli::UsageError("which run? give its directory (out/NAME)");
  } catch (const mint::cli::UsageError& e) {
    std::cerr << "mint-view: " << e.what() << "\n" << kUsage;
    return 2;
  }
  while (options.run_dir.size() > 1 && options.run_dir.back() == '/') options.run_dir.pop_back();
  struct stat st {};
  if (stat((options.run_dir + "/mint.jsonl").c_str(), &st) != 0) {
    std::cerr << "mint-view: " << options.run_dir << "/mint.jsonl does not exist (run the experiment first)\n";
    return 1;
  }
  // The server's threads inherit the blocked signals; this thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  mint::view::ViewServer server(options, nullptr);
  try {
    server.start();
  } catch (const std::exception& e) {
    std::cerr << "mint-view: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "mint-view: " << options.run_dir << " at " << server.url() << " (Ctrl-C ends it)\n";
  if (!url_file.empty()) {
    std::ofstream(url_file) << server.url() << "\n";
  }
  int received = 0;
  sigwait(&signals, &received);
  server.stop();
  return 0;
}
