// The spellings of what the agent reports: every kind, origin and reason
// reads back as itself (the remote agent's replies), the names are
// mint.jsonl's (users' scripts match them), and text no kind spells is an
// error naming it.
#include <cppunit/extensions/HelperMacros.h>

#include <stdexcept>
#include <string>

#include "mint/reports.hpp"

using namespace mint::agent;

class ReportsTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ReportsTest);
  CPPUNIT_TEST(event_kinds_read_back);
  CPPUNIT_TEST(pose_origins_read_back);
  CPPUNIT_TEST(reasons_keep_their_detail);
  CPPUNIT_TEST(unknown_text_is_named);
  CPPUNIT_TEST_SUITE_END();

  static std::string error_of(void (*f)()) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }

 public:
  void event_kinds_read_back() {
    int n = 0;
    for (int i = 0; i <= static_cast<int>(EventKind::Overrun); ++i, ++n) {
      const auto k = static_cast<EventKind>(i);
      CPPUNIT_ASSERT(parse_event_kind(event_kind_name(k)) == k);
    }
    CPPUNIT_ASSERT_EQUAL(18, n);
    CPPUNIT_ASSERT_EQUAL(std::string("pause"), std::string(event_kind_name(EventKind::Pause)));
    CPPUNIT_ASSERT_EQUAL(std::string("blocked"), std::string(event_kind_name(EventKind::Blocked)));
  }

  void pose_origins_read_back() {
    for (PoseOrigin o : {PoseOrigin::Sift, PoseOrigin::Model, PoseOrigin::GroundTruth, PoseOrigin::Start})
      CPPUNIT_ASSERT(parse_pose_origin(pose_origin_name(o)) == o);
    CPPUNIT_ASSERT_EQUAL(std::string("ground-truth"), std::string(pose_origin_name(PoseOrigin::GroundTruth)));
  }

  void reasons_keep_their_detail() {
    CPPUNIT_ASSERT_EQUAL(std::string("arrived"), reason_text({MoveEnd::Arrived, ""}));
    CPPUNIT_ASSERT_EQUAL(std::string("operator stop"), reason_text({MoveEnd::OperatorStop, ""}));
    CPPUNIT_ASSERT_EQUAL(std::string("bump: bumper left during a translation"),
                         reason_text({MoveEnd::Bump, "bumper left during a translation"}));
    // A detail with its own colons stays whole.
    const MoveReason failed{MoveEnd::RobotFailed, "driver failed: link lost: no reply (out of control)"};
    CPPUNIT_ASSERT(parse_reason(reason_text(failed)) == failed);
    for (int i = 0; i <= static_cast<int>(MoveEnd::KeptClear); ++i) {
      const MoveReason bare{static_cast<MoveEnd>(i), ""}, told{static_cast<MoveEnd>(i), "x: y"};
      CPPUNIT_ASSERT(parse_reason(reason_text(bare)) == bare);
      CPPUNIT_ASSERT(parse_reason(reason_text(told)) == told);
    }
    CPPUNIT_ASSERT(parse_reason("no progress: driven for 3.0 s").kind == MoveEnd::NoProgress);
    CPPUNIT_ASSERT(parse_reason("cannot re-plan: no path").detail == "no path");
  }

  void unknown_text_is_named() {
    const std::string kind = error_of([] { parse_event_kind("teleport"); });
    CPPUNIT_ASSERT_MESSAGE(kind,
                           kind.find("'teleport'") != std::string::npos && kind.find("pause") != std::string::npos);
    const std::string origin = error_of([] { parse_pose_origin("odometry"); });
    CPPUNIT_ASSERT_MESSAGE(origin, origin.find("'odometry'") != std::string::npos);
    const std::string reason = error_of([] { parse_reason("exploded: badly"); });
    CPPUNIT_ASSERT_MESSAGE(reason, reason.find("'exploded: badly'") != std::string::npos &&
                                       reason.find("no progress") != std::string::npos);
    // A kind's name without the ": " is not that kind with a detail.
    CPPUNIT_ASSERT(!error_of([] { parse_reason("bumpy road"); }).empty());
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ReportsTest);
