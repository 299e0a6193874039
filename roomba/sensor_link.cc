#include "roomba/sensor_link.hpp"

#include <sstream>

#include "roomba/packets.hpp"

namespace mint::roomba {
namespace {

constexpr double kEps = 1e-9;

// OI: bumps/drops, the four cliffs, OI mode, both encoders, battery charge
// and capacity (14 bytes).
const std::vector<std::uint8_t> kOiPoll = {
    pkt::kBumpsWheelDrops, pkt::kCliffLeft,   pkt::kCliffFrontLeft, pkt::kCliffFrontRight, pkt::kCliffRight,
    pkt::kOiMode,          pkt::kLeftEncoder, pkt::kRightEncoder,   pkt::kCharge,          pkt::kCapacity};
// SCI: packet 0 (all 26 bytes: bumps, cliffs, distance, angle, battery).
const std::vector<std::uint8_t> kSciPoll = {0};

std::string seconds(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s << " s";
  return o.str();
}

}  // namespace

std::unique_ptr<SensorLink> SensorLink::make(const DriverConfig& config) {
  if (config.protocol == Protocol::Oi && config.oi_stream) return std::make_unique<StreamingSensorLink>(config);
  return std::make_unique<PollingSensorLink>(config);
}

// ---- polling -----------------------------------------------------------------

PollingSensorLink::PollingSensorLink(const DriverConfig& config)
    : SensorLink(config), packets_(config.protocol == Protocol::Sci ? kSciPoll : kOiPoll) {}

void PollingSensorLink::reset() {
  in_.clear();
  request_outstanding_ = false;
  corrupt_in_row_ = 0;
  quiet_until_s_ = -1e9;
}

void PollingSensorLink::start(double now, Bytes& out) {
  last_sample_s_ = now;
  send_request(now, out);
}

void PollingSensorLink::send_request(double now, Bytes& out) {
  in_.clear();
  const Bytes request = config_.protocol == Protocol::Sci ? cmd::sensors(Protocol::Sci, 0) : cmd::query_list(packets_);
  out.insert(out.end(), request.begin(), request.end());
  expected_reply_ = static_cast<std::size_t>(reply_size(config_.protocol, packets_));
  request_outstanding_ = true;
  request_sent_s_ = now;
}

std::string PollingSensorLink::reject_reply(double now, const std::string& why) {
  // Replies have no framing: after a bad one, let the line go quiet for a
  // period before asking again, so a late remainder cannot misalign the next.
  ++counters_.corrupt_replies;
  request_outstanding_ = false;
  in_.clear();
  quiet_until_s_ = now + config_.poll_period_s;
  if (++corrupt_in_row_ >= config_.max_corrupt_replies) return "robot replies are corrupt: " + why;
  return "";
}

SensorLink::ReadEnd PollingSensorLink::read(double now, Transport& transport, const SampleFn& on_sample) {
  std::uint8_t buf[256];
  for (std::size_t got; (got = transport.read_some(buf, sizeof buf)) > 0;) {
    if (!request_outstanding_) {  // late or unasked-for bytes: wait for the line to go quiet
      counters_.stray_bytes += static_cast<long>(got);
      quiet_until_s_ = now + config_.poll_period_s;
      continue;
    }
    in_.insert(in_.end(), buf, buf + got);
  }
  ReadEnd end;
  if (!request_outstanding_ || in_.size() < expected_reply_) return end;
  request_outstanding_ = false;
  counters_.stray_bytes += static_cast<long>(in_.size() - expected_reply_);
  const Bytes reply(in_.begin(), in_.begin() + static_cast<std::ptrdiff_t>(expected_reply_));
  in_.clear();
  SensorFrame frame;
  const DecodeResult r = decode_reply(config_.protocol, packets_, reply.data(), reply.size(), frame);
  if (!r) {
    end.failure = reject_reply(now, r.error);
    return end;
  }
  corrupt_in_row_ = 0;
  ++counters_.replies;
  last_sample_s_ = now;
  end.fresh = on_sample(frame);
  return end;
}

std::string PollingSensorLink::tick(double now, Bytes& out) {
  if (request_outstanding_) {
    if (now - request_sent_s_ <= config_.reply_timeout_s + kEps) return "";
    if (in_.empty()) return "robot silent: no answer to the sensor request for " + seconds(now - request_sent_s_);
    // Bytes lost on the line: resynchronise rather than give up.
    return reject_reply(
        now, "short reply (" + std::to_string(in_.size()) + " of " + std::to_string(expected_reply_) + " bytes)");
  }
  if (now - request_sent_s_ >= config_.poll_period_s - kEps && now >= quiet_until_s_ - kEps) send_request(now, out);
  return "";
}

// ---- streaming ---------------------------------------------------------------

void StreamingSensorLink::start(double now, Bytes& out) {
  last_sample_s_ = now;
  parser_ = StreamParser{};
  const Bytes request = cmd::stream(kOiPoll);
  out.insert(out.end(), request.begin(), request.end());
}

Bytes StreamingSensorLink::stop_sending() const { return cmd::stream({}); }

SensorLink::ReadEnd StreamingSensorLink::read(double now, Transport& transport, const SampleFn& on_sample) {
  std::uint8_t buf[256];
  std::vector<StreamParser::Event> frames;
  for (std::size_t got; (got = transport.read_some(buf, sizeof buf)) > 0;) parser_.feed(buf, got, frames);
  ReadEnd end;
  for (const StreamParser::Event& f : frames) {
    if (!f.ok) {
      ++counters_.corrupt_replies;
      if (++corrupt_in_row_ >= config_.max_corrupt_replies) {
        end.failure = "robot stream is corrupt: " + f.error;
        return end;
      }
      continue;
    }
    if (!f.frame.has(pkt::kLeftEncoder) || !f.frame.has(pkt::kRightEncoder)) continue;  // not our stream
    corrupt_in_row_ = 0;
    ++counters_.replies;
    last_sample_s_ = now;
    if (!on_sample(f.frame)) {
      end.fresh = false;
      return end;
    }
    end.fresh = true;
  }
  return end;
}

std::string StreamingSensorLink::tick(double now, Bytes&) {
  if (now - last_sample_s_ > config_.reply_timeout_s + kEps)
    return "robot silent: no stream frame for " + seconds(now - last_sample_s_);
  return "";
}

}  // namespace mint::roomba
