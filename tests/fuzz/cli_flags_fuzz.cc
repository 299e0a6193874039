// The daemons' command lines: common/mint/cli_args.hpp's FlagReader and
// number parsers, the CURVE flags every daemon shares (daemon::CurveFlags)
// and mint-noded's flag parsing (roomba/noded/noded_flags). The input is
// split on NUL into argv. A bad command line must end in cli::UsageError (or
// std::invalid_argument) with a message, nothing else.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "mint/cli_args.hpp"
#include "mint/daemon.hpp"
#include "roomba/noded/noded_flags.hpp"

using namespace mint;

namespace {

// A daemon-like flag loop over every kind of value FlagReader offers.
void generic_flags(int argc, char** argv) {
  cli::FlagReader args(argc, argv);
  daemon::CurveFlags curve("fuzz");
  std::string bind;
  while (args.next()) {
    if (args.take("--bind", bind) || curve.take(args)) continue;
    if (args.help()) return;
    if (args.flag() == "--rate") {
      (void)args.number();
    } else if (args.flag() == "--port") {
      (void)args.integer(1, 65535);
    } else if (args.flag() == "--seed") {
      (void)args.integer(0, 4294967295L);
    } else if (args.flag() == "--start") {
      if (args.numbers(3, "X,Y,DEG").size() != 3) __builtin_trap();
    } else {
      throw args.unknown();
    }
  }
}

template <typename F>
void expect_usage_or_ok(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {  // cli::UsageError is one
    if (std::string(e.what()).empty()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // argv[0], then the input's NUL-separated words.
  std::vector<std::string> words{"mint-fuzz"};
  std::string word;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      words.push_back(word);
      word.clear();
    } else {
      word.push_back(static_cast<char>(data[i]));
    }
  }
  if (size) words.push_back(word);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int argc = static_cast<int>(words.size());

  expect_usage_or_ok([&] { generic_flags(argc, argv.data()); });
  expect_usage_or_ok([&] {
    bool help = false;
    const roomba::noded::Flags f = roomba::noded::parse_flags(argc, argv.data(), help);
    if (!help && !f.curve.generating() && f.robot.empty()) __builtin_trap();  // --robot is required
  });
  return 0;
}
