#pragma once
// The live view of a running experiment, as ns2-mint embeds it: a LiveLink
// (operator commands, pacing) and the ViewServer over the run's directory.
// `./mint run SCRIPT --view` asks for it through the environment.
#include <memory>
#include <string>

#include "view/live_link.hpp"
#include "view/server.hpp"

namespace mint::view {

class LiveView {
 public:
  // MINT_VIEW=ADDR:PORT (port 0: any free one) asks for a view; unset: null.
  // MINT_VIEW_TOKEN, MINT_VIEW_PACE (realtime, fast, pause; default
  // realtime) refine it. Writes the URL into RUN_DIR/view.url and prints
  // it. Throws std::runtime_error naming the variable or address at fault.
  static std::unique_ptr<LiveView> from_environment(const std::string& run_dir, bool virtual_time, double cycle_s,
                                                    LiveLink::Handlers handlers);
  LiveView(const ServerOptions& options, bool virtual_time, Pace pace, double answer_timeout_s,
           LiveLink::Handlers handlers);
  ~LiveView();  // answers waiting commands, ends the streams

  // The run's thread, each tracking cycle: operator commands, then pacing.
  void serve(double sim_now_s) { link_.serve(sim_now_s); }
  std::string url() const { return server_.url(); }

 private:
  LiveLink link_;
  ViewServer server_;
};

}  // namespace mint::view
