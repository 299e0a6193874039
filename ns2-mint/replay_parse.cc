// mint-replay's movement-file parsers (see replay_parse.hpp).
#include "ns2-mint/replay_parse.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <system_error>

namespace mint::ns2::replay {

namespace {

struct CharRange {
  char32_t lo, hi;
};
#include "ns2-mint/replay_chars.inc"

template <std::size_t N>
bool in(const CharRange (&table)[N], char32_t c) {
  const auto* it = std::upper_bound(std::begin(table), std::end(table), c,
                                    [](char32_t v, const CharRange& r) { return v < r.lo; });
  return it != std::begin(table) && c <= (it - 1)->hi;
}
bool is_space(char32_t c) { return in(kTclSpace, c); }
bool is_digit(char32_t c) { return in(kTclDigit, c); }
bool is_word(char32_t c) { return in(kTclWord, c); }
// string trim's default set: the spaces and NUL.
bool is_trimmed(char32_t c) { return c == 0 || is_space(c); }

bool continuation(unsigned char b) { return (b & 0xC0) == 0x80; }

// One character of Tcl's internal UTF-8 at s[i]: its code point and length.
// As Tcl_UtfToUniChar: a byte that starts no valid sequence is the Latin-1
// character of that byte (so a raw 0xA0 is a no-break space); C0 80 is NUL.
std::pair<char32_t, std::size_t> char_at(const std::string& s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  const std::size_t left = s.size() - i;
  auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  if ((b & 0xE0) == 0xC0 && left >= 2 && continuation(at(1))) {
    const char32_t c = ((b & 0x1Fu) << 6) | (at(1) & 0x3Fu);
    if (c == 0 || c >= 0x80) return {c, 2};
  } else if ((b & 0xF0) == 0xE0 && left >= 3 && continuation(at(1)) && continuation(at(2))) {
    const char32_t c = ((b & 0x0Fu) << 12) | ((at(1) & 0x3Fu) << 6) | (at(2) & 0x3Fu);
    if (c > 0x7FF) return {c, 3};
  } else if ((b & 0xF8) == 0xF0 && left >= 4 && continuation(at(1)) && continuation(at(2)) && continuation(at(3))) {
    const char32_t c = ((b & 0x07u) << 18) | ((at(1) & 0x3Fu) << 12) | ((at(2) & 0x3Fu) << 6) | (at(3) & 0x3Fu);
    if (c >= 0x10000 && c <= 0x10FFFF) return {c, 4};
  }
  return {b, 1};
}

// A cursor over one line, with the pieces of the regexps the Tcl parser had.
class Scan {
 public:
  explicit Scan(const std::string& s, std::size_t i = 0) : s_(s), i_(i) {}
  std::size_t pos() const { return i_; }
  bool done() const { return i_ >= s_.size(); }
  char32_t peek() const { return char_at(s_, i_).first; }
  void next() { i_ += char_at(s_, i_).second; }
  bool lit(const char* text) {  // an ASCII literal
    const std::size_t n = std::strlen(text);
    if (s_.compare(i_, n, text) != 0) return false;
    i_ += n;
    return true;
  }
  // Characters while pred: their count (\s*, \d+, \w+ ...).
  template <class Pred>
  std::size_t skip(Pred pred) {
    std::size_t n = 0;
    for (; !done() && pred(peek()); ++n) next();
    return n;
  }
  std::size_t spaces() { return skip(is_space); }
  // \S+: the text up to the next space, "" when there is none.
  std::string token() {
    const std::size_t from = i_;
    skip([](char32_t c) { return !is_space(c); });
    return s_.substr(from, i_ - from);
  }
  // \d+ (Tcl's Unicode digits), "" when there is none.
  std::string digits() {
    const std::size_t from = i_;
    skip(is_digit);
    return s_.substr(from, i_ - from);
  }
  std::string rest() const { return s_.substr(std::min(i_, s_.size())); }

