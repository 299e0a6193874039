#pragma once
// What the harnesses share: an in-memory byte link, a scratch file for the
// loaders that read a path, and reading a fuzz input as a byte stream.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "roomba/transport.hpp"

namespace mint::fuzz {

// The fuzz input, consumed from the front.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t byte() { return empty() ? 0 : data_[pos_++]; }
  // Up to n bytes (fewer at the end).
  std::size_t take(std::size_t n, const std::uint8_t*& out) {
    out = data_ + pos_;
    n = std::min(n, size_ - pos_);
    pos_ += n;
    return n;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
    pos_ = size_;
    return s;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// One end of a byte link: reads what the test put in, drops what is written.
class MemoryTransport final : public roomba::Transport {
 public:
  void put(const std::uint8_t* data, std::size_t n) { in_.append(reinterpret_cast<const char*>(data), n); }
  std::size_t write_some(const std::uint8_t*, std::size_t n) override {
    written_ += n;
    return n;
  }
  std::size_t read_some(std::uint8_t* out, std::size_t max) override {
    const std::size_t n = std::min(max, in_.size());
    std::copy(in_.begin(), in_.begin() + static_cast<std::ptrdiff_t>(n), out);
    in_.erase(0, n);
    return n;
  }
  std::size_t available() override { return in_.size(); }
  bool wait_readable(double) override { return !in_.empty(); }
  std::string name() const override { return "fuzz-memory"; }
  std::size_t written() const { return written_; }

 private:
  std::string in_;
  std::size_t written_ = 0;
};

// A file of this process's own (removed at exit) the loaders read the input
// from; `suffix` keeps the extension a loader may look at.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& suffix) {
    std::string templ = "/tmp/mint-fuzz-XXXXXX" + suffix;
    const int fd = mkstemps(templ.data(), static_cast<int>(suffix.size()));
    if (fd < 0) std::abort();
    close(fd);
    path_ = templ;
  }
  ~ScratchFile() { std::remove(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::string& write(const std::uint8_t* data, std::size_t size) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace mint::fuzz
