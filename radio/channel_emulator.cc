#include "radio/channel_emulator.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

namespace mint::radio {

void PositionFeed::poll() {
  if (!in_.is_open()) {
    in_.open(path_);
    if (!in_.is_open()) return;  // not written yet
  }
  in_.clear();  // past the end last time
  char buffer[8192];
  while (in_.read(buffer, sizeof buffer) || in_.gcount() > 0) {
    partial_.append(buffer, static_cast<size_t>(in_.gcount()));
    if (in_.eof()) break;
  }
  size_t start = 0;
  for (size_t nl; (nl = partial_.find('\n', start)) != std::string::npos; start = nl + 1) {
    const std::string line = partial_.substr(start, nl - start);
    // The header's start positions (robots that never move are never posed),
    // then each tracked pose.
    if (line.find("\"type\":\"testbed\"") != std::string::npos) {
      const auto header = nlohmann::json::parse(line, nullptr, false);
      if (header.is_discarded() || !header.contains("robots") || !header["robots"].is_array()) continue;
      for (const auto& r : header["robots"])
        if (r.contains("id") && r.contains("start") && r["start"].is_array() && r["start"].size() >= 2)
          positions_[r["id"].get<std::string>()] = {r["start"][0].get<double>(), r["start"][1].get<double>()};
      continue;
    }
    if (line.find("\"type\":\"pose\"") == std::string::npos) continue;
    const auto record = nlohmann::json::parse(line, nullptr, false);
    if (record.is_discarded() || !record.contains("robot") || !record.contains("x_in") || !record.contains("y_in"))
      continue;
    positions_[record["robot"].get<std::string>()] = {record["x_in"].get<double>(), record["y_in"].get<double>()};
    if (record.contains("t")) last_t_ = record["t"].get<double>();
  }
  partial_.erase(0, start);
}

std::optional<Point2> PositionFeed::position(const std::string& robot) const {
  auto it = positions_.find(robot);
  if (it == positions_.end()) return std::nullopt;
  return it->second;
}

ChannelEmulator::ChannelEmulator(std::vector<AirLink> links, RangeModel model, uint16_t udp_port, PositionFeed feed,
                                 uint64_t seed)
    : links_(std::move(links)), model_(model), udp_port_(udp_port), feed_(std::move(feed)), rng_(seed) {
  for (const auto& link : links_) {
    const int index = static_cast<int>(if_nametoindex(link.interface.c_str()));
    if (index == 0) throw std::runtime_error("mint-air: no such interface " + link.interface);
    const int fd = ::socket(AF_PACKET, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, htons(ETH_P_ALL));
    if (fd < 0) throw std::runtime_error("mint-air: raw socket on " + link.interface + ": " + std::strerror(errno));
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_ALL);
    where.sll_ifindex = index;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      ::close(fd);
      throw std::runtime_error("mint-air: bind to " + link.interface + ": " + std::strerror(errno));
    }
    fds_.push_back(fd);
    ifindex_.push_back(index);
  }
}

ChannelEmulator::~ChannelEmulator() {
  for (int fd : fds_) ::close(fd);
}

// IPv4 UDP to the radio daemons' port: a radiod's datagram; or a later
// fragment of a UDP datagram (no UDP header to check: carried too, so that a
// frame over the MTU is not lost for its tail).
bool ChannelEmulator::is_radio_datagram(const std::string& frame) const {
  const auto* p = reinterpret_cast<const unsigned char*>(frame.data());
  if (frame.size() < 14 + 20) return false;
  if (p[12] != 0x08 || p[13] != 0x00) return false;  // not IPv4
  const unsigned char* ip = p + 14;
  if ((ip[0] >> 4) != 4 || ip[9] != 17) return false;  // not UDP
  const unsigned fragment_offset = ((ip[6] & 0x1f) << 8) | ip[7];
  if (fragment_offset != 0) return true;
  const size_t ihl = static_cast<size_t>(ip[0] & 0x0f) * 4;
  if (ihl < 20 || frame.size() < 14 + ihl + 8) return false;
  const unsigned char* udp = ip + ihl;
  return ((udp[2] << 8) | udp[3]) == udp_port_;
}

