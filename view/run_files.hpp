#pragma once
// A run's output files as the view reads them: mint.jsonl and trace.tr,
// finished or still growing (a live run flushes mint.jsonl line by line).
// Only complete lines are handed out, so a reader polling a growing file
// never sees half a record.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace mint::view {

struct Chunk {
  std::string text;               // whole lines, each ending in '\n'
  std::uint64_t next_offset = 0;  // where the next read starts
};

// The complete lines of `path` from byte `from` on, at most about
// `max_bytes` (always at least one line when one is complete). A file that
// does not exist yet reads as empty; a file shorter than `from` (rewritten)
// throws std::runtime_error naming it.
Chunk read_lines(const std::string& path, std::uint64_t from, std::size_t max_bytes);

// The network side of an ns-2 wireless trace (old format, as `$ns
// trace-all` writes it) in a compact form for the page:
//   "rx": [[t, from_node, to_node, uid], ...]  hop-level receptions (RTR and
//          AGT "r" lines, a destination logs AGT only: the MAC source is the
//          previous hop)
//   "tx": [[t, node, uid], ...]  routing-layer sends and forwards; the page
//          pairs them with receptions into hops, for packets in flight
// Lines it does not know (M lines, NAM, drops) are skipped; a receive line
// whose fields are malformed is counted in "bad" with its first line number.
nlohmann::json summarise_trace(const std::string& lines, std::uint64_t first_line_number);

// Where ns placed each node at the start, from a NAM trace's node lines
// ("n -t * -s 2 -x 576 -y 464 ..."): {"2": [576, 464], ...} in simulation
// metres. Nodes a robot carries move; the others stay there.
nlohmann::json nam_initial_positions(const std::string& lines);

// The run's name and the paths the view reads.
struct RunFiles {
  std::string dir;
  std::string log() const { return dir + "/mint.jsonl"; }
  std::string trace() const { return dir + "/trace.tr"; }
  std::string nam() const { return dir + "/trace.nam"; }
};

}  // namespace mint::view
