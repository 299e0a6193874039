#pragma once
// A MobilityAgent behind a running mint-agent (tcp://host:port, ipc://...).
// Same lockstep semantics as the embedded agent: the caller owns time.
// Every call is one request/reply with a wall-clock timeout; a dead or
// silent agent makes the call throw std::runtime_error naming the endpoint
// (the next call reconnects). Refusals by the agent (unknown robot, ...)
// throw std::invalid_argument with the agent's message, as submit() promises.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mint.pb.h"
#include "mobility-agent/agent.hpp"
#include "mint/zmq_link.hpp"

namespace mint::agent {

struct RemoteAgentOptions {
  // Per request. advance_to() makes the agent run the testbed up to the new
  // time, so this bounds one step of the remote testbed too.
  int timeout_ms = 5000;
  std::string server_public_z85;               // set: the agent serves with CURVE
  std::optional<zmqlink::CurveKeyPair> curve;  // client keys (generated when needed)
  int64_t max_reply_bytes = 64 * 1024 * 1024;
};

struct RemoteAgentInfo {  // what the agent said in its Hello
  std::string server_version;
  PoseOrigin pose_source = PoseOrigin::Sift;
  std::string testbed_file;
  std::vector<std::string> robots;
  double cycle_s = 0.0;
};

class RemoteAgent final : public MobilityAgent {
 public:
  // Connects and says Hello; throws std::runtime_error naming the endpoint
  // if the agent does not answer within the timeout.
  explicit RemoteAgent(std::string endpoint, RemoteAgentOptions options = {});
  ~RemoteAgent() override;

  void submit(const MoveRequest& request) override;
  StepReport advance_to(double t_s) override;
  std::optional<PoseReport> last_pose(const std::string& robot) const override;
  bool busy() const override;
  PoseOrigin pose_source() const override { return info_.pose_source; }
  void operator_stop(const std::string& source) override;
  void operator_resume(const std::string& source) override;
  bool operator_stopped() const override;
  CameraRois camera_rois(const std::string&) const override {
    return {"the tracker runs in the separate mint-agent: its camera ROIs are not served to this view", 0, 0, {}};
  }

  const RemoteAgentInfo& info() const { return info_; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  // One round trip; throws as described above, returns a reply carrying
  // the `expected` body.
  mint::v1::AgentReply call(mint::v1::AgentRequest& request, mint::v1::AgentReply::BodyCase expected) const;

  bool stop_call(mint::v1::AgentStopRequest::Action action, const std::string& source) const;

  std::string endpoint_;
  RemoteAgentOptions options_;
  std::unique_ptr<zmq::context_t> context_;
  // Mutable because last_pose()/busy() are const queries.
  mutable std::unique_ptr<zmqlink::Requester> requester_;
  mutable uint64_t next_request_id_ = 1;
  RemoteAgentInfo info_;
  double advanced_to_s_ = 0.0;  // the daemon's time, as far as we advanced it
};

}  // namespace mint::agent
