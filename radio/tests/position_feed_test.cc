// The rig's air reads robot positions from a mint.jsonl being written:
// complete lines only, the latest pose per robot, other records ignored.
#include <cppunit/extensions/HelperMacros.h>

#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "radio/channel_emulator.hpp"

using namespace mint::radio;

class PositionFeedTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(PositionFeedTest);
  CPPUNIT_TEST(follows_a_growing_log);
  CPPUNIT_TEST(range_model_delivery);
  CPPUNIT_TEST_SUITE_END();

 public:
  void follows_a_growing_log() {
    char path[] = "/tmp/mint-feed-XXXXXX";
    const int fd = mkstemp(path);
    CPPUNIT_ASSERT(fd >= 0);
    close(fd);
    PositionFeed feed(path);
    feed.poll();
    CPPUNIT_ASSERT(!feed.position("r0"));
    {
      std::ofstream out(path, std::ios::app);
      out << "{\"t\":0,\"type\":\"testbed\",\"robots\":[{\"id\":\"r2\",\"start\":[5,6,90]}]}\n";
      out << "{\"t\":0.05,\"type\":\"pose\",\"robot\":\"r0\",\"x_in\":10,\"y_in\":20}\n";
      out << "{\"t\":0.05,\"type\":\"pose\",\"robot\":\"r1\",\"x_in\":30";  // half a line
    }
    feed.poll();
    CPPUNIT_ASSERT(feed.position("r0"));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(20.0, feed.position("r0")->y, 1e-12);
    CPPUNIT_ASSERT(!feed.position("r1"));
    CPPUNIT_ASSERT(feed.position("r2"));  // never moved: where the header says it starts
    CPPUNIT_ASSERT_DOUBLES_EQUAL(6.0, feed.position("r2")->y, 1e-12);
    {
      std::ofstream out(path, std::ios::app);
      out << ",\"y_in\":40}\n{\"t\":0.1,\"type\":\"pose\",\"robot\":\"r0\",\"x_in\":11,\"y_in\":21}\nnot json\n";
    }
    feed.poll();
    CPPUNIT_ASSERT(feed.position("r1"));
    CPPUNIT_ASSERT_DOUBLES_EQUAL(40.0, feed.position("r1")->y, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(11.0, feed.position("r0")->x, 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.1, feed.last_pose_t(), 1e-12);
    std::remove(path);
  }

  void range_model_delivery() {
    RangeModel m;
    m.range_in = 40;
    m.loss_in_range = 0.1;
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.9, m.delivery_probability(39.9), 1e-12);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(0.0, m.delivery_probability(40.1), 1e-12);
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(PositionFeedTest);
