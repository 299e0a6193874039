// mint-air: the test rig's channel between the robots' radios (see
// radio/channel_emulator.hpp). Runs in the rig's "air" network namespace.
#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "radio/channel_emulator.hpp"

namespace {

const char* kUsage = R"(usage: mint-air --link ROBOT=IF [--link ROBOT=IF ...] --positions MINT_JSONL [options]

The test rig's air: carries the radio daemons' frames between the interfaces
IF (the air-side ends of the robots' veth pairs), each frame to every other
robot within range of the sender at the robots' tracked positions, read from
the experiment's mint.jsonl as it grows.

  --link ROBOT=IF     robot id (as in the testbed file) and its interface
  --positions FILE    the experiment's mint.jsonl (may not exist yet)
  --range-in R        reach between two robots, arena inches (default 40)
  --loss P            loss probability within range, [0, 1) (default 0)
  --port N            the radio daemons' UDP port (default 5600)
  --seed N            loss draws (default 1)
  --stats FILE        on exit: JSON with per-pair counts and every change
                      of a pair's reachability (experiment time)
  --help              this text
)";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using namespace mint;
  try {
    std::vector<radio::AirLink> links;
    radio::RangeModel model;
    std::string positions, stats, link;
    uint16_t port = 5600;
    uint64_t seed = 1;
    cli::FlagReader args(argc, argv);
    while (args.next()) {
      if (args.take("--positions", positions) || args.take("--stats", stats)) continue;
      if (args.help()) {
        std::cout << kUsage;
        return 0;
      }
      if (args.take("--link", link)) {
        const auto eq = link.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == link.size())
          throw cli::UsageError("--link needs ROBOT=INTERFACE, got '" + link + "'");
        links.push_back({link.substr(0, eq), link.substr(eq + 1)});
      } else if (args.flag() == "--range-in") {
        model.range_in = args.number();
        if (!(model.range_in > 0)) throw cli::UsageError("--range-in must be positive");
      } else if (args.flag() == "--loss") {
        model.loss_in_range = args.number();
        if (!(model.loss_in_range >= 0 && model.loss_in_range < 1)) throw cli::UsageError("--loss must be in [0, 1)");
      } else if (args.flag() == "--port") {
        port = static_cast<uint16_t>(args.integer(1, 65535));
      } else if (args.flag() == "--seed") {
        seed = static_cast<uint64_t>(args.integer(0, 1L << 40));
      } else {
        throw args.unknown();
      }
    }
    if (links.size() < 2) throw cli::UsageError("at least two --link ROBOT=IF are needed");
    if (positions.empty()) throw cli::UsageError("--positions MINT_JSONL is required");
    radio::ChannelEmulator air(links, model, port, radio::PositionFeed(positions), seed);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cout << "mint-air: carrying " << links.size() << " radios, range " << model.range_in << " in" << std::endl;
    air.run(g_stop);
    if (!stats.empty()) {
      std::ofstream out(stats);
      out << air.summary_json() << "\n";
      if (!out) {
        std::cerr << "mint-air: cannot write " << stats << "\n";
        return 1;
      }
    }
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "mint-air: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mint-air: " << e.what() << "\n";
    return 1;
  }
}
