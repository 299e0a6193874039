#include "view/run_files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mint::view {
namespace {

// "_12_" -> 12, or -1.
long node_field(const std::string& s) {
  if (s.size() < 3 || s.front() != '_' || s.back() != '_') return -1;
  try {
    std::size_t used = 0;
    const long v = std::stol(s.substr(1, s.size() - 2), &used);
    return used == s.size() - 2 && v >= 0 ? v : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

long integer_field(const std::string& s, int base) {
  try {
    std::size_t used = 0;
    const long v = std::stol(s, &used, base);
    return used == s.size() ? v : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

bool number_field(const std::string& s, double& v) {
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

Chunk read_lines(const std::string& path, std::uint64_t from, std::size_t max_bytes) {
  Chunk chunk;
  chunk.next_offset = from;
  std::ifstream in(path, std::ios::binary);
  if (!in) return chunk;  // not written yet
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  if (size < from)
    throw std::runtime_error(path + " is " + std::to_string(size) + " bytes, shorter than offset " +
                             std::to_string(from) + " (was it rewritten?)");
  const std::size_t wanted = static_cast<std::size_t>(size - from);
  if (wanted == 0) return chunk;
  in.seekg(static_cast<std::streamoff>(from));
  std::string text(wanted, '\0');
  in.read(text.data(), static_cast<std::streamsize>(wanted));
  text.resize(static_cast<std::size_t>(in.gcount()));
  // Cut at the last newline within max_bytes, or at the first one after it.
  std::size_t end = std::string::npos;
  if (text.size() <= max_bytes) {
    end = text.rfind('\n');
  } else {
    if (max_bytes > 0) end = text.rfind('\n', max_bytes - 1);
    if (end == std::string::npos) end = text.find('\n');
  }
  if (end == std::string::npos) return chunk;  // no complete line yet
  text.resize(end + 1);
  chunk.next_offset = from + text.size();
  chunk.text = std::move(text);
  return chunk;
}

nlohmann::json summarise_trace(const std::string& lines, std::uint64_t first_line_number) {
  nlohmann::json rx = nlohmann::json::array();
  nlohmann::json tx = nlohmann::json::array();
  long bad = 0;
  std::uint64_t first_bad = 0;
  std::istringstream in(lines);
  std::string line;
  std::vector<std::string> f;
  for (std::uint64_t number = first_line_number; std::getline(in, line); ++number) {
    if (line.size() < 2 || line[1] != ' ') continue;
    const char event = line[0];
    if (event != 'r' && event != 's' && event != 'f') continue;
    if (line.compare(2, 2, "-t") == 0) continue;  // new trace format: not read
    f.clear();
    std::istringstream words(line);
    for (std::string w; f.size() < 12 && words >> w;) f.push_back(w);
    if (f.size() < 4 || (f[3] != "RTR" && f[3] != "AGT")) continue;  // MAC, IFQ, ... lines
    double t = 0;
    const long node = f.size() >= 12 ? node_field(f[2]) : -1;
    const long uid = f.size() >= 12 ? integer_field(f[5], 10) : -1;
    const long mac_src = f.size() >= 12 ? integer_field(f[10], 16) : -1;  // [duration dst src type], hex
    if (node < 0 || uid < 0 || !number_field(f[1], t) || (event == 'r' && mac_src < 0)) {
      if (bad++ == 0) first_bad = number;
      continue;
    }
    if (event == 'r' && mac_src != node)  // a destination logs its reception at AGT only
      rx.push_back({t, mac_src, node, uid});
    else if (event != 'r' && f[3] == "RTR")
      tx.push_back({t, node, uid});
  }
  nlohmann::json out = {{"rx", rx}, {"tx", tx}, {"bad", bad}};
  if (bad > 0) out["first_bad_line"] = first_bad;
  return out;
}

nlohmann::json nam_initial_positions(const std::string& lines) {
  nlohmann::json nodes = nlohmann::json::object();
  std::istringstream in(lines);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("n -t * ", 0) != 0) continue;
    std::istringstream words(line.substr(7));
    std::string key, value, id;
    double x = 0, y = 0;
    bool has_x = false, has_y = false;
    while (words >> key >> value) {
      if (key == "-s") id = value;
      if (key == "-x") has_x = number_field(value, x);
      if (key == "-y") has_y = number_field(value, y);
    }
    if (!id.empty() && has_x && has_y) nodes[id] = {x, y};
  }
  return nodes;
}

}  // namespace mint::view
