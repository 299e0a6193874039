// mint-replay's movement-file parsers (ns2-mint/replay_parse.*, the
// "mint-replay-parse" command behind tcl/mint-replay.tcl). Input:
// [format][file bytes]; format % 4: setdest, BonnMotion 2-D, BonnMotion 3-D,
// a BonnMotion .params file. A ParseError is a fine answer when it says
// where (the file name and line); one that does not, any other exception,
// a crash, a hang or a scenario that breaks what mint-replay-run relies on
// (finite numbers, times and speeds not negative, legs in time order, both
// coordinates of an initial position) is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ns2-mint/replay_parse.hpp"

namespace {

namespace replay = mint::ns2::replay;

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "replay_parse_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

// A number the scenario keeps reads back as itself.
void check_number(const replay::Number& n, bool computed_ok, const char* what) {
  if (!std::isfinite(n.value)) finding("a number is not finite", what);
  if (n.text.empty()) {
    if (!computed_ok) finding("a number has no text", what);
    return;
  }
  const replay::Number again = replay::parse_number(n.text, what, "again");
  if (again.value != n.value || again.text != n.text) finding("a number does not read back as itself", n.text);
}

void check_where(const std::string& where, const std::string& name) {
  if (where.rfind(name + ":", 0) != 0) finding("a position or leg does not say where it is from", where);
}

void check_scenario(const replay::Scenario& s, const std::string& name, bool bonnmotion) {
  if (s.field) {
    check_number(s.field->x, false, "field x");
    check_number(s.field->y, false, "field y");
  }
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const replay::Node& node = s.nodes[i];
    if (bonnmotion && node.index != std::to_string(i)) finding("BonnMotion nodes are not numbered in order", node.index);
    if (!node.initial && node.legs.empty()) finding("a node with neither a position nor a leg", node.index);
    if (node.initial) {
      check_number(node.initial->x, false, "X");
      check_number(node.initial->y, false, "Y");
      check_where(node.initial->where, name);
    }
    double t = 0;
    for (const replay::Leg& leg : node.legs) {
      check_number(leg.t, false, "time");
      check_number(leg.x, false, "x");
      check_number(leg.y, false, "y");
      check_number(leg.v, bonnmotion, "speed");
      check_where(leg.where, name);
      if (leg.t.value < t || leg.v.value < 0) finding("a leg back in time or at a negative speed", leg.where);
      if (bonnmotion && !(leg.v.value > 0)) finding("a BonnMotion leg that does not move", leg.where);
      t = leg.t.value;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int format = data[0] % 4;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string name = format == 3 ? "scenario.params" : "scenario.movements";
  try {
    if (format == 3) {
      const replay::Params p = replay::parse_params(name, text);
      if (p.dim != 2 && p.dim != 3) finding("a dimension that is neither 2 nor 3", std::to_string(p.dim));
      if (p.field && (p.field->x.value < 0 || p.field->y.value < 0)) finding("a negative field", p.field->x.text);
    } else if (format == 0) {
      check_scenario(replay::parse_setdest(name, text), name, false);
    } else {
      check_scenario(replay::parse_bonnmotion(name, text, format + 1), name, true);
    }
  } catch (const replay::ParseError& e) {
    const std::string message = e.what();
    if (message.rfind("mint-replay: " + name + ":", 0) != 0) finding("a parse error that does not say where", message);
  }
  return 0;
}
