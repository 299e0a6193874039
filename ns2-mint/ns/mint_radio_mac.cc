// Mac/MintRadio: a node's MAC and PHY replaced by a real radio (hybrid
// experiments). The node keeps ns-2's upper layers and its link layer (LL,
// ARP, interface queue); every frame the queue hands to the MAC goes to the
// node's mint-radiod instead (radio::RadioLink), and frames the radio
// receives go up to the LL the moment they reach ns (ns-2's RealTime
// scheduler waits in Tcl's notifier; the link's descriptor wakes it, as
// emulate/'s Agent/Tap does with its socket).
//
// Addresses: the LL and ARP keep writing MAC headers through the MAC the
// node was built with (802.11's header format); this MAC reads them through
// that same object ("addressing"), so nothing above it changes.
// A unicast frame the radio could not deliver after its retries comes back
// as 802.11's would: the packet's xmit_failure_ callback (AODV's and DSR's
// link-break detection), then the queue resumes.
//
// The packet crosses as ns-2's header block, byte for byte (the same ns
// binary sends and receives it; its runs of non-zero bytes, see serialize);
// application payload (AppData) is not carried: ns-2's wireless agents do
// not need it.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include "mac.h"
#include "packet.h"
#include "scheduler.h"
#include "tclcl.h"

#include "ns2-mint/lag_meter.hpp"
#include "radio/radio_link.hpp"

namespace {

constexpr char kPacketMagic[4] = {'N', 'S', 'P', '2'};

class MintRadioMac : public Mac {
 public:
  MintRadioMac() = default;
  ~MintRadioMac() override;
  void recv(Packet* p, Handler* h) override;
  int command(int argc, const char* const* argv) override;

 private:
  static void on_ready(ClientData self, int mask);
  static void on_exit(ClientData self);
  void handle_events();
  void finish_transmit(const mint::radio::RadioEvent& e);
  void deliver_up(const mint::radio::RadioEvent& e);
  std::string serialize(Packet* p) const;
  Packet* deserialize(const std::string& bytes) const;
  void trace(char event, Packet* p, const char* reason, const std::string& extra = "");
  void log(const nlohmann::json& record);
  void log_lag_summary();
  void write_summary();