 private:
  const std::string& s_;
  std::size_t i_;
};

// Where s[from, to) ends without its trailing characters matching pred.
template <class Pred>
std::size_t end_without(const std::string& s, std::size_t from, std::size_t to, Pred pred) {
  std::size_t end = from;
  for (std::size_t i = from; i < to;) {
    const auto [c, n] = char_at(s, i);
    i += n;
    if (!pred(c)) end = i;
  }
  return end;
}

bool has_space(const std::string& s) {
  Scan scan(s);
  scan.skip([](char32_t c) { return !is_space(c); });
  return !scan.done();
}

// \s*(\S+)\s*$ from scan's position: the token, or nullopt.
std::optional<std::string> last_token(Scan& scan) {
  scan.spaces();
  std::string value = scan.token();
  scan.spaces();
  if (value.empty() || !scan.done()) return std::nullopt;
  return value;
}

std::string tcl_trim(const std::string& s) {
  Scan scan(s);
  scan.skip(is_trimmed);
  const std::size_t from = scan.pos();
  return s.substr(from, end_without(s, from, s.size(), is_trimmed) - from);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t from = 0;
  for (std::size_t nl; (nl = text.find('\n', from)) != std::string::npos; from = nl + 1)
    lines.push_back(text.substr(from, nl - from));
  lines.push_back(text.substr(from));
  return lines;
}

std::string where_of(const std::string& name, std::size_t lineno) { return name + ":" + std::to_string(lineno); }

[[noreturn]] void fail(const std::string& where, const std::string& message) {
  throw ParseError("mint-replay: " + where + ": " + message);
}

// --- numbers: what Tcl 8.6's "string is double" accepts, less what Tcl and
// the testbed's commands (strtod) read differently.

bool ascii_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }
bool dec(char c) { return c >= '0' && c <= '9'; }
bool hex(char c) { return dec(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }

// The value of a decimal number past from_chars' range: 0 when it is tiny
// (Tcl reads 1e-400 as 0.0), nullopt when it is huge (1e400: infinite).
std::optional<double> out_of_range(const std::string& digits_and_exponent) {
  const std::size_t e = digits_and_exponent.find_first_of("eE");
  const std::string mantissa = digits_and_exponent.substr(0, e);
  long exponent = 0;
  if (e != std::string::npos) {
    const char* p = digits_and_exponent.c_str() + e + 1;
    if (*p == '+') ++p;
    long v = 0;
    const auto r = std::from_chars(p, digits_and_exponent.c_str() + digits_and_exponent.size(), v);
    exponent = r.ec == std::errc{} ? v : (*p == '-' ? -1000000 : 1000000);
  }
  const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
  const std::size_t first = mantissa.find_first_of("123456789");
  if (first == std::string::npos) return 0.0;
  // The first significant digit's power of ten.
  const long power = first < point ? static_cast<long>(point - first - 1) : -static_cast<long>(first - point);
  if (power + exponent >= 0) return std::nullopt;
  return 0.0;
}

// The value of a number (no sign, no spaces), nullopt if it is none.
std::optional<double> unsigned_value(const std::string& s) {
  const char* const end = s.c_str() + s.size();
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    // Tcl's hex integers (as strtod and ns's "at" read them too); no hex fractions.
    if (!std::all_of(s.begin() + 2, s.end(), hex)) return std::nullopt;
    double v = 0;
    const auto r = std::from_chars(s.c_str() + 2, end, v, std::chars_format::hex);
    return r.ec == std::errc{} ? v : HUGE_VAL;  // out of range: too many digits
  }
  std::size_t i = 0, digits = 0;
  for (; i < s.size() && dec(s[i]); ++i) ++digits;
  if (i < s.size() && s[i] == '.')
    for (++i; i < s.size() && dec(s[i]); ++i) ++digits;
  if (digits == 0) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    const std::size_t from = i;
    while (i < s.size() && dec(s[i])) ++i;
    if (i == from) return std::nullopt;
  }
  if (i != s.size()) return std::nullopt;
  double v = 0;
  if (std::from_chars(s.c_str(), end, v).ec == std::errc{}) return v;
  return out_of_range(s);
}

}  // namespace

Number parse_number(const std::string& text, const std::string& what, const std::string& where,
                    std::optional<double> min) {
  std::size_t from = 0, to = text.size();
  while (from < to && ascii_space(text[from])) ++from;
  while (to > from && ascii_space(text[to - 1])) --to;
  std::string s = text.substr(from, to - from);
  const bool minus = !s.empty() && s[0] == '-';
  const std::size_t body = !s.empty() && (s[0] == '-' || s[0] == '+') ? 1 : 0;
  const std::optional<double> v = unsigned_value(s.substr(body));
  // Not Tcl's: 1e400 (infinite to Tcl), 0b101 and 0o17 (binary and octal to
  // Tcl, no numbers to the testbed's commands).
  if (!v || !std::isfinite(*v)) fail(where, what + " \"" + text + "\" is not a finite number");
  const double value = minus ? -*v : *v;
  if (min && value < *min) fail(where, what + " " + text + " is negative");
  // An integer with leading zeros is decimal: Tcl read 010 as octal 8 (and
  // 08 as no number), strtod and ns read 10.
  const std::size_t digits = s.find_first_not_of('0', body);
  if (s.size() > body + 1 && s[body] == '0' &&
      std::all_of(s.begin() + static_cast<long>(body), s.end(), dec))
    s = s.substr(0, body) + (digits == std::string::npos ? "0" : s.substr(digits));
  return Number{s, value};
}

