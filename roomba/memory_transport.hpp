#pragma once
// An in-process byte pipe: both ends live in this process and a byte written
// on one end is readable on the other as soon as write_some returns, as over
// a socketpair, but without the kernel. Lockstep runs of the virtual testbed
// use it: the driver and the virtual Roomba still exchange every protocol
// byte, and a 12-robot run no longer spends a third of its time in read(2),
// poll(2) and send(2). Single-threaded: both ends are used from one thread.
#include <memory>
#include <string>
#include <utility>

#include "roomba/transport.hpp"

namespace mint::roomba {

// A connected pair (robot end, controller end). Each direction buffers at
// most `capacity` bytes (write_some then takes less, as a full socket
// would). When one end is destroyed, the other reads what was left and then
// throws TransportError ("link closed by the other side"); its writes throw.
std::pair<std::unique_ptr<Transport>, std::unique_ptr<Transport>> memory_pipe(const std::string& name,
                                                                              std::size_t capacity = 64 * 1024);

}  // namespace mint::roomba