  Mac* addressing_ = nullptr;
  std::unique_ptr<mint::radio::RadioLink> link_;
  std::string robot_;
  int node_id_ = -1;
  Packet* in_flight_ = nullptr;
  uint64_t in_flight_id_ = 0;
  uint64_t next_frame_id_ = 1;
  Tcl_Channel trace_ = nullptr;
  std::unique_ptr<std::ofstream> log_;
  mint::ns2::LagMeter lag_;
  double next_lag_summary_s_ = 5.0;
  bool daemon_silent_ = false;
  uint64_t sent_ = 0, received_ = 0, undelivered_ = 0, dropped_no_daemon_ = 0;
};

class MintRadioMacClass : public TclClass {
 public:
  MintRadioMacClass() : TclClass("Mac/MintRadio") {}
  TclObject* create(int, const char* const*) override { return new MintRadioMac; }
} class_mint_radio_mac;

MintRadioMac::~MintRadioMac() {
  if (link_) {
    Tcl_DeleteFileHandler(link_->notify_fd());
    Tcl_DeleteExitHandler(on_exit, this);
  }
}

// `exit` in the script: the last lag summary and the counters, then the
// link's thread ends (ns never deletes its objects).
void MintRadioMac::on_exit(ClientData self) {
  auto* mac = static_cast<MintRadioMac*>(self);
  mac->write_summary();
  Tcl_DeleteFileHandler(mac->link_->notify_fd());
  mac->link_.reset();
}

void MintRadioMac::write_summary() {
  log_lag_summary();
  log({{"t", Scheduler::instance().clock()},
       {"type", "radio_counters"},
       {"robot", robot_},
       {"node", node_id_},
       {"sent", sent_},
       {"received", received_},
       {"undelivered", undelivered_},
       {"dropped_no_daemon", dropped_no_daemon_},
       {"clock_offset_s", link_ ? link_->clock_offset_s() : 0.0},
       {"clock_uncertainty_s", link_ ? link_->clock_uncertainty_s() : 0.0}});
}

int MintRadioMac::command(int argc, const char* const* argv) {
  Tcl& tcl = Tcl::instance();
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "addressing" && argc == 3) {  // the MAC the node was built with
    addressing_ = dynamic_cast<Mac*>(TclObject::lookup(argv[2]));
    if (!addressing_) {
      tcl.resultf("mint-radio: %s is not a MAC", argv[2]);
      return TCL_ERROR;
    }
    index_ = addressing_->addr();
    return TCL_OK;
  }
  if (cmd == "trace-channel" && argc == 3) {
    int mode = 0;
    trace_ = Tcl_GetChannel(tcl.interp(), argv[2], &mode);
    if (!trace_) return TCL_ERROR;
    return TCL_OK;
  }
  if (cmd == "log" && argc == 3) {  // radio.jsonl
    log_ = std::make_unique<std::ofstream>(argv[2], std::ios::app);
    if (!*log_) {
      tcl.resultf("mint-radio: cannot write %s", argv[2]);
      return TCL_ERROR;
    }
    return TCL_OK;
  }
  // connect ROBOT NODE ENDPOINT INTERFACE EXPERIMENT_ID ?SERVER_KEY? ?CLIENT_KEYS_DIR?
  if (cmd == "connect" && argc >= 7 && argc <= 9) {
    if (!addressing_) {
      tcl.resultf("mint-radio: call addressing first");
      return TCL_ERROR;
    }
    mint::radio::RadioLinkConfig config;
    robot_ = argv[2];
    node_id_ = std::atoi(argv[3]);
    config.endpoint = argv[4];
    config.interface = argv[5];
    config.experiment_id = std::strtoull(argv[6], nullptr, 10);
    if (argc >= 8) config.server_public_key_z85 = argv[7];
    config.mac_address = index_;
    try {
      if (argc == 9 && argv[8][0] != '\0') config.client_keys = mint::zmqlink::read_curve_keypair(argv[8], "client");
      link_ = std::make_unique<mint::radio::RadioLink>(config);
    } catch (const std::exception& e) {
      Tcl_SetObjResult(tcl.interp(), Tcl_NewStringObj(("robot " + robot_ + "'s radio: " + e.what()).c_str(), -1));
      return TCL_ERROR;
    }
    Tcl_CreateFileHandler(link_->notify_fd(), TCL_READABLE, on_ready, this);
    Tcl_CreateExitHandler(on_exit, this);
    log({{"t", Scheduler::instance().clock()},
         {"type", "radio_attach"},
         {"robot", robot_},
         {"node", node_id_},
         {"daemon", config.endpoint},
         {"interface", config.interface},
         {"mac", index_},
         {"retry_limit", link_->retry_limit()}});
    return TCL_OK;
  }
  if (cmd == "clock-offset" && argc == 2) {
    tcl.resultf("%.6f %.6f", link_ ? link_->clock_offset_s() : 0.0, link_ ? link_->clock_uncertainty_s() : 0.0);
    return TCL_OK;
  }
  if (cmd == "counters" && argc == 2) {
    tcl.resultf("sent %lu received %lu undelivered %lu dropped_no_daemon %lu", (unsigned long)sent_,
                (unsigned long)received_, (unsigned long)undelivered_, (unsigned long)dropped_no_daemon_);
    return TCL_OK;
  }
  return Mac::command(argc, argv);
}

