#pragma once
// The command lines of the agent's benchmarks (mint-bench-navigation,
// mint-bench-soak): FLAG VALUE pairs and numbers within a range. Every
// mistake goes to the bench's usage(why), which prints it with the usage text
// and exits with status 2.
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace mint::agent::navbench {

class BenchFlags {
 public:
  using Usage = void (*)(const std::string& why);  // does not return

  BenchFlags(int argc, char** argv, Usage usage) : argc_(argc), argv_(argv), usage_(usage) {}

  // To the next flag; false when there are no more.
  bool next() {
    if (i_ + 1 >= argc_) return false;
    flag_ = argv_[++i_];
    return true;
  }
  const std::string& flag() const { return flag_; }

  // The current flag's value (the next argument).
  std::string value() {
    if (i_ + 1 >= argc_) fail(flag_ + " needs a value");
    return argv_[++i_];
  }
  // The value as a whole number in lo..hi.
  long integer(long lo, long hi) {
    return in_range<long>(lo, hi, [](const std::string& v, size_t* used) { return std::stol(v, used); });
  }
  // The value as a number in lo..hi.
  double number(double lo, double hi) {
    return in_range<double>(lo, hi, [](const std::string& v, size_t* used) { return std::stod(v, used); });
  }

  [[noreturn]] void fail(const std::string& why) const {
    usage_(why);
    std::exit(2);  // usage() exits itself; this only tells the compiler
  }

 private:
  // The value read by `read` (std::stol or std::stod), whole and in lo..hi.
  template <class T, class Read>
  T in_range(T lo, T hi, Read read) {
    const std::string v = value();
    size_t used = 0;
    T n{};
    try {
      n = read(v, &used);
    } catch (const std::exception&) {
      fail(flag_ + " '" + v + "' is not a number");
    }
    if (used != v.size() || !(n >= lo && n <= hi))
      fail(flag_ + " '" + v + "' is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return n;
  }

  int argc_;
  char** argv_;
  Usage usage_;
  int i_ = 0;
  std::string flag_;
};

}  // namespace mint::agent::navbench
