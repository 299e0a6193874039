#pragma once
// The `--flag value` command lines of our tools (mint-agent, mint-noded,
// mint-camera-server, mint-roomba-sim, mint-calibrate): walking the flags,
// taking a flag's value, and numbers in it, with errors that name the flag
// and the text that was wrong. Each tool keeps its own flags, usage text and
// checks of what the values mean.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mint::cli {

// A command-line mistake; what() says which flag and what was wrong.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// `text` as a finite number, all of it, or UsageError naming `flag`.
inline double parse_number(const std::string& text, const std::string& flag) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;  // not a number at all, or out of double's range
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw UsageError(flag + " needs a number, got '" + text + "'");
  return v;
}

// `text` as a whole number in [min, max], or UsageError naming `flag`.
inline long parse_integer(const std::string& text, const std::string& flag, long min, long max) {
  const double v = parse_number(text, flag);
  if (v != std::floor(v) || v < static_cast<double>(min) || v > static_cast<double>(max))
    throw UsageError(flag + " needs a whole number in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "], got '" + text + "'");
  return static_cast<long>(v);
}

// Exactly `count` comma-separated numbers; `what` says what they are
// ("X,Y,DEG (inches, inches, degrees)") in the error.
inline std::vector<double> parse_numbers(const std::string& text, const std::string& flag, std::size_t count,
                                         const std::string& what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) v.push_back(parse_number(part, flag));
  if (v.size() != count || text.empty() || text.back() == ',')
    throw UsageError(flag + " needs " + what + ", got '" + text + "'");
  return v;
}

// Walks argv flag by flag:
//   cli::FlagReader args(argc, argv);
//   while (args.next()) {
//     if (args.take("--bind", bind) || args.take("--testbed", file)) continue;
//     if (args.help()) ...
//     else if (args.flag() == "--seed") seed = args.integer(0, 100);
//     else throw args.unknown();
//   }
class FlagReader {
 public:
  FlagReader(int argc, char** argv) : argc_(argc), argv_(argv) {}

  // To the next flag; false when there are no more.
  bool next() {
    if (i_ + 1 >= argc_) return false;
    flag_ = argv_[++i_];
    return true;
  }
  const std::string& flag() const { return flag_; }
  bool help() const { return flag_ == "--help" || flag_ == "-h"; }

  // When the current flag is `name`: its value into `into`, and true.
  bool take(const char* name, std::string& into) {
    if (flag_ != name) return false;
    into = value();
    return true;
  }

  // The current flag's value (the next argument).
  std::string value() {
    if (i_ + 1 >= argc_) throw UsageError(flag_ + " needs a value");
    return argv_[++i_];
  }
  double number() { return parse_number(value(), flag_); }
  long integer(long min, long max) { return parse_integer(value(), flag_, min, max); }
  std::vector<double> numbers(std::size_t count, const std::string& what) {
    return parse_numbers(value(), flag_, count, what);
  }

  // The error for a flag the tool does not know.
  UsageError unknown() const { return UsageError("unknown option '" + flag_ + "'"); }

 private:
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string flag_;
};

}  // namespace mint::cli