// ns-2's header block is every registered header side by side (several
// kB), nearly all zero for any one packet: it crosses as the runs of bytes
// that are not zero — (u32 offset, u16 length, bytes) each — which keeps a
// frame within one Ethernet/802.11 MTU.
std::string MintRadioMac::serialize(Packet* p) const {
  std::string out(kPacketMagic, sizeof kPacketMagic);
  const uint32_t length = static_cast<uint32_t>(Packet::hdrlen_);
  out.append(reinterpret_cast<const char*>(&length), sizeof length);
  const unsigned char* bits = p->bits();
  const size_t n = static_cast<size_t>(Packet::hdrlen_);
  for (size_t i = 0; i < n;) {
    if (bits[i] == 0) {
      ++i;
      continue;
    }
    size_t end = i, zeros = 0;  // a run ends at 8 zero bytes (cheaper than a new run's 6)
    while (end < n && zeros < 8 && end - i < 0xffff) {
      zeros = bits[end] == 0 ? zeros + 1 : 0;
      ++end;
    }
    end -= zeros;
    const uint32_t offset = static_cast<uint32_t>(i);
    const uint16_t run = static_cast<uint16_t>(end - i);
    out.append(reinterpret_cast<const char*>(&offset), sizeof offset);
    out.append(reinterpret_cast<const char*>(&run), sizeof run);
    out.append(reinterpret_cast<const char*>(bits + i), run);
    i = end;
  }
  return out;
}

Packet* MintRadioMac::deserialize(const std::string& bytes) const {
  const size_t header = sizeof kPacketMagic + sizeof(uint32_t);
  if (bytes.size() < header || std::memcmp(bytes.data(), kPacketMagic, sizeof kPacketMagic) != 0) return nullptr;
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + sizeof kPacketMagic, sizeof length);
  if (length != static_cast<uint32_t>(Packet::hdrlen_)) return nullptr;  // another ns build
  Packet* p = Packet::alloc();                                           // zeroed
  unsigned char* bits = p->bits();
  for (size_t at = header; at < bytes.size();) {
    uint32_t offset = 0;
    uint16_t run = 0;
    if (bytes.size() - at < sizeof offset + sizeof run) {
      Packet::free(p);
      return nullptr;
    }
    std::memcpy(&offset, bytes.data() + at, sizeof offset);
    std::memcpy(&run, bytes.data() + at + sizeof offset, sizeof run);
    at += sizeof offset + sizeof run;
    if (run > bytes.size() - at || offset > length || run > length - offset) {
      Packet::free(p);
      return nullptr;
    }
    std::memcpy(bits + offset, bytes.data() + at, run);
    at += run;
  }
  hdr_cmn* ch = HDR_CMN(p);
  ch->direction() = hdr_cmn::UP;
  ch->xmit_failure_ = nullptr;  // the sender's callback, not ours
  ch->xmit_failure_data_ = nullptr;
  return p;
}

void MintRadioMac::recv(Packet* p, Handler* h) {
  hdr_cmn* ch = HDR_CMN(p);
  if (ch->direction() == hdr_cmn::UP) {  // nothing below us sends up: not from the simulated channel
    Packet::free(p);
    return;
  }
  callback_ = h;
  if (!link_ || daemon_silent_) {
    ++dropped_no_daemon_;
    trace('D', p, "NRD");  // no radio daemon
    Packet::free(p);
    resume();
    return;
  }
  const int dst = addressing_->hdr_dst(reinterpret_cast<char*>(HDR_MAC(p)));
  in_flight_ = p;
  in_flight_id_ = next_frame_id_++;
  ++sent_;
  trace('s', p, "---");
  link_->transmit(in_flight_id_, static_cast<u_int32_t>(dst) == MAC_BROADCAST ? -1 : dst, serialize(p));
}

void MintRadioMac::on_ready(ClientData self, int) {
  auto* mac = static_cast<MintRadioMac*>(self);
  if (mac->link_) mac->handle_events();
}

