#include "roomba/lockstep.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "roomba/fd_transport.hpp"
#include "roomba/memory_transport.hpp"

namespace mint::roomba {

// Bytes written and read through one end; `transport` is that end's
// transport while it exists (the robot may sever its link).
struct VirtualRobotLink::Side {
  unsigned long long written = 0;
  unsigned long long read = 0;
  Transport* transport = nullptr;
};

namespace {

// Forwards to the real transport and counts bytes for the delivery barrier.
class CountingTransport final : public Transport {
 public:
  CountingTransport(std::unique_ptr<Transport> inner, std::shared_ptr<VirtualRobotLink::Side> side)
      : inner_(std::move(inner)), side_(std::move(side)) {
    side_->transport = inner_.get();
  }
  ~CountingTransport() override { side_->transport = nullptr; }
  std::size_t write_some(const std::uint8_t* data, std::size_t n) override {
    const std::size_t w = inner_->write_some(data, n);
    side_->written += w;
    return w;
  }
  std::size_t read_some(std::uint8_t* out, std::size_t max) override {
    const std::size_t r = inner_->read_some(out, max);
    side_->read += r;
    return r;
  }
  std::size_t available() override { return inner_->available(); }
  bool wait_readable(double timeout_s) override { return inner_->wait_readable(timeout_s); }
  std::string name() const override { return inner_->name(); }

 private:
  std::unique_ptr<Transport> inner_;
  std::shared_ptr<VirtualRobotLink::Side> side_;
};

constexpr double kDeliveryTimeoutS = 5.0;  // wall clock; the kernel takes microseconds

}  // namespace

VirtualRobotLink::VirtualRobotLink(VirtualClock& clock, VirtualRoombaConfig robot_config, DriverConfig driver_config,
                                   Medium medium)
    : clock_(clock),
      sub_step_s_(driver_config.poll_period_s),
      robot_side_(std::make_shared<Side>()),
      driver_side_(std::make_shared<Side>()) {
  robot_config.protocol = driver_config.protocol;
  std::unique_ptr<Transport> robot_end, driver_end;
  if (medium == Medium::Memory) {
    auto [a, b] = memory_pipe("virtual roomba");
    robot_end = std::move(a);
    driver_end = std::move(b);
  } else if (medium == Medium::SocketPair) {
    auto [a, b] = FdTransport::socket_pair("virtual roomba");
    robot_end = std::move(a);
    driver_end = std::move(b);
  } else {
    robot_end = FdTransport::open_pty_master(slave_path_);
    const int baud = robot_config.baud > 0 ? robot_config.baud : geometry_of(driver_config.protocol).default_baud;
    driver_end = open_serial(slave_path_, baud);
  }
  robot_ = std::make_unique<VirtualRoomba>(
      clock_, std::make_unique<CountingTransport>(std::move(robot_end), robot_side_), robot_config);
  driver_ = std::make_unique<Driver>(clock_, std::make_unique<CountingTransport>(std::move(driver_end), driver_side_),
                                     driver_config);
}

VirtualRobotLink::~VirtualRobotLink() = default;

void VirtualRobotLink::await_delivery(Side& reader, const Side& writer) {
  if (!reader.transport || slave_path_.empty()) return;  // pipe or socketpair: already there
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kDeliveryTimeoutS);
  try {
    while (reader.read + reader.transport->available() < writer.written) {
      if (std::chrono::steady_clock::now() > deadline) return;  // let the reader see what is there
      reader.transport->wait_readable(0.001);
    }
  } catch (const TransportError&) {
    // the reader finds out itself at its next read
  }
}

void VirtualRobotLink::exchange() {
  await_delivery(*robot_side_, *driver_side_);
  robot_->service();
  await_delivery(*driver_side_, *robot_side_);
  driver_->poll();
  await_delivery(*robot_side_, *driver_side_);
  robot_->service();
}

void VirtualRobotLink::advance_to(double t_s) { advance_lockstep(clock_, {this}, t_s, sub_step_s_); }

void advance_lockstep(VirtualClock& clock, const std::vector<VirtualRobotLink*>& links, double t_s, double sub_step_s) {
  if (!(sub_step_s > 0)) throw std::invalid_argument("advance_lockstep: sub-step must be > 0");
  const double start = clock.now();
  for (long k = 1;; ++k) {
    double ts = std::min(t_s, start + static_cast<double>(k) * sub_step_s);
    if (t_s - ts < 1e-9) ts = t_s;  // no sliver of a sub-step from rounding
    if (ts <= clock.now()) break;
    clock.advance_to(ts);
    for (VirtualRobotLink* link : links) link->exchange();
    if (ts >= t_s) break;
  }
}

}  // namespace mint::roomba
