// The noded's request handler (bytes of a mint.v1.NodedRequest in, bytes of
// a NodedReply out) on a virtual robot. Input: requests, each
// [length lo][length hi][bytes], handled in turn by one service.
//
// Speed (issue 11): every input opens its own robot, so each behaves the
// same alone (no state carried between inputs), over the in-process link
// rather than mint-noded's pty (no pty opened per input; same bytes, same
// replies: noded_protocol_test checks it). One advance may run 2 s of
// simulated time rather than the noded's 60 (the limit's refusal is still
// reached): every driver timeout is below 1 s and a step at cruising speed
// takes a few seconds, while a minute is 2400 exchanges of the lockstep.
// Measured (seed 1, 400k inputs, loaded 2-core machine): 78 s and coverage
// 2876 at 2 s, 975 s and 2891 at 60 s (the slow inputs pile up in the
// corpus), 296 s and 2869 at 60 s with 60 s per input in all.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "mint.pb.h"
#include "roomba/noded/noded_service.hpp"

using namespace mint;
using namespace mint::roomba;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  VirtualRoombaConfig sim;
  sim.start = {30, 40, 0.0};
  sim.seed = 3;
  DriverConfig driver;
  driver.initial_pose = sim.start;
  auto robot = noded::NodedRobot::open_virtual(sim, driver, VirtualRobotLink::Medium::Memory);
  noded::NodedServiceOptions options;
  options.max_advance_s = 2.0;
  noded::NodedService service(*robot, options, [](const std::string&) {});
  for (int i = 0; i < 16 && !in.empty(); ++i) {
    const std::size_t len = in.byte() | (in.byte() << 8);
    const std::uint8_t* req = nullptr;
    const std::size_t n = in.take(len, req);
    const std::string reply = service.handle(req, n);
    // Every request gets an answer the client can parse.
    v1::NodedReply parsed;
    if (!parsed.ParseFromString(reply)) __builtin_trap();
  }
  return 0;
}
