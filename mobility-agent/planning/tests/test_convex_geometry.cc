// Inflation, decomposition and the tolerant tests the visibility graph relies on.
#include <cppunit/extensions/HelperMacros.h>

#include <cmath>
#include <stdexcept>

#include "mobility-agent/planning/convex_geometry.hpp"

using namespace mint;
using namespace mint::agent::planning;

namespace {

double area_sum(const std::vector<Polygon>& polys) {
  double a = 0.0;
  for (const Polygon& p : polys) a += std::abs(signed_area(p));
  return a;
}

bool inside_any(const std::vector<ConvexRegion>& regions, const Point2& p) {
  for (const ConvexRegion& r : regions) {
    if (strictly_inside(r, p)) return true;
  }
  return false;
}

}  // namespace

class ConvexGeometryTest : public CppUnit::TestFixture {
  CPPUNIT_TEST_SUITE(ConvexGeometryTest);
  CPPUNIT_TEST(disc_polygon_contains_disc);
  CPPUNIT_TEST(inflated_square_contains_minkowski_sum);
  CPPUNIT_TEST(non_convex_polygon_is_triangulated_and_covered);
  CPPUNIT_TEST(self_intersecting_polygon_is_rejected);
  CPPUNIT_TEST(segment_may_graze_but_not_cross);
  CPPUNIT_TEST_SUITE_END();

 public:
  void disc_polygon_contains_disc() {
    const Polygon p = disc_polygon({10, 20}, 5.0, 16);
    CPPUNIT_ASSERT_EQUAL(size_t{16}, p.size());
    CPPUNIT_ASSERT(signed_area(p) > 0.0);  // counter-clockwise
    const ConvexRegion r = make_region(p, "disc");
    for (int k = 0; k < 360; ++k) {
      const double a = k * kPi / 180.0;
      CPPUNIT_ASSERT(strictly_inside(r, {10 + 4.999 * std::cos(a), 20 + 4.999 * std::sin(a)}));
    }
    // ... and not much more: the vertices are at r / cos(pi/16).
    for (const Point2& v : p) CPPUNIT_ASSERT_DOUBLES_EQUAL(5.0 / std::cos(kPi / 16), distance(v, {10, 20}), 1e-9);
  }

  void inflated_square_contains_minkowski_sum() {
    const Polygon square{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
    const auto regions = inflate_polygon(square, 3.0, 16, "sq");
    CPPUNIT_ASSERT_EQUAL(size_t{1}, regions.size());
    // Every point within 3 in of the square (e.g. around the corner) is covered.
    for (int k = 0; k < 360; k += 5) {
      const double a = k * kPi / 180.0;
      CPPUNIT_ASSERT(inside_any(regions, {10 + 2.99 * std::cos(a), 10 + 2.99 * std::sin(a)}));
      CPPUNIT_ASSERT(inside_any(regions, {0 + 2.99 * std::cos(a), 0 + 2.99 * std::sin(a)}));
    }
    CPPUNIT_ASSERT(inside_any(regions, {-2.99, 5}));
    CPPUNIT_ASSERT(!inside_any(regions, {-3.01, 5}));  // flat sides are exact
    CPPUNIT_ASSERT(!inside_any(regions, {13.5, 13.5}));
  }

  void non_convex_polygon_is_triangulated_and_covered() {
    // U shape opening upwards.
    const Polygon u{{0, 0}, {30, 0}, {30, 30}, {20, 30}, {20, 10}, {10, 10}, {10, 30}, {0, 30}};
    CPPUNIT_ASSERT(!is_convex(u));
    const auto tris = triangulate(u);
    CPPUNIT_ASSERT_DOUBLES_EQUAL(std::abs(signed_area(u)), area_sum(tris), 1e-9);
    const auto regions = inflate_polygon(u, 2.0, 16, "U");
    CPPUNIT_ASSERT(regions.size() >= 2);
    CPPUNIT_ASSERT(inside_any(regions, {15, 11.9}));  // within 2 in of the notch floor
    CPPUNIT_ASSERT(!inside_any(regions, {15, 20}));   // the middle of the notch stays free
    CPPUNIT_ASSERT(inside_any(regions, {21.9, 20}));  // close to the right arm's inner side
  }

  void self_intersecting_polygon_is_rejected() {
    const Polygon bowtie{{0, 0}, {10, 10}, {10, 0}, {0, 10}};
    CPPUNIT_ASSERT_THROW(inflate_polygon(bowtie, 1.0, 16, "x"), std::invalid_argument);
    const Polygon line{{0, 0}, {5, 0}, {10, 0}};
    CPPUNIT_ASSERT_THROW(inflate_polygon(line, 1.0, 16, "x"), std::invalid_argument);
  }

  void segment_may_graze_but_not_cross() {
    const ConvexRegion sq = make_region({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, "sq");
    CPPUNIT_ASSERT(segment_crosses_interior(sq, {-5, 5}, {15, 5}));
    CPPUNIT_ASSERT(!segment_crosses_interior(sq, {-5, 10}, {15, 10}));   // along the top edge
    CPPUNIT_ASSERT(segment_crosses_interior(sq, {-5, 15}, {15, -5}));    // diagonal through it
    CPPUNIT_ASSERT(!segment_crosses_interior(sq, {-10, 10}, {10, 30}));  // passes beside it
    CPPUNIT_ASSERT(!segment_crosses_interior(sq, {0, 20}, {20, 0}));     // touches corner (10, 10)
    CPPUNIT_ASSERT(!segment_crosses_interior(sq, {10, 0}, {20, 0}));     // starts on a vertex, goes away
    CPPUNIT_ASSERT(segment_crosses_interior(sq, {10, 10}, {0, 0}));      // vertex to vertex across the inside
  }
};

CPPUNIT_TEST_SUITE_REGISTRATION(ConvexGeometryTest);
