// Reading a run's files as they grow (only whole lines, offsets that resume
// exactly), the trace summary the page draws links and packets from, and
// NAM's initial node positions.
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "view/run_files.hpp"

using mint::view::read_lines;

namespace {

std::string temp_path(const char* name) { return "/tmp/mint-view-test-" + std::to_string(getpid()) + "-" + name; }

}  // namespace

class RunFilesTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(RunFilesTest);
  CPPUNIT_TEST(growing_file_yields_whole_lines_only);
  CPPUNIT_TEST(chunks_resume_where_they_ended);
  CPPUNIT_TEST(missing_file_reads_empty_and_rewritten_file_is_an_error);
  CPPUNIT_TEST(trace_hops_from_receive_lines);
  CPPUNIT_TEST(malformed_trace_lines_are_counted);
  CPPUNIT_TEST(nam_initial_positions);
  CPPUNIT_TEST_SUITE_END();

 public:
  void growing_file_yields_whole_lines_only() {
    const std::string path = temp_path("grow");
    std::ofstream out(path);
    out << "{\"t\":0}\n{\"t\":1";
    out.flush();
    auto chunk = read_lines(path, 0, 1 << 20);
    CPPUNIT_ASSERT_EQUAL(std::string("{\"t\":0}\n"), chunk.text);
    CPPUNIT_ASSERT_EQUAL(std::uint64_t(8), chunk.next_offset);
    CPPUNIT_ASSERT(read_lines(path, chunk.next_offset, 1 << 20).text.empty());  // half a line: not yet
    out << "}\n";
    out.flush();
    chunk = read_lines(path, chunk.next_offset, 1 << 20);
    CPPUNIT_ASSERT_EQUAL(std::string("{\"t\":1}\n"), chunk.text);
    std::remove(path.c_str());
  }

  void chunks_resume_where_they_ended() {
    const std::string path = temp_path("chunks");
    std::ofstream(path) << "aaaa\nbbbb\ncccc\n";
    auto first = read_lines(path, 0, 7);  // room for one line and a bit
    CPPUNIT_ASSERT_EQUAL(std::string("aaaa\n"), first.text);
    auto rest = read_lines(path, first.next_offset, 1 << 20);
    CPPUNIT_ASSERT_EQUAL(std::string("bbbb\ncccc\n"), rest.text);
    auto tiny = read_lines(path, 0, 1);  // always at least one line
    CPPUNIT_ASSERT_EQUAL(std::string("aaaa\n"), tiny.text);
    std::remove(path.c_str());
  }

  void missing_file_reads_empty_and_rewritten_file_is_an_error() {
    const auto chunk = read_lines(temp_path("none"), 0, 100);
    CPPUNIT_ASSERT(chunk.text.empty());
    CPPUNIT_ASSERT_EQUAL(std::uint64_t(0), chunk.next_offset);
    const std::string path = temp_path("short");
    std::ofstream(path) << "x\n";
    CPPUNIT_ASSERT_THROW(read_lines(path, 100, 100), std::runtime_error);
    std::remove(path.c_str());
  }

  void trace_hops_from_receive_lines() {
    const std::string trace =
        "M 0.00000 0 (88.00, 112.00, 0.00), (88.00, 112.00), 0.00\n"
        "s 2.000000000 _0_ AGT  --- 7 cbr 512 [0 0 0 0] ------- [0:0 2:0 32 0] [0] 0 0\n"
        "s 2.000000000 _0_ RTR  --- 7 cbr 532 [0 0 0 0] ------- [0:0 2:0 30 1] [0] 0 0\n"
        "r 2.002500000 _1_ RTR  --- 7 cbr 532 [13a 1 0 800] ------- [0:0 2:0 30 1] [0] 1 0\n"
        "f 2.002500000 _1_ RTR  --- 7 cbr 532 [13a 1 0 800] ------- [0:0 2:0 29 2] [0] 1 0\n"
        "r 2.004000000 _2_ RTR  --- 7 cbr 532 [13a 2 1 800] ------- [0:0 2:0 29 2] [0] 2 0\n"
        "r 2.004000000 _2_ AGT  --- 7 cbr 532 [13a 2 1 800] ------- [0:0 2:0 29 2] [0] 2 0\n"
        "r 3.000000000 _1_ RTR  --- 9 AODV 48 [0 ffffffff 2 800] ------- [2:255 -1:255 30 0] [0x2 1 1] (REQUEST)\n";
    const auto s = mint::view::summarise_trace(trace, 1);
    CPPUNIT_ASSERT_EQUAL(size_t(4), s["rx"].size());  // receptions with the previous hop
    CPPUNIT_ASSERT_EQUAL(0, s["rx"][0][1].get<int>());
    CPPUNIT_ASSERT_EQUAL(1, s["rx"][0][2].get<int>());
    CPPUNIT_ASSERT_EQUAL(7, s["rx"][0][3].get<int>());
    CPPUNIT_ASSERT_EQUAL(1, s["rx"][1][1].get<int>());
    CPPUNIT_ASSERT_EQUAL(2, s["rx"][1][2].get<int>());
    CPPUNIT_ASSERT_EQUAL(2, s["rx"][2][2].get<int>());  // the destination's AGT reception
    CPPUNIT_ASSERT_EQUAL(2, s["rx"][3][1].get<int>());  // broadcast from node 2 (hex MAC)
    CPPUNIT_ASSERT_EQUAL(size_t(2), s["tx"].size());    // RTR send and forward
    CPPUNIT_ASSERT_DOUBLES_EQUAL(2.0, s["tx"][0][0].get<double>(), 1e-12);
    CPPUNIT_ASSERT_EQUAL(1, s["tx"][1][1].get<int>());
    CPPUNIT_ASSERT_EQUAL(0, s["bad"].get<int>());
  }

  void malformed_trace_lines_are_counted() {
    const std::string trace =
        "r 2.0 _1_ RTR --- 7 cbr 532 [13a 1 zz 800] ------- [0:0 2:0 30 1] [0] 1 0\n"
        "r x _1_ RTR --- 7 cbr 532 [13a 1 0 800] ------- [0:0 2:0 30 1] [0] 1 0\n"
        "r 2.0 _1_ RTR --- 7\n"
        "r 2.5 _1_ RTR  --- 8 cbr 532 [13a 1 0 800] ------- [0:0 2:0 30 1] [0] 1 0\n";
    const auto s = mint::view::summarise_trace(trace, 10);
    CPPUNIT_ASSERT_EQUAL(3, s["bad"].get<int>());
    CPPUNIT_ASSERT_EQUAL(10, s["first_bad_line"].get<int>());
    CPPUNIT_ASSERT_EQUAL(size_t(1), s["rx"].size());
  }

  void nam_initial_positions() {
    const std::string nam =
        "V -t * -v 1.0a5 -a 0\n"
        "W -t * -x 1152 -y 960\n"
        "n -t * -s 0 -x 88 -y 112 -Z 0 -z 40 -v circle -c black\n"
        "n -t * -s 2 -x 576.5 -y 464 -Z 0 -z 40 -v circle -c black\n"
        "n -t 5 -s 1 -x 1 -y 1\n";
    const auto nodes = mint::view::nam_initial_positions(nam);
    CPPUNIT_ASSERT_EQUAL(size_t(2), nodes.size());
    CPPUNIT_ASSERT_DOUBLES_EQUAL(576.5, nodes["2"][0].get<double>(), 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(112.0, nodes["0"][1].get<double>(), 1e-12);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(RunFilesTest);
