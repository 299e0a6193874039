#include "view/live_view.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "mint/cli_args.hpp"

namespace mint::view {

LiveView::LiveView(const ServerOptions& options, bool virtual_time, Pace pace, double answer_timeout_s,
                   LiveLink::Handlers handlers)
    : link_(virtual_time, pace, answer_timeout_s, std::move(handlers)), server_(options, &link_) {
  server_.start();
}

LiveView::~LiveView() {
  link_.end();
  server_.stop();
}

std::unique_ptr<LiveView> LiveView::from_environment(const std::string& run_dir, bool virtual_time, double cycle_s,
                                                     LiveLink::Handlers handlers) {
  const char* spec = std::getenv("MINT_VIEW");
  if (!spec || !*spec) return nullptr;
  const std::string text = spec;
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::runtime_error("MINT_VIEW must be ADDRESS:PORT (e.g. 127.0.0.1:8470), not '" + text + "'");
  ServerOptions options;
  options.run_dir = run_dir;
  options.bind = text.substr(0, colon);
  try {
    options.port = static_cast<int>(cli::parse_integer(text.substr(colon + 1), "MINT_VIEW's port", 0, 65535));
  } catch (const cli::UsageError& e) {
    throw std::runtime_error(e.what());
  }
  if (const char* token = std::getenv("MINT_VIEW_TOKEN")) options.token = token;
  Pace pace = Pace::RealTime;
  if (const char* p = std::getenv("MINT_VIEW_PACE"); p && *p) {
    const auto parsed = parse_pace(p);
    if (!parsed)
      throw std::runtime_error(std::string("MINT_VIEW_PACE must be realtime, fast or pause, not '") + p + "'");
    pace = *parsed;
  }
  // A command waits this long for the run's thread: a few cycles, and a
  // full scan (about 300 ms under load) on top.
  const double answer_timeout_s = 1.0 + 10.0 * cycle_s;
  auto view = std::make_unique<LiveView>(options, virtual_time, pace, answer_timeout_s, std::move(handlers));
  std::ofstream(run_dir + "/view.url") << view->url() << "\n";
  std::fprintf(stderr, "mint: live view at %s\n", view->url().c_str());
  return view;
}

}  // namespace mint::view
