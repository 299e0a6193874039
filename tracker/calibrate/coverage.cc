#include "tracker/calibrate/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace mint::tracker::calibrate {
namespace {

std::vector<cv::Point2f> to_cv(const Polygon& poly) {
  std::vector<cv::Point2f> out;
  out.reserve(poly.size());
  for (const auto& p : poly) out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  return out;
}

const cv::Scalar kPalette[] = {{230, 120, 40}, {60, 170, 60},  {40, 130, 230}, {180, 80, 180},
                               {30, 190, 200}, {140, 140, 30}, {90, 90, 220},  {200, 150, 100}};

}  // namespace

Footprint camera_footprint(const CameraCalibration& camera, int samples_per_edge) {
  const int n = std::max(samples_per_edge, 1);
  const double w = camera.image_size.width - 1.0, h = camera.image_size.height - 1.0;
  const cv::Point2d corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  Footprint fp;
  fp.camera_id = camera.camera_id;
  for (int e = 0; e < 4; ++e) {
    const cv::Point2d a = corners[e], b = corners[(e + 1) % 4];
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      fp.polygon_in.push_back(camera.to_arena(a + (b - a) * t));
    }
  }
  return fp;
}

CoverageReport check_coverage(const std::vector<CameraCalibration>& cameras, double arena_width_in,
                              double arena_height_in, const CoverageOptions& options) {
  if (!(arena_width_in > 0) || !(arena_height_in > 0)) throw CalibrationError("arena size must be positive");
  if (!(options.grid_in > 0)) throw CalibrationError("coverage grid step must be positive");
  CoverageReport report;
  report.arena_width_in = arena_width_in;
  report.arena_height_in = arena_height_in;
  std::vector<std::vector<cv::Point2f>> polys;
  for (const auto& cam : cameras) {
    report.footprints.push_back(camera_footprint(cam));
    polys.push_back(to_cv(report.footprints.back().polygon_in));
  }

  // Cell (col, row) samples the arena point at its centre; row 0 is y = 0.
  const int cols = std::max(1, static_cast<int>(std::ceil(arena_width_in / options.grid_in)));
  const int rows = std::max(1, static_cast<int>(std::ceil(arena_height_in / options.grid_in)));
  cv::Mat1b uncovered(rows, cols, uchar(0));
  long covered = 0, overlapped = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const cv::Point2f p(static_cast<float>(std::min((c + 0.5) * options.grid_in, arena_width_in)),
                          static_cast<float>(std::min((r + 0.5) * options.grid_in, arena_height_in)));
      int seen_by = 0;
      for (const auto& poly : polys) {
        const double d = cv::pointPolygonTest(poly, p, options.margin_in > 0);
        if (options.margin_in > 0 ? d >= options.margin_in : d >= 0) ++seen_by;
      }
      if (seen_by == 0)
        uncovered(r, c) = 255;
      else
        ++covered;
      if (seen_by >= 2) ++overlapped;
    }
  }
  const double cells = static_cast<double>(rows) * cols;
  report.covered_fraction = covered / cells;
  report.uncovered = uncovered;
  report.grid_in = options.grid_in;
  report.overlap_fraction = overlapped / cells;

  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(uncovered, labels, stats, centroids, 8, CV_32S);
  const double g = options.grid_in;
  for (int k = 1; k < n; ++k) {
    GapRegion gap;
    const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    gap.min_x_in = x * g;
    gap.min_y_in = y * g;
    gap.max_x_in = std::min((x + w) * g, arena_width_in);
    gap.max_y_in = std::min((y + h) * g, arena_height_in);
    gap.area_in2 = stats.at<int>(k, cv::CC_STAT_AREA) * g * g;
    cv::Mat1b mask = (labels == k);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    if (!contours.empty()) {
      const auto& largest = *std::max_element(contours.begin(), contours.end(),
                                              [](const auto& a, const auto& b) { return a.size() < b.size(); });
      for (const auto& pt : largest) gap.outline_in.push_back({(pt.x + 0.5) * g, (pt.y + 0.5) * g});
    }
    report.gaps.push_back(std::move(gap));
  }
  std::sort(report.gaps.begin(), report.gaps.end(),
            [](const GapRegion& a, const GapRegion& b) { return a.area_in2 > b.area_in2; });
  return report;
}

