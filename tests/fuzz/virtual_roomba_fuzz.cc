// The virtual Roomba's command parser and executor: the input is what a
// driver sends down the serial link, in pieces with simulated time between
// them. Input: [flags][chunk length][bytes]... (flags: protocol).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "common/mint/clock.hpp"
#include "fuzz_support.hpp"
#include "roomba/virtual_roomba.hpp"

using namespace mint;
using namespace mint::roomba;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const std::uint8_t flags = in.byte();
  VirtualRoombaConfig config;
  config.protocol = (flags & 1) ? Protocol::Oi : Protocol::Sci;
  config.seed = 7;
  VirtualClock clock;
  auto link = std::make_unique<fuzz::MemoryTransport>();
  fuzz::MemoryTransport* wire = link.get();
  VirtualRoomba robot(clock, std::move(link), config);
  double t = 0.0;
  while (!in.empty()) {
    const std::uint8_t* chunk = nullptr;
    const std::size_t n = in.take(1 + in.byte() % 32, chunk);
    wire->put(chunk, n);
    t += 0.001 * (1 + (n % 50));  // 1-50 ms between pieces
    clock.advance_to(t);
    robot.service();
    const Pose2 pose = robot.true_pose();
    if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) __builtin_trap();
    if (std::fabs(robot.commanded_left_mm_s()) > 500 || std::fabs(robot.commanded_right_mm_s()) > 500) __builtin_trap();
  }
  return 0;
}
