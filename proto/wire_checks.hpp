#pragma once
// What the daemons' request handlers (mint-agent's AgentService, mint-noded's
// NodedService) share when checking a parsed protobuf request before it
// reaches the agent or the driver: an exception carrying the error code of
// the reply, and the check that a number field is finite (protobuf happily
// carries NaN and infinities).
#include <cmath>
#include <string>

#include "mint.pb.h"

namespace mint::zmqlink {

// A request the service must not pass on; its code and message go into the error reply.
struct Rejected {
  mint::v1::Error::Code code;
  std::string message;
};

// Throws Rejected (INVALID_ARGUMENT) naming `field` unless v is finite.
inline void require_finite(double v, const char* field) {
  if (!std::isfinite(v))
    throw Rejected{mint::v1::Error::INVALID_ARGUMENT, std::string(field) + " is not a finite number"};
}

}  // namespace mint::zmqlink