namespace {

// --- setdest

// "# ... max x: X, max y: Y": setdest's header (the last on the line).
std::optional<std::pair<std::string, std::string>> match_header(const std::string& text) {
  if (text.empty() || text[0] != '#') return std::nullopt;
  // [-0-9.eE+]+
  auto run = [&text](Scan& scan) {
    const std::size_t from = scan.pos();
    scan.skip([](char32_t c) { return c == '-' || c == '.' || c == 'e' || c == 'E' || c == '+' || (c >= '0' && c <= '9'); });
    return text.substr(from, scan.pos() - from);
  };
  for (std::size_t p = text.rfind("max x:"); p != std::string::npos && p >= 1;
       p = p == 1 ? std::string::npos : text.rfind("max x:", p - 1)) {
    Scan scan(text, p + 6);
    scan.spaces();
    const std::string mx = run(scan);
    if (mx.empty() || !scan.lit(",")) continue;
    scan.spaces();
    if (!scan.lit("max y:")) continue;
    scan.spaces();
    const std::string my = run(scan);
    if (!my.empty()) return std::make_pair(mx, my);
  }
  return std::nullopt;
}

struct AxisLine {
  std::string node, value;
  char axis;
};

// "$node_(I) set X_ V"
std::optional<AxisLine> match_axis(const std::string& text) {
  Scan scan(text);
  AxisLine line;
  if (!scan.lit("$node_(") || (line.node = scan.digits()).empty() || !scan.lit(")") || !scan.spaces() ||
      !scan.lit("set") || !scan.spaces())
    return std::nullopt;
  const char32_t axis = scan.done() ? 0 : scan.peek();
  if (axis != 'X' && axis != 'Y' && axis != 'Z') return std::nullopt;
  line.axis = static_cast<char>(axis);
  scan.next();
  if (!scan.lit("_") || !scan.spaces()) return std::nullopt;
  line.value = scan.rest();
  if (line.value.empty() || has_space(line.value)) return std::nullopt;
  return line;
}

struct SetdestLine {
  std::string t, node, x, y, v;
};

// $ns_ at T "$node_(I) setdest X Y V"
std::optional<SetdestLine> match_setdest(const std::string& text) {
  Scan scan(text);
  SetdestLine line;
  if (!scan.lit("$ns")) return std::nullopt;
  scan.lit("_");
  if (!scan.spaces() || !scan.lit("at") || !scan.spaces() || (line.t = scan.token()).empty() || !scan.spaces() ||
      !scan.lit("\"$node_(") || (line.node = scan.digits()).empty() || !scan.lit(")") || !scan.spaces() ||
      !scan.lit("setdest") || !scan.spaces() || (line.x = scan.token()).empty() || !scan.spaces() ||
      (line.y = scan.token()).empty() || !scan.spaces())
    return std::nullopt;
  // (\S+)\s*"$: the speed, spaces, the closing quote.
  const std::string rest = scan.rest();
  if (rest.size() < 2 || rest.back() != '"') return std::nullopt;
  line.v = rest.substr(0, end_without(rest, 0, rest.size() - 1, is_space));
  if (line.v.empty() || has_space(line.v)) return std::nullopt;
  return line;
}

// \m[XYZ]_\M: X_, Y_ or Z_ as a word of its own.
bool has_axis_word(const std::string& text) {
  char32_t before = 0;
  for (std::size_t i = 0; i < text.size();) {
    const auto [c, n] = char_at(text, i);
    if ((c == 'X' || c == 'Y' || c == 'Z') && i + 1 < text.size() && text[i + 1] == '_' && !is_word(before) &&
        (i + 2 >= text.size() || !is_word(char_at(text, i + 2).first)))
      return true;
    before = c;
    i += n;
  }
  return false;
}

// A line that names movement but is none of setdest's forms is an error, not
// silently skipped: setdest|node_|\$ns_?\s+at|\m[XYZ]_\M.
bool mentions_movement(const std::string& text) {
  if (text.find("setdest") != std::string::npos || text.find("node_") != std::string::npos) return true;
  for (std::size_t p = text.find("$ns"); p != std::string::npos; p = text.find("$ns", p + 1)) {
    Scan scan(text, p + 3);
    scan.lit("_");
    if (scan.spaces() && scan.lit("at")) return true;
  }
  return has_axis_word(text);
}

// The nodes of a setdest file as they are read: an initial position may
// lack X or Y until the end.
struct SetdestNodes {
  struct Initial {
    std::optional<Number> x, y;
    std::string where;
  };
  std::vector<std::pair<std::string, Initial>> initial;  // in the order of their first X_ or Y_
  std::vector<std::pair<std::string, std::vector<Leg>>> legs;  // in the order of their first leg
  std::map<std::string, std::size_t> initial_at, legs_at;

