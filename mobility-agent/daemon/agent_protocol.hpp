#pragma once
// The one place that converts between the agent interface (agent.hpp) and
// its wire form (mint.v1.Agent* in proto/mint.proto).
#include <cstdint>

#include "mint.pb.h"
#include "mobility-agent/agent.hpp"

namespace mint::agent::wire {

constexpr uint32_t kSchemaVersion = mint::v1::SCHEMA_VERSION_CURRENT;
constexpr const char* kServerVersion = "mint-agent 1";
constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5570";
// The most simulated time one advance request may cover: the agent works
// through every cycle of it before it replies (and the reply carries every
// pose), so a longer one is refused and RemoteAgent advances in steps of this.
constexpr double kMaxAdvancePerRequestS = 600.0;

void to_proto(const PoseReport& in, mint::v1::AgentPoseReport& out);
PoseReport from_proto(const mint::v1::AgentPoseReport& in);

void to_proto(const StepReport& in, mint::v1::AgentStepReport& out);
StepReport from_proto(const mint::v1::AgentStepReport& in);

void to_proto(const MoveRequest& in, mint::v1::AgentSubmitRequest& out);
MoveRequest from_proto(const mint::v1::AgentSubmitRequest& in);

}  // namespace mint::agent::wire
