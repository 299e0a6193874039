#pragma once
// Virtual time: an in-process virtual Roomba and the Driver that drives it,
// exchanging real protocol bytes over an in-process pipe (the default), a
// socketpair or a pseudo-terminal, both reading the same mint::VirtualClock.
// Nothing waits for simulated time.
//
// The exact sequence of one exchange, at the clock's current time T:
//   1. robot.service()  - physics up to T; executes the bytes the driver
//                          wrote before; sends the replies due by T
//   2. driver.poll()     - reads those replies, integrates odometry, runs
//                          the step controller, writes DRIVE and the next
//                          sensor request
//   3. robot.service()  - executes the new DRIVE at T (its reply is due a
//                          few ms later, so it goes out in step 1 of the
//                          next exchange)
// Over a pty the kernel delivers bytes asynchronously, so before steps 1-3
// each side first waits (wall clock, bounded) until every byte the other
// side wrote is readable; over the pipe or a socketpair delivery is
// immediate. Any way, a run is a pure function of the seeds and the
// sequence of times.
//
// A tick of the agent (e.g. 50 ms) is advanced in sub-steps of the
// driver's poll period (default 25 ms): for each sub-step time Ts,
// clock.advance_to(Ts), then exchange() for every robot, in a fixed order.
// advance_lockstep() does exactly that; VirtualRobotLink::advance_to() is
// the same for a single robot.
#include <memory>
#include <string>
#include <vector>

#include "mint/clock.hpp"
#include "roomba/driver.hpp"
#include "roomba/virtual_roomba.hpp"

namespace mint::roomba {

class VirtualRobotLink {
 public:
  // Memory: memory_pipe() (no kernel: what the virtual testbed uses);
  // SocketPair: a local socket pair; Pty: a pseudo-terminal the driver opens
  // as a serial device (termios), as mint-noded does.
  enum class Medium { Memory, SocketPair, Pty };

  // The robot's protocol is taken from `driver_config.protocol`.
  VirtualRobotLink(VirtualClock& clock, VirtualRoombaConfig robot_config, DriverConfig driver_config,
                   Medium medium = Medium::Memory);
  ~VirtualRobotLink();
  VirtualRobotLink(const VirtualRobotLink&) = delete;
  VirtualRobotLink& operator=(const VirtualRobotLink&) = delete;

  // One exchange at clock.now() (sequence above).
  void exchange();
  // Advances the clock to t_s in sub-steps of the driver's poll period.
  void advance_to(double t_s);

  Driver& driver() { return *driver_; }
  VirtualRoomba& robot() { return *robot_; }
  const Driver& driver() const { return *driver_; }
  const VirtualRoomba& robot() const { return *robot_; }
  double sub_step_s() const { return sub_step_s_; }
  // The pty slave the driver opened (empty for a socketpair).
  const std::string& slave_path() const { return slave_path_; }

  struct Side;  // byte accounting of one end (for the delivery barrier)

 private:
  void await_delivery(Side& reader, const Side& writer);
  VirtualClock& clock_;
  double sub_step_s_;
  std::string slave_path_;
  std::shared_ptr<Side> robot_side_, driver_side_;
  std::unique_ptr<VirtualRoomba> robot_;
  std::unique_ptr<Driver> driver_;
};

// Several robots on one clock: for each sub-step time Ts up to t_s (the
// last one is t_s itself), clock.advance_to(Ts) and exchange() each link in
// order.
void advance_lockstep(VirtualClock& clock, const std::vector<VirtualRobotLink*>& links, double t_s, double sub_step_s);

}  // namespace mint::roomba