  template <class T>
  static T& entry(std::vector<std::pair<std::string, T>>& list, std::map<std::string, std::size_t>& at,
                  const std::string& node) {
    const auto [it, added] = at.emplace(node, list.size());
    if (added) list.emplace_back(node, T{});
    return list[it->second].second;
  }
};

void read_setdest_line(const std::string& text, const std::string& where, SetdestNodes& nodes) {
  if (const auto a = match_axis(text)) {
    const Number value = parse_number(a->value, std::string(1, a->axis) + "_", where);
    if (a->axis == 'Z') return;
    auto& initial = SetdestNodes::entry(nodes.initial, nodes.initial_at, a->node);
    (a->axis == 'X' ? initial.x : initial.y) = value;
    initial.where = where;
  } else if (const auto s = match_setdest(text)) {
    Leg leg;
    leg.t = parse_number(s->t, "time", where, 0.0);
    leg.x = parse_number(s->x, "x", where);
    leg.y = parse_number(s->y, "y", where);
    leg.v = parse_number(s->v, "speed", where, 0.0);
    leg.where = where;
    SetdestNodes::entry(nodes.legs, nodes.legs_at, s->node).push_back(leg);
  } else if (mentions_movement(text)) {
    fail(where,
         "cannot parse this movement line (setdest writes \"$node_(i) set X_ x\" and \"$ns_ at T "
         "\\\"$node_(i) setdest x y v\\\"\"): " +
             text);
  }
}

}  // namespace

Scenario parse_setdest(const std::string& name, const std::string& text) {
  Scenario scenario;
  SetdestNodes nodes;
  std::size_t lineno = 0;
  for (const std::string& line : split_lines(text)) {
    const std::string where = where_of(name, ++lineno);
    const std::string trimmed = tcl_trim(line);
    if (const auto header = match_header(trimmed)) {
      const Number x = parse_number(header->first, "max x", where, 0.0);
      scenario.field = Field{x, parse_number(header->second, "max y", where, 0.0)};
    }
    if (trimmed.empty() || trimmed[0] == '#' || trimmed.find("$god_") != std::string::npos) continue;
    read_setdest_line(trimmed, where, nodes);
  }
  for (auto& [index, initial] : nodes.initial) {
    if (!initial.x || !initial.y) fail(initial.where, "node " + index + " has only one of X_ and Y_");
    Node node;
    node.index = index;
    node.initial = Position{*initial.x, *initial.y, initial.where};
    scenario.nodes.push_back(node);
  }
  for (auto& [index, legs] : nodes.legs) {
    // Legs in time order (setdest writes them so); ties keep their order.
    std::stable_sort(legs.begin(), legs.end(), [](const Leg& a, const Leg& b) { return a.t.value < b.t.value; });
    const auto at = nodes.initial_at.find(index);
    if (at == nodes.initial_at.end()) {
      scenario.nodes.push_back(Node{index, std::nullopt, true, {}});
      scenario.nodes.back().legs = std::move(legs);
    } else {
      scenario.nodes[at->second].has_legs = true;
      scenario.nodes[at->second].legs = std::move(legs);
    }
  }
  return scenario;
}

// --- BonnMotion

namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  Scan scan(line);
  for (scan.spaces(); !scan.done(); scan.spaces()) out.push_back(scan.token());
  return out;
}