// A veth hands a sender's frame to a raw socket before the checksum is
// filled in (offloaded to a "device" that does not exist); carried to
// another link as it is, it would arrive corrupt. IPv4 allows UDP without
// a checksum (0): the frame crosses intact, as it would through a hub.
std::string ChannelEmulator::without_udp_checksum(std::string frame) {
  const auto* ip = reinterpret_cast<const unsigned char*>(frame.data()) + 14;
  if ((((ip[6] & 0x1f) << 8) | ip[7]) != 0) return frame;  // a later fragment: no UDP header
  const size_t ihl = static_cast<size_t>(static_cast<unsigned char>(frame[14]) & 0x0f) * 4;
  frame[14 + ihl + 6] = 0;
  frame[14 + ihl + 7] = 0;
  return frame;
}

void ChannelEmulator::forward(size_t from, const std::string& frame) {
  const auto a = feed_.position(links_[from].robot);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  for (size_t to = 0; to < links_.size(); ++to) {
    if (to == from) continue;
    PairCounters& c = counters_[links_[from].robot + "->" + links_[to].robot];
    const auto b = feed_.position(links_[to].robot);
    const double d = a && b ? std::hypot(a->x - b->x, a->y - b->y) : INFINITY;
    const double p = model_.delivery_probability(d);
    if (p <= 0.0) {
      ++c.out_of_range;
      continue;
    }
    if (coin(rng_) >= p) {
      ++c.lost;
      continue;
    }
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_ifindex = ifindex_[to];
    where.sll_halen = ETH_ALEN;
    std::memcpy(where.sll_addr, frame.data(), ETH_ALEN);
    if (::sendto(fds_[to], frame.data(), frame.size(), 0, reinterpret_cast<sockaddr*>(&where), sizeof where) ==
        static_cast<ssize_t>(frame.size()))
      ++c.forwarded;
  }
}

void ChannelEmulator::note_reachability() {
  for (size_t i = 0; i < links_.size(); ++i)
    for (size_t j = i + 1; j < links_.size(); ++j) {
      const auto a = feed_.position(links_[i].robot), b = feed_.position(links_[j].robot);
      const bool in = a && b && std::hypot(a->x - b->x, a->y - b->y) <= model_.range_in;
      const std::string pair = links_[i].robot + "-" + links_[j].robot;
      auto it = in_range_.find(pair);
      if (it == in_range_.end() || it->second != in) {
        in_range_[pair] = in;
        range_changes_.push_back({feed_.last_pose_t(), pair, in});
      }
    }
}

void ChannelEmulator::run(const std::atomic<bool>& stop) {
  std::vector<pollfd> fds;
  for (int fd : fds_) fds.push_back({fd, POLLIN, 0});
  char buffer[65536];
  while (!stop.load()) {
    feed_.poll();
    note_reachability();
    if (::poll(fds.data(), fds.size(), 20) <= 0) continue;
    for (size_t i = 0; i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      for (;;) {
        sockaddr_ll from{};
        socklen_t len = sizeof from;
        const ssize_t n = ::recvfrom(fds_[i], buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n <= 0) break;
        if (from.sll_pkttype == PACKET_OUTGOING) continue;  // what we wrote onto this link
        const std::string frame(buffer, static_cast<size_t>(n));
        if (is_radio_datagram(frame)) forward(i, without_udp_checksum(frame));
      }
    }
  }
}

std::string ChannelEmulator::summary_json() const {
  nlohmann::json out;
  out["range_in"] = model_.range_in;
  out["loss_in_range"] = model_.loss_in_range;
  nlohmann::json pairs = nlohmann::json::object();
  for (const auto& [pair, c] : counters_)
    pairs[pair] = {{"forwarded", c.forwarded}, {"out_of_range", c.out_of_range}, {"lost", c.lost}};
  out["pairs"] = pairs;
  nlohmann::json changes = nlohmann::json::array();
  for (const auto& r : range_changes_) changes.push_back({{"t", r.t_s}, {"pair", r.pair}, {"in_range", r.in_range}});
  out["range_changes"] = changes;
  return out.dump();
}

}  // namespace mint::radio
