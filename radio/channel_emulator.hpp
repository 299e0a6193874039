#pragma once
// The test rig's air: one interface per robot's radio (the air-side ends of
// veth pairs whose other ends are the robots' "radios" in their own network
// namespaces), and between every pair a channel whose loss follows the
// robots' tracked positions. Real kernel frames, real sockets: the radio
// daemons cannot tell it from a shared medium with a range.
//
// Positions come from the experiment's own mint.jsonl (its "pose" records,
// arena inches), read as it grows. Only the radio daemons' UDP datagrams are
// carried; everything else on the links (IPv6 neighbour discovery, ...) is
// not.
#include <atomic>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "mint/geometry.hpp"

namespace mint::radio {

// Whether a frame crosses between two robots: within range_in of each other
// (arena inches) it is lost with probability loss_in_range; beyond, always.
struct RangeModel {
  double range_in = 40.0;
  double loss_in_range = 0.0;
  // The delivery probability this channel implies at distance d.
  double delivery_probability(double d_in) const { return d_in <= range_in ? 1.0 - loss_in_range : 0.0; }
};

// The latest tracked position of each robot, from a mint.jsonl being written.
class PositionFeed {
 public:
  explicit PositionFeed(std::string path) : path_(std::move(path)) {}
  // Reads whatever complete lines were added since the last call.
  void poll();
  std::optional<Point2> position(const std::string& robot) const;
  double last_pose_t() const { return last_t_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string partial_;
  std::map<std::string, Point2> positions_;
  double last_t_ = 0;
};

struct AirLink {
  std::string robot;      // testbed robot id
  std::string interface;  // air-side interface of its radio's veth
};

struct PairCounters {
  uint64_t forwarded = 0, out_of_range = 0, lost = 0;
};

class ChannelEmulator {
 public:
  // Throws std::runtime_error naming an interface it cannot open (needs root).
  ChannelEmulator(std::vector<AirLink> links, RangeModel model, uint16_t udp_port, PositionFeed feed, uint64_t seed);
  ~ChannelEmulator();
  ChannelEmulator(const ChannelEmulator&) = delete;
  ChannelEmulator& operator=(const ChannelEmulator&) = delete;

  void run(const std::atomic<bool>& stop);
  // Per ordered pair "from->to".
  const std::map<std::string, PairCounters>& counters() const { return counters_; }
  // Every change of a pair's reachability: (experiment time, "a-b", in range).
  struct RangeChange {
    double t_s;
    std::string pair;
    bool in_range;
  };
  const std::vector<RangeChange>& range_changes() const { return range_changes_; }
  std::string summary_json() const;

 private:
  void forward(size_t from, const std::string& frame);
  void note_reachability();
  bool is_radio_datagram(const std::string& frame) const;
  static std::string without_udp_checksum(std::string frame);

  std::vector<AirLink> links_;
  std::vector<int> fds_;
  std::vector<int> ifindex_;
  RangeModel model_;
  uint16_t udp_port_;
  PositionFeed feed_;
  std::mt19937_64 rng_;
  std::map<std::string, PairCounters> counters_;
  std::map<std::string, bool> in_range_;
  std::vector<RangeChange> range_changes_;
};

}  // namespace mint::radio