// One node's line: waypoints "t x y" (or "t x y z"); a leg to each waypoint
// from the previous one, starting at the previous one's time.
Node bonnmotion_node(const std::vector<std::string>& values, std::size_t tuple, const std::string& where) {
  Node node;
  node.has_legs = true;
  Number t0, x0, y0;
  for (std::size_t k = 0; k < values.size(); k += tuple) {
    const Number t = parse_number(values[k], "time", where, 0.0);
    const Number x = parse_number(values[k + 1], "x", where);
    const Number y = parse_number(values[k + 2], "y", where);
    if (k == 0) {
      node.initial = Position{x, y, where};
    } else if (t.value < t0.value) {
      fail(where, "time " + t.text + " goes back (after " + t0.text + ")");
    } else if (t.value > t0.value) {
      const double d = std::hypot(x.value - x0.value, y.value - y0.value);
      const double v = d / (t.value - t0.value);
      // Not Tcl's: it scheduled an infinite speed (far apart, or a tiny time step).
      if (!std::isfinite(v))
        fail(where, "the leg to (" + x.text + ", " + y.text + ") from time " + t0.text + " to " + t.text +
                        " is infinitely fast");
      // A step too small for its time (v underflows to 0) moves nothing: Tcl's
      // leg at speed 0.0 stopped the intended motion instead.
      if (d > 0 && v > 0) node.legs.push_back(Leg{t0, x, y, Number{"", v}, where});
    }
    t0 = t;
    x0 = x;
    y0 = y;
  }
  return node;
}

}  // namespace

Scenario parse_bonnmotion(const std::string& name, const std::string& text, int dim) {
  if (dim != 2 && dim != 3) throw std::invalid_argument("parse_bonnmotion: dim must be 2 or 3");
  const std::size_t tuple = static_cast<std::size_t>(dim) + 1;
  Scenario scenario;
  std::size_t lineno = 0;
  for (const std::string& line : split_lines(text)) {
    const std::string where = where_of(name, ++lineno);
    const std::vector<std::string> values = tokens(line);
    if (values.empty() || values[0][0] == '#') continue;
    if (values.size() % tuple != 0)
      fail(where, std::string("expected ") + (tuple == 3 ? "triples \"t x y\"" : "quadruples \"t x y z\"") +
                      ", got " + std::to_string(values.size()) + " numbers");
    Node node = bonnmotion_node(values, tuple, where);
    node.index = std::to_string(scenario.nodes.size());
    scenario.nodes.push_back(std::move(node));
  }
  return scenario;
}

// --- BonnMotion's parameter file

namespace {

struct Param {
  std::string key, value;
};

// ^\s*(\w+)\s*=\s*(\S+)\s*$
std::optional<Param> match_assignment(const std::string& line) {
  Scan scan(line);
  scan.spaces();
  const std::size_t from = scan.pos();
  if (!scan.skip(is_word)) return std::nullopt;
  const std::string key = line.substr(from, scan.pos() - from);
  scan.spaces();
  if (!scan.lit("=")) return std::nullopt;
  if (const auto value = last_token(scan)) return Param{key, *value};
  return std::nullopt;
}

// ^\s*set\s+val\((\w+)\)\s+(\S+)\s*$
std::optional<Param> match_set_val(const std::string& line) {
  Scan scan(line);
  scan.spaces();
  if (!scan.lit("set") || !scan.spaces() || !scan.lit("val(")) return std::nullopt;
  const std::size_t from = scan.pos();
  if (!scan.skip(is_word)) return std::nullopt;
  const std::string key = line.substr(from, scan.pos() - from);
  if (!scan.lit(")") || !scan.spaces()) return std::nullopt;
  if (const auto value = last_token(scan)) return Param{key, *value};
  return std::nullopt;
}

}  // namespace

Params parse_params(const std::string& name, const std::string& text) {
  std::map<std::string, std::pair<std::string, std::string>> params;  // key -> value, where (the last)
  std::size_t lineno = 0;
  for (const std::string& line : split_lines(text)) {
    ++lineno;
    if (auto p = match_assignment(line); p || (p = match_set_val(line))) params[p->key] = {p->value, where_of(name, lineno)};
  }
  Params out;
  const auto x = params.find("x"), y = params.find("y"), dim = params.find("dim");
  if (x != params.end() && y != params.end()) {
    const Number fx = parse_number(x->second.first, "x", x->second.second, 0.0);
    out.field = Field{fx, parse_number(y->second.first, "y", y->second.second, 0.0)};
  }
  if (dim != params.end()) {
    // Not Tcl's: any dim but 3 read triples, a word failed in expr.
    const Number d = parse_number(dim->second.first, "dim", dim->second.second);
    if (d.value != 2 && d.value != 3) fail(dim->second.second, "dim " + d.text + " is not 2 or 3");
    out.dim = static_cast<int>(d.value);
  }
  return out;
}

}  // namespace mint::ns2::replay
