#pragma once
// The one place that converts between the driver's types (roomba/driver.hpp)
// and their wire form (mint.v1.Noded* in proto/mint.proto).
#include <cstdint>

#include "mint.pb.h"
#include "roomba/driver.hpp"

namespace mint::roomba::noded {

constexpr uint32_t kSchemaVersion = mint::v1::SCHEMA_VERSION_CURRENT;
constexpr const char* kServerVersion = "mint-noded 1";
constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5580";

void to_proto(const Pose2& in, mint::v1::AgentPose& out);
Pose2 from_proto(const mint::v1::AgentPose& in);

mint::v1::NodedDriverStatus::State to_proto(DriverState s);
// Throws std::invalid_argument for STATE_UNSPECIFIED or an unknown value.
DriverState from_proto(mint::v1::NodedDriverStatus::State s);

void to_proto(const StepEvent& in, mint::v1::NodedStepEvent& out);
// Throws std::invalid_argument for an unknown kind.
StepEvent from_proto(const mint::v1::NodedStepEvent& in);

void to_proto(const DriverEvent& in, mint::v1::NodedDriverEvent& out);
// Throws std::invalid_argument for an unknown kind.
DriverEvent from_proto(const mint::v1::NodedDriverEvent& in);

}  // namespace mint::roomba::noded
