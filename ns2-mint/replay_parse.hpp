// mint-replay's movement-file parsers: ns-2 setdest files (and BonnMotion's
// ns-2 export), BonnMotion's native files and their .params files. Plain
// functions over the file's text (as Tcl read it: UTF-8, lines split on \n);
// the Tcl command "mint-replay-parse" (ns/mint_replay_parse.cc) returns
// their results as the scenario dict tcl/mint-replay.tcl runs.
//
// Lines are matched as Tcl 8.6's regexps matched them before this port:
// whitespace and digits are Tcl's Unicode classes (replay_chars.inc), a
// number is what Tcl's "string is double" accepts, decimal or hex, and
// finite. Node indices are kept as written ("007" is not "7").
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mint::ns2::replay {

// A parse error; what() is the whole message, "mint-replay: NAME:LINE: ...".
class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A number as the scenario keeps it: the file's text (what error messages
// and the testbed's commands see) and its value. text is empty for a
// computed number (a BonnMotion leg's speed).
struct Number {
  std::string text;
  double value = 0.0;
};

struct Position {
  Number x, y;
  std::string where;  // "NAME:LINE" of the line that set it (the last one)
};

// A leg: from its time, to (x, y) at speed v.
struct Leg {
  Number t, x, y, v;
  std::string where;
};

struct Node {
  std::string index;                // the file's node index, as written
  std::optional<Position> initial;  // setdest's "set X_/Y_", BonnMotion's first waypoint
  bool has_legs = false;            // a BonnMotion node has a (maybe empty) leg list
  std::vector<Leg> legs;            // in time order (ties keep the file's order)
};

// The field {0 0 max_x max_y} of a header or a .params file.
struct Field {
  Number x, y;
};

struct Scenario {
  std::optional<Field> field;
  std::vector<Node> nodes;  // in the order the file first names them
};

struct Params {
  std::optional<Field> field;
  int dim = 2;  // coordinates per position: 2, or 3 (z ignored)
};

// A number of a movement line: what (e.g. "time") and where name it in the
// error; min (when given) is the least value allowed.
Number parse_number(const std::string& text, const std::string& what, const std::string& where,
                    std::optional<double> min = std::nullopt);

// name: the file's name in messages (its tail); text: its contents.
Scenario parse_setdest(const std::string& name, const std::string& text);
// dim: 2 (triples "t x y") or 3 (quadruples "t x y z").
Scenario parse_bonnmotion(const std::string& name, const std::string& text, int dim);
// "x=1150.0" lines, or the ns-2 export's "set val(x) 1150.0".
Params parse_params(const std::string& name, const std::string& text);

}  // namespace mint::ns2::replay