cv::Mat draw_coverage(const CoverageReport& report, double px_per_in) {
  const int margin = 30;
  const int w = static_cast<int>(std::ceil(report.arena_width_in * px_per_in)) + 2 * margin;
  const int h = static_cast<int>(std::ceil(report.arena_height_in * px_per_in)) + 2 * margin;
  cv::Mat3b canvas(h, w, cv::Vec3b(255, 255, 255));
  const auto to_px = [&](const Point2& p) {
    return cv::Point(static_cast<int>(std::lround(margin + p.x * px_per_in)),
                     static_cast<int>(std::lround(h - margin - p.y * px_per_in)));
  };
  // Arena floor and a 1 ft grid.
  cv::rectangle(canvas, to_px({0, 0}), to_px({report.arena_width_in, report.arena_height_in}), {235, 235, 235},
                cv::FILLED);
  for (double x = 0; x <= report.arena_width_in + 1e-9; x += 12)
    cv::line(canvas, to_px({x, 0}), to_px({x, report.arena_height_in}), {210, 210, 210}, 1);
  for (double y = 0; y <= report.arena_height_in + 1e-9; y += 12)
    cv::line(canvas, to_px({0, y}), to_px({report.arena_width_in, y}), {210, 210, 210}, 1);

  for (size_t i = 0; i < report.footprints.size(); ++i) {
    const auto& fp = report.footprints[i];
    std::vector<cv::Point> poly;
    for (const auto& p : fp.polygon_in) poly.push_back(to_px(p));
    cv::Mat3b layer = canvas.clone();
    const cv::Scalar colour = kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{poly}, colour, cv::LINE_AA);
    cv::addWeighted(layer, 0.25, canvas, 0.75, 0, canvas);
    cv::polylines(canvas, std::vector<std::vector<cv::Point>>{poly}, true, colour, 2, cv::LINE_AA);
    const cv::Moments m = cv::moments(poly);
    if (m.m00 != 0) {
      const cv::Point centre(static_cast<int>(m.m10 / m.m00), static_cast<int>(m.m01 / m.m00));
      cv::putText(canvas, fp.camera_id, centre - cv::Point(20, 0), cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2,
                  cv::LINE_AA);
    }
  }
  // Gaps: every uncovered sample cell tinted red, each region boxed and numbered.
  if (!report.uncovered.empty()) {
    cv::Mat3b layer = canvas.clone();
    for (int r = 0; r < report.uncovered.rows; ++r)
      for (int c = 0; c < report.uncovered.cols; ++c)
        if (report.uncovered(r, c))
          cv::rectangle(layer, to_px({c * report.grid_in, (r + 1) * report.grid_in}),
                        to_px({(c + 1) * report.grid_in, r * report.grid_in}), {0, 0, 255}, cv::FILLED);
    cv::addWeighted(layer, 0.45, canvas, 0.55, 0, canvas);
  }
  for (size_t i = 0; i < report.gaps.size(); ++i) {
    const auto& gap = report.gaps[i];
    const cv::Point a = to_px({gap.min_x_in, gap.max_y_in}), b = to_px({gap.max_x_in, gap.min_y_in});
    cv::rectangle(canvas, a, b, {0, 0, 200}, 1);
    cv::putText(canvas, "gap " + std::to_string(i + 1), a + cv::Point(2, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                {0, 0, 160}, 1, cv::LINE_AA);
  }
  cv::rectangle(canvas, to_px({0, 0}), to_px({report.arena_width_in, report.arena_height_in}), {0, 0, 0}, 2);
  char caption[160];
  std::snprintf(caption, sizeof caption, "covered %.1f%%, seams %.1f%%, %zu gap(s)", 100 * report.covered_fraction,
                100 * report.overlap_fraction, report.gaps.size());
  cv::putText(canvas, caption, {margin, margin - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  return canvas;
}

std::string describe_gaps(const CoverageReport& report) {
  std::ostringstream s;
  if (report.gaps.empty()) {
    s << "no coverage gaps: every sampled arena point is seen by at least one camera\n";
    return s.str();
  }
  char line[200];
  for (size_t i = 0; i < report.gaps.size(); ++i) {
    const auto& g = report.gaps[i];
    std::snprintf(line, sizeof line, "gap %zu: x %.1f-%.1f in, y %.1f-%.1f in, %.0f in^2\n", i + 1, g.min_x_in,
                  g.max_x_in, g.min_y_in, g.max_y_in, g.area_in2);
    s << line;
  }
  return s.str();
}

}  // namespace mint::tracker::calibrate
