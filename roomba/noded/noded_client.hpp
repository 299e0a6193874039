#pragma once
// The agent's end of a mint-noded: a RobotPort whose driver runs in another
// process, over ZeroMQ REQ/REP + protobuf (mint.v1.Noded*).
//
// Every command (enqueue, cancel, pause, reset_pose, ...) is one round trip
// with a wall-clock deadline; its reply carries the driver's status after
// the command, and the queries (state, pose, pending_steps, speed_limit)
// answer from that latest status without a round trip. With a virtual-time
// noded that is exact: its driver changes only inside the requests (in
// advance_to, the lockstep exchanges). With a wall-clock noded the status
// is as old as the last reply: call refresh() every control cycle (it is
// also the heartbeat the noded stops the robot without).
//
// A noded that does not answer within the deadline (killed, hung, network
// gone) is lost: state() turns Failed with the reason "driver process
// <endpoint> not answering ...", a DriverEvent::LinkLost is reported,
// commands do nothing and new steps get id 0. Other robots are not
// affected. A virtual-time noded is lost for good (its clock and robot are
// gone); a wall-clock one is asked again every retry_lost_s and, when it
// answers, the robot rejoins (DriverEvent::LinkRestored) with the noded's
// state: a restarted noded has forgotten its steps and odometry, so the
// controller re-measures the robot before moving it again.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <chrono>

#include <zmq.hpp>

#include "mint.pb.h"
#include "mint/zmq_link.hpp"
#include "roomba/driver.hpp"
#include "roomba/robot_port.hpp"

namespace mint::roomba {

struct NodedClientOptions {
  int timeout_ms = 1000;                       // per request (an advance runs the noded's lockstep)
  std::string server_public_z85;               // set: the noded serves with CURVE
  std::optional<zmqlink::CurveKeyPair> curve;  // client keys (generated when needed)
  int64_t max_reply_bytes = 1024 * 1024;
};

class NodedClient final : public RobotPort {
 public:
  // Connects and says Hello. Throws std::runtime_error naming the endpoint
  // if the noded does not answer in time or does not speak this schema.
  explicit NodedClient(std::string endpoint, NodedClientOptions options = {});
  ~NodedClient() override;

  // RobotPort (semantics of roomba::Driver). A refusal by the driver (a
  // speed out of range, ...) throws std::invalid_argument with its message.
  StepId enqueue_rotate(double radians, double speed_mm_s) override;
  StepId enqueue_translate(double inches, double speed_mm_s) override;
  void cancel_all() override;
  void stop_now() override;
  void pause() override;
  void resume() override;
  void set_speed_limit(double mm_s) override;
  double speed_limit() const override { return status_.speed_limit_mm_s; }
  Pose2 pose() const override { return status_.pose; }
  void reset_pose(const Pose2& p) override;
  DriverState state() const override { return status_.state; }
  std::string failure_reason() const override { return status_.failure_reason; }
  std::size_t pending_steps() const override { return status_.pending_steps; }
  std::optional<BatteryLevel> battery() const override { return status_.battery; }

  // Virtual-time nodeds: runs the noded's robot and driver up to t_s
  // (lockstep sub-steps of its poll period).
  void advance_to(double t_s);
  // Fetches the status (wall-clock nodeds: call every control cycle).
  void refresh();

  // Events reported by the noded since the last call, oldest first; a
  // noded that stops answering is a DriverEvent::LinkLost of its own.
  std::vector<StepEvent> drain_events() override;
  std::vector<DriverEvent> drain_driver_events() override;

  // What the noded said in its Hello.
  bool virtual_time() const { return virtual_time_; }
  Protocol protocol() const { return protocol_; }
  const std::string& device() const { return device_; }
  const std::string& endpoint() const { return endpoint_; }
  // The noded's clock at its last reply.
  double noded_time_s() const { return status_.t_s; }
  // Virtual nodeds: the virtual Roomba's true pose at the last reply. For
  // the virtual cameras' renderer only, never for the controller.
  std::optional<Pose2> renderer_truth() const { return truth_; }
  bool lost() const { return lost_; }
  // Wall-clock nodeds: a lost noded is asked again (Hello) at most every
  // this often by the next call; when it answers the robot rejoins (a
  // DriverEvent::LinkRestored; its driver state is the noded's).
  static constexpr double retry_lost_s = 1.0;

 private:
  struct Status {
    double t_s = 0;
    DriverState state = DriverState::Starting;
    std::string failure_reason;
    Pose2 pose;
    std::size_t pending_steps = 0;
    double speed_limit_mm_s = 0;
    std::optional<BatteryLevel> battery;
  };
  // One round trip; the reply is applied to the status. Returns nullopt
  // when the noded is (or now turns) lost; throws std::invalid_argument for
  // the driver's refusals.
  std::optional<mint::v1::NodedReply> call(mint::v1::NodedRequest& request);
  std::optional<mint::v1::NodedReply> exchange(const mint::v1::NodedRequest& request, std::string& problem);
  void apply(const mint::v1::NodedReply& reply);
  void lose(const std::string& why);
  bool try_rejoin();
  void command(mint::v1::NodedCommandRequest::Kind kind);
  void stamp(mint::v1::NodedRequest& request);
  StepId enqueue(bool rotate, double amount, double speed_mm_s);

  std::string endpoint_;
  NodedClientOptions options_;
  std::unique_ptr<zmq::context_t> context_;
  // A miss loses the noded (wall clock: asked again every retry_lost_s).
  std::unique_ptr<zmqlink::Requester> requester_;
  uint64_t next_request_id_ = 1;
  bool lost_ = false;
  std::chrono::steady_clock::time_point next_rejoin_;
  bool virtual_time_ = false;
  Protocol protocol_ = Protocol::Sci;
  std::string device_;
  Status status_;
  std::optional<Pose2> truth_;
  std::vector<StepEvent> events_;
  std::vector<DriverEvent> driver_events_;
};

}  // namespace mint::roomba
