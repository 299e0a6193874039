#pragma once
// The browser view's HTTP server (cpp-httplib, on its own threads): the
// page, a run's files as they grow, server-sent events for a live run, and
// the operator's controls when a RunControl is given. It binds 127.0.0.1
// unless told otherwise and refuses any other address without a token.
#include <memory>
#include <string>

#include "view/live_link.hpp"

namespace mint::view {

struct ServerOptions {
  std::string run_dir;  // holds mint.jsonl and trace.tr (they may not exist yet)
  std::string bind = "127.0.0.1";
  int port = 8470;    // 0: any free port
  std::string token;  // required by every request when set; required off loopback
};

// True for 127.0.0.0/8, ::1 and localhost.
bool is_loopback_address(const std::string& address);

class ViewServer {
 public:
  // control may be null (a finished run: no controls); it must outlive the server.
  ViewServer(ServerOptions options, RunControl* control);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds and serves on a thread of its own. Throws std::runtime_error
  // naming the address when it cannot bind or would be open off loopback.
  void start();
  // Ends the streams and the server; called by the destructor.
  void stop();
  int port() const;
  // Where to point a browser (with the token when one is set).
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mint::view
