// mint-replay's movement-file parsers (ns2-mint/replay_parse.*): what a
// replayed scenario is made of, and the errors a bad file gets, as the Tcl
// parser gave them (and where it accepted what no user means, the fixes).
#include <cppunit/extensions/HelperMacros.h>

#include <string>

#include "ns2-mint/replay_parse.hpp"

using namespace mint::ns2::replay;

namespace {

// The message of the ParseError f throws ("" if none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

std::string setdest_error(const std::string& text) {
  return error_of([&] { parse_setdest("f.setdest", text); });
}

std::string bonnmotion_error(const std::string& text, int dim = 2) {
  return error_of([&] { parse_bonnmotion("f.movements", text, dim); });
}

std::string number_error(const std::string& text, double min = -1e300) {
  return error_of([&] { parse_number(text, "x", "f:1", min); });
}

const Node& node(const Scenario& s, const std::string& index) {
  for (const Node& n : s.nodes)
    if (n.index == index) return n;
  CPPUNIT_FAIL("no node " + index);
  return s.nodes.front();
}

}  // namespace

class ReplayParseTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ReplayParseTest);
  CPPUNIT_TEST(setdest_file_gives_initial_positions_and_legs_in_time_order);
  CPPUNIT_TEST(setdest_header_gives_the_field);
  CPPUNIT_TEST(setdest_errors_name_the_line);
  CPPUNIT_TEST(node_indices_are_kept_as_written);
  CPPUNIT_TEST(tcl_whitespace_and_digits);
  CPPUNIT_TEST(numbers_are_what_tcl_reads_as_finite_numbers);
  CPPUNIT_TEST(numbers_tcl_and_the_testbed_read_differently_are_fixed);
  CPPUNIT_TEST(bonnmotion_waypoints_become_legs_at_their_speed);
  CPPUNIT_TEST(bonnmotion_errors_name_the_line);
  CPPUNIT_TEST(params_give_the_field_and_dimensions);
  CPPUNIT_TEST_SUITE_END();

 public:
  void setdest_file_gives_initial_positions_and_legs_in_time_order() {
    const Scenario s = parse_setdest("a.setdest",
                                     "# comment\n"
                                     "$node_(0) set X_ 200.0\n"
                                     "$node_(0) set Y_ 160.0\n"
                                     "$node_(0) set Z_ 0.0\n"
                                     "$god_ set-dist 0 1 1\n"
                                     "$ns_ at 8.0 \"$node_(0) setdest 400.0 300.0 20.0\"\n"
                                     "$ns_ at 1.0 \"$node_(0) setdest 400.0 160.0 40.0\"\n"
                                     "$ns at 1.0 \"$node_(0) setdest 410 160 0\" \n"
                                     "\t$ns_ at 2 \"$node_(1) setdest 5 6 7 \"\r\n"
                                     "set opt(x) 5\n");
    CPPUNIT_ASSERT(!s.field);
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, s.nodes.size());
    const Node& n0 = s.nodes[0];
    CPPUNIT_ASSERT_EQUAL(std::string("0"), n0.index);
    CPPUNIT_ASSERT(n0.initial);
    CPPUNIT_ASSERT_EQUAL(std::string("200.0"), n0.initial->x.text);
    CPPUNIT_ASSERT_EQUAL(160.0, n0.initial->y.value);
    CPPUNIT_ASSERT_EQUAL(std::string("a.setdest:3"), n0.initial->where);
    CPPUNIT_ASSERT_EQUAL(std::size_t{3}, n0.legs.size());
    // Sorted by time, stable: the two legs at 1.0 keep the file's order.
    CPPUNIT_ASSERT_EQUAL(std::string("400.0"), n0.legs[0].x.text);
    CPPUNIT_ASSERT_EQUAL(std::string("a.setdest:7"), n0.legs[0].where);
    CPPUNIT_ASSERT_EQUAL(std::string("410"), n0.legs[1].x.text);
    CPPUNIT_ASSERT_EQUAL(0.0, n0.legs[1].v.value);
    CPPUNIT_ASSERT_EQUAL(std::string("8.0"), n0.legs[2].t.text);
    // A node with legs and no initial position; the closing quote after spaces.
    const Node& n1 = s.nodes[1];
    CPPUNIT_ASSERT(!n1.initial);
    CPPUNIT_ASSERT_EQUAL(std::string("7"), n1.legs.at(0).v.text);
  }

  void setdest_header_gives_the_field() {
    const Scenario s = parse_setdest("h", "# nodes: 2, pause: 2.00, max speed: 5.00, max x: 1150.00, max y: 950.00\n");
    CPPUNIT_ASSERT(s.field);
    CPPUNIT_ASSERT_EQUAL(std::string("1150.00"), s.field->x.text);
    CPPUNIT_ASSERT_EQUAL(950.0, s.field->y.value);
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: h:1: max y -9 is negative"),
                         error_of([] { parse_setdest("h", "#max x: 5, max y: -9\n"); }));
    // Not a header unless it is a comment.
    CPPUNIT_ASSERT(!parse_setdest("h", "x max x: 5, max y: 9\n").field);
  }

  void setdest_errors_name_the_line() {
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:2: cannot parse this movement line (setdest writes "
                                     "\"$node_(i) set X_ x\" and \"$ns_ at T \\\"$node_(i) setdest x y v\\\"\"): "
                                     "$ns_ at 2.0 \"$node_(0) setdest 300 160\""),
                         setdest_error("# x\n  $ns_ at 2.0 \"$node_(0) setdest 300 160\"  \n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: time -1.0 is negative"),
                         setdest_error("$ns_ at -1.0 \"$node_(0) setdest 300 160 5\"\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: time \"Inf\" is not a finite number"),
                         setdest_error("$ns_ at Inf \"$node_(0) setdest 300 160 5\"\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: X_ \"nan\" is not a finite number"),
                         setdest_error("$node_(0) set X_ nan\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: Z_ \"up\" is not a finite number"),
                         setdest_error("$node_(0) set Z_ up\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: speed -5 is negative"),
                         setdest_error("$ns_ at 1.0 \"$node_(0) setdest 300 160 -5\"\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:3: node 4 has only one of X_ and Y_"),
                         setdest_error("$node_(3) set X_ 1\n$node_(3) set Y_ 1\n$node_(4) set Y_ 1\n"));
    // The first bad number of a line is the one named.
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.setdest:1: x \"a\" is not a finite number"),
                         setdest_error("$ns_ at 1 \"$node_(0) setdest a b -1\""));
    // Words that name movement are errors anywhere; X_ only as a word of its own.
    CPPUNIT_ASSERT(setdest_error("set X_ 5").find("f.setdest:1: cannot parse") != std::string::npos);
    CPPUNIT_ASSERT(setdest_error("$ns  at 5").find("cannot parse") != std::string::npos);
    CPPUNIT_ASSERT_EQUAL(std::string(""), setdest_error("set MAX_ 5\nset X_1 5\nputs \"$nsat\"\n"));
  }

  void node_indices_are_kept_as_written() {
    const Scenario s = parse_setdest("n", "$node_(007) set X_ 1\n$node_(007) set Y_ 2\n$node_(7) set X_ 3\n"
                                          "$node_(7) set Y_ 4\n");
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, s.nodes.size());
    CPPUNIT_ASSERT_EQUAL(std::string("1"), node(s, "007").initial->x.text);
    CPPUNIT_ASSERT_EQUAL(std::string("3"), node(s, "7").initial->x.text);
  }

  void tcl_whitespace_and_digits() {
    // Tcl's \s includes U+00A0 and U+3000, its \d the Arabic-Indic digits;
    // string trim also trims NUL. Lines end at \n only (a \r is trimmed).
    const Scenario s = parse_setdest("u", std::string("$node_(\xd9\xa3)\xc2\xa0set X_\xe3\x80\x80 1\r\n"
                                                      "$node_(\xd9\xa3) set Y_ 2") + std::string(1, '\0') + "\n");
    CPPUNIT_ASSERT_EQUAL(std::string("\xd9\xa3"), s.nodes.at(0).index);
    CPPUNIT_ASSERT_EQUAL(2.0, s.nodes.at(0).initial->y.value);
    // A raw byte that starts no UTF-8 sequence is its Latin-1 character, as in Tcl.
    const Scenario b = parse_bonnmotion("b", "0\xa0" "1 2\n", 2);
    CPPUNIT_ASSERT_EQUAL(std::string("1"), b.nodes.at(0).initial->x.text);
    // U+00E9 is a word character: "éX_" names no X_.
    CPPUNIT_ASSERT_EQUAL(std::string(""), setdest_error("\xc3\xa9X_ 5\n"));
  }

  void numbers_are_what_tcl_reads_as_finite_numbers() {
    CPPUNIT_ASSERT_EQUAL(26.0, parse_number("0x1A", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(std::string("0x1A"), parse_number("0x1A", "x", "f:1").text);
    CPPUNIT_ASSERT_EQUAL(-26.0, parse_number("-0X1a", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(0.5, parse_number(".5", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(5.0, parse_number("5.", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(100.0, parse_number("1.e+2", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(7.5, parse_number("007.5", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(0.0, parse_number("1e-400", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(5.0, parse_number(" 5\t", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(std::string(""), number_error("-0", 0));
    for (const char* bad : {"", "-", ".", "1e", "1e+", "0x", "0x1.8p3", "1_0", "Inf", "-infinity", "NaN", "5\xc2\xa0",
                            "1,5", "0d10", "--1"})
      CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f:1: x \"") + bad + "\" is not a finite number",
                           number_error(bad));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f:1: x -0x1 is negative"), number_error("-0x1", 0));
  }

  void numbers_tcl_and_the_testbed_read_differently_are_fixed() {
    // Tcl read 010 as octal 8 (and 08 as no number); mint-move and ns read 10.
    CPPUNIT_ASSERT_EQUAL(std::string("10"), parse_number("010", "x", "f:1").text);
    CPPUNIT_ASSERT_EQUAL(10.0, parse_number("010", "x", "f:1").value);
    CPPUNIT_ASSERT_EQUAL(std::string("-8"), parse_number("-08", "x", "f:1").text);
    CPPUNIT_ASSERT_EQUAL(std::string("0"), parse_number("000", "x", "f:1").text);
    // Tcl took 1e400 as a finite number (infinite), 0b101 and 0o17 as binary and octal.
    const std::string huge_hex = "0x" + std::string(400, 'f');
    for (const std::string& bad : {std::string("1e400"), std::string("-1e400"), std::string("0b101"),
                                   std::string("0o17"), huge_hex})
      CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f:1: x \"") + bad + "\" is not a finite number", number_error(bad));
  }

  void bonnmotion_waypoints_become_legs_at_their_speed() {
    const Scenario s = parse_bonnmotion("w.movements",
                                        "# a comment\n"
                                        "0.0 100.0 100.0 10.0 400.0 500.0 10.0 400.0 500.0 20.0 400.0 500.0\n"
                                        "\n"
                                        "  0 1 1 0 5 5 4 5 8  \n",
                                        2);
    CPPUNIT_ASSERT(!s.field);
    CPPUNIT_ASSERT_EQUAL(std::size_t{2}, s.nodes.size());
    const Node& n0 = s.nodes[0];
    CPPUNIT_ASSERT_EQUAL(std::string("0"), n0.index);
    CPPUNIT_ASSERT_EQUAL(std::string("w.movements:2"), n0.initial->where);
    // One leg: a waypoint at the same time or place adds none.
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, n0.legs.size());
    CPPUNIT_ASSERT_EQUAL(std::string("0.0"), n0.legs[0].t.text);  // the leg starts at the previous waypoint's time
    CPPUNIT_ASSERT_EQUAL(std::string("400.0"), n0.legs[0].x.text);
    CPPUNIT_ASSERT_EQUAL(50.0, n0.legs[0].v.value);  // 500 m in 10 s
    CPPUNIT_ASSERT(n0.legs[0].v.text.empty());
    // Same time, new place: no leg, the next leg starts from there.
    const Node& n1 = s.nodes[1];
    CPPUNIT_ASSERT_EQUAL(std::string("1"), n1.index);
    CPPUNIT_ASSERT_EQUAL(std::size_t{1}, n1.legs.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.75, n1.legs[0].v.value, 1e-12);
    // A step of 5e-324 m in 1e300 s moves nothing.
    CPPUNIT_ASSERT(parse_bonnmotion("s", "0 0 0 1e300 5e-324 0\n", 2).nodes.at(0).legs.empty());
    // 3-D: quadruples, z ignored.
    const Scenario q = parse_bonnmotion("q", "0 1 1 up 2 1 3 0\n", 3);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(1.0, q.nodes.at(0).legs.at(0).v.value, 1e-12);
  }

  void bonnmotion_errors_name_the_line() {
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.movements:2: expected triples \"t x y\", got 5 numbers"),
                         bonnmotion_error("0 1 1\n0 100 100 1 200\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.movements:1: expected quadruples \"t x y z\", got 3 numbers"),
                         bonnmotion_error("0 1 1\n", 3));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.movements:1: time 1 goes back (after 5)"),
                         bonnmotion_error("5 100 100 1 200 200\n"));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.movements:1: y \"z\" is not a finite number"),
                         bonnmotion_error("0 1 z\n"));
    // Tcl scheduled these at an infinite speed.
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: f.movements:1: the leg to (1e308, 0) from time 0 to 1 is infinitely fast"),
                         bonnmotion_error("0 -1e308 0 1 1e308 0\n"));
    CPPUNIT_ASSERT(bonnmotion_error("0 0 0 1e-320 5 0\n").find("infinitely fast") != std::string::npos);
  }

  void params_give_the_field_and_dimensions() {
    const Params p = parse_params("p.params", "model=RandomWaypoint\n x = 1150.0 \ny=950.0\ndim=3\n");
    CPPUNIT_ASSERT(p.field);
    CPPUNIT_ASSERT_EQUAL(std::string("1150.0"), p.field->x.text);
    CPPUNIT_ASSERT_EQUAL(950.0, p.field->y.value);
    CPPUNIT_ASSERT_EQUAL(3, p.dim);
    const Params ns = parse_params("p.ns_params", "set val(x) 300\nset val(y)   200  \nset val(nn) 4\n");
    CPPUNIT_ASSERT_EQUAL(std::string("200"), ns.field->y.text);
    CPPUNIT_ASSERT_EQUAL(2, ns.dim);
    // Only x: no field; the last of a key counts.
    CPPUNIT_ASSERT(!parse_params("p", "x=5\nx=6\n").field);
    CPPUNIT_ASSERT_EQUAL(std::string("6"), parse_params("p", "x=5\ny=1\nx=6\n").field->x.text);
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: p:2: y -1 is negative"),
                         error_of([] { parse_params("p", "x=5\ny=-1\n"); }));
    // Not Tcl's: a dim other than 2 or 3 was read as 2, a word failed in expr without a line.
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: p:1: dim 4 is not 2 or 3"), error_of([] { parse_params("p", "dim=4"); }));
    CPPUNIT_ASSERT_EQUAL(std::string("mint-replay: p:1: dim \"two\" is not a finite number"),
                         error_of([] { parse_params("p", "dim=two"); }));
    // Lines that are no parameter are skipped.
    CPPUNIT_ASSERT(!parse_params("p", "x = 1 2\ny=3\nset val(x)\n").field);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ReplayParseTest);