void MintRadioMac::handle_events() {
  using Kind = mint::radio::RadioEvent::Kind;
  for (const auto& e : link_->drain()) {
    switch (e.kind) {
      case Kind::TransmitResult:
        finish_transmit(e);
        break;
      case Kind::Received:
        deliver_up(e);
        break;
      case Kind::DaemonSilent:
        daemon_silent_ = true;
        std::fprintf(stderr, "mint: robot %s (node %d): %s: its packets are dropped until it answers\n", robot_.c_str(),
                     node_id_, e.message.c_str());
        log({{"t", Scheduler::instance().clock()},
             {"type", "radio_fault"},
             {"robot", robot_},
             {"node", node_id_},
             {"fault", "daemon silent"},
             {"message", e.message}});
        break;
      case Kind::DaemonBack:
        daemon_silent_ = false;
        log({{"t", Scheduler::instance().clock()},
             {"type", "radio_fault"},
             {"robot", robot_},
             {"node", node_id_},
             {"fault", "daemon back"}});
        break;
      case Kind::Rejected:
        std::fprintf(stderr, "mint: robot %s's radio daemon: %s\n", robot_.c_str(), e.message.c_str());
        break;
    }
  }
  if (Scheduler::instance().clock() >= next_lag_summary_s_) log_lag_summary();
}

void MintRadioMac::finish_transmit(const mint::radio::RadioEvent& e) {
  if (!in_flight_ || e.frame_id != in_flight_id_) return;
  Packet* p = in_flight_;
  in_flight_ = nullptr;
  if (e.delivered) {
    Packet::free(p);
  } else {
    ++undelivered_;
    hdr_cmn* ch = HDR_CMN(p);
    trace('D', p, e.timed_out ? "NRD" : "RET", " attempts=" + std::to_string(e.attempts));
    if (ch->xmit_failure_) {
      ch->xmit_failure_(p, ch->xmit_failure_data_);  // takes the packet (AODV: link broken)
    } else {
      Packet::free(p);
    }
  }
  resume();
}

void MintRadioMac::deliver_up(const mint::radio::RadioEvent& e) {
  Packet* p = deserialize(e.ns_packet);
  if (!p) {
    std::fprintf(stderr, "mint: robot %s's radio delivered a frame that is not an ns packet of this run: dropped\n",
                 robot_.c_str());
    return;
  }
  const int dst = addressing_->hdr_dst(reinterpret_cast<char*>(HDR_MAC(p)));
  if (static_cast<u_int32_t>(dst) != MAC_BROADCAST && dst != index_) {
    Packet::free(p);
    return;
  }
  const double lag_ms = (mint::radio::RadioLink::wall_s() - e.arrival_local_s) * 1000.0;
  lag_.record(lag_ms);
  ++received_;
  char extra[64];
  std::snprintf(extra, sizeof extra, " lag_ms=%.3f", lag_ms);
  trace('r', p, "---", extra);
  uptarget_->recv(p, static_cast<Handler*>(nullptr));
}

void MintRadioMac::trace(char event, Packet* p, const char* reason, const std::string& extra) {
  if (!trace_) return;
  hdr_cmn* ch = HDR_CMN(p);
  char* mh = reinterpret_cast<char*>(HDR_MAC(p));
  char line[256];
  // The old wireless format's leading fields (event, time, node, layer,
  // reason, uid, type, size), layer RAD: the packet crossed a real radio.
  std::snprintf(line, sizeof line, "%c %.9f _%d_ RAD %s %d %s %d [%x %x] radio%s\n", event,
                Scheduler::instance().clock(), node_id_, reason, ch->uid(), packet_info.name(ch->ptype()), ch->size(),
                static_cast<unsigned>(addressing_->hdr_dst(mh)), static_cast<unsigned>(addressing_->hdr_src(mh)),
                extra.c_str());
  Tcl_Write(trace_, line, -1);
}

void MintRadioMac::log(const nlohmann::json& record) {
  if (log_) *log_ << record.dump() << '\n' << std::flush;
}

void MintRadioMac::log_lag_summary() {
  next_lag_summary_s_ = Scheduler::instance().clock() + 5.0;
  nlohmann::json record = lag_.summary();
  record["t"] = Scheduler::instance().clock();
  record["type"] = "radio_lag";
  record["robot"] = robot_;
  record["node"] = node_id_;
  log(record);
}

}  // namespace
