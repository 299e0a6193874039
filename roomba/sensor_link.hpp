#pragma once
// How a driver gets its sensor samples from the robot (libcreate's split):
// PollingSensorLink asks with one request per poll period (SCI packet 0;
// OI QUERY_LIST) and frames the reply, which has no framing of its own, by
// its length, resynchronising after a bad one; StreamingSensorLink (OI)
// starts a sensor stream (a frame every 15 ms) and parses its checksummed
// frames. Both count replies and bad ones, and say when the robot is
// silent or its replies are corrupt too often (the link then counts as
// broken and the driver fails).
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roomba/codec.hpp"
#include "roomba/driver_config.hpp"
#include "roomba/sensors.hpp"
#include "roomba/transport.hpp"

namespace mint::roomba {

class SensorLink {
 public:
  struct Counters {
    long replies = 0;
    long corrupt_replies = 0;
    long stray_bytes = 0;
  };
  // Called for each good sample, oldest first; false stops reading (the
  // sample stopped the robot).
  using SampleFn = std::function<bool(const SensorFrame&)>;
  struct ReadEnd {
    bool fresh = false;   // new samples, none of which stopped the robot: run the controller
    std::string failure;  // set: the link counts as broken
  };

  static std::unique_ptr<SensorLink> make(const DriverConfig& config);
  virtual ~SensorLink() = default;

  // After the handshake: starts asking (appends the request or stream
  // command to `out`).
  virtual void start(double now, Bytes& out) = 0;
  // Reads what the robot sent.
  virtual ReadEnd read(double now, Transport& transport, const SampleFn& on_sample) = 0;
  // Between reads: the reply timeout and the next request. Returns the
  // failure when the robot is silent or corrupt too often (empty: fine).
  virtual std::string tick(double now, Bytes& out) = 0;
  // What tells the robot to stop sending (stream off); empty when polling.
  virtual Bytes stop_sending() const = 0;
  // Forget any half-read reply and the run of bad ones (failure, restart).
  virtual void reset() = 0;

  const Counters& counters() const { return counters_; }

 protected:
  explicit SensorLink(const DriverConfig& config) : config_(config) {}
  DriverConfig config_;
  Counters counters_;
  int corrupt_in_row_ = 0;
  double last_sample_s_ = -1e9;  // last good reply or stream frame
};

class PollingSensorLink final : public SensorLink {
 public:
  explicit PollingSensorLink(const DriverConfig& config);
  void start(double now, Bytes& out) override;
  ReadEnd read(double now, Transport& transport, const SampleFn& on_sample) override;
  std::string tick(double now, Bytes& out) override;
  Bytes stop_sending() const override { return {}; }
  void reset() override;

 private:
  void send_request(double now, Bytes& out);
  std::string reject_reply(double now, const std::string& why);

  std::vector<std::uint8_t> packets_;
  Bytes in_;
  bool request_outstanding_ = false;
  std::size_t expected_reply_ = 0;
  double request_sent_s_ = -1e9;
  double quiet_until_s_ = -1e9;  // no request before this (resynchronising)
};

class StreamingSensorLink final : public SensorLink {
 public:
  explicit StreamingSensorLink(const DriverConfig& config) : SensorLink(config) {}
  void start(double now, Bytes& out) override;
  ReadEnd read(double now, Transport& transport, const SampleFn& on_sample) override;
  std::string tick(double now, Bytes& out) override;
  Bytes stop_sending() const override;
  void reset() override { corrupt_in_row_ = 0; }

 private:
  StreamParser parser_;
};

}  // namespace mint::roomba
