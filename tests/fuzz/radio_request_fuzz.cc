// mint-radiod's request checks (RadioService::parse_request, what every
// request from ns passes first) and its decoder of frames off the air (any
// host on the network can send those). Input: the bytes, as both.
#include <cstddef>
#include <cstdint>
#include <string>

#include "mint.pb.h"
#include "radio/air_frame.hpp"
#include "radio/radio_service.hpp"

using namespace mint;
using namespace mint::radio;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  v1::RadioRequest request;
  v1::Error::Code code = v1::Error::MALFORMED;
  std::string why;
  if (!RadioService::parse_request(data, size, request, code, why) && why.empty()) __builtin_trap();

  std::string air_why;
  const auto frame = decode_air_frame(data, size, &air_why);
  if (!frame && air_why.empty()) __builtin_trap();
  // A frame we accept is one we could have sent: it re-encodes and decodes
  // to the same frame.
  if (frame) {
    const std::string again = encode_air_frame(*frame);
    const auto back = decode_air_frame(again.data(), again.size(), &air_why);
    if (!back || back->payload != frame->payload || back->seq != frame->seq || back->src_mac != frame->src_mac ||
        back->dst_mac != frame->dst_mac || back->experiment_id != frame->experiment_id || back->kind != frame->kind)
      __builtin_trap();
  }
  return 0;
}
