#include "roomba/memory_transport.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mint::roomba {

namespace {

// One direction of the pipe: bytes not yet read are [head, data.end()).
struct Direction {
  std::vector<std::uint8_t> data;
  std::size_t head = 0;
  std::size_t waiting() const { return data.size() - head; }
};

struct Pipe {
  Direction toward[2];  // toward[i]: bytes end i reads
  bool open[2] = {true, true};
  std::size_t capacity;
  explicit Pipe(std::size_t c) : capacity(c) {}
};

class MemoryEnd final : public Transport {
 public:
  MemoryEnd(std::shared_ptr<Pipe> pipe, int side, std::string name)
      : pipe_(std::move(pipe)), side_(side), name_(std::move(name)) {}
  ~MemoryEnd() override { pipe_->open[side_] = false; }
  MemoryEnd(const MemoryEnd&) = delete;
  MemoryEnd& operator=(const MemoryEnd&) = delete;

  std::size_t write_some(const std::uint8_t* data, std::size_t n) override {
    if (!pipe_->open[peer()]) throw TransportError(name_ + ": write: link closed by the other side");
    Direction& out = pipe_->toward[peer()];
    const std::size_t taken = std::min(n, pipe_->capacity - std::min(pipe_->capacity, out.waiting()));
    out.data.insert(out.data.end(), data, data + taken);
    return taken;
  }

  std::size_t read_some(std::uint8_t* out, std::size_t max) override {
    Direction& in = pipe_->toward[side_];
    if (in.waiting() == 0) {
      if (!pipe_->open[peer()]) throw TransportError(name_ + ": link closed by the other side");
      return 0;
    }
    const std::size_t n = std::min(max, in.waiting());
    std::copy_n(in.data.begin() + static_cast<std::ptrdiff_t>(in.head), n, out);
    in.head += n;
    if (in.head == in.data.size()) {  // all read: reuse the buffer from its start
      in.data.clear();
      in.head = 0;
    }
    return n;
  }

  std::size_t available() override { return pipe_->toward[side_].waiting(); }
  // Nothing can arrive while this thread waits: the peer is this thread.
  bool wait_readable(double /*timeout_s*/) override { return available() > 0; }
  std::string name() const override { return name_; }

 private:
  int peer() const { return 1 - side_; }
  std::shared_ptr<Pipe> pipe_;
  int side_;
  std::string name_;
};

}  // namespace

std::pair<std::unique_ptr<Transport>, std::unique_ptr<Transport>> memory_pipe(const std::string& name,
                                                                              std::size_t capacity) {
  auto pipe = std::make_shared<Pipe>(capacity);
  return {std::make_unique<MemoryEnd>(pipe, 0, name + " (robot side)"),
          std::make_unique<MemoryEnd>(pipe, 1, name + " (controller side)")};
}

}  // namespace mint::roomba
