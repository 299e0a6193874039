#pragma once
// Drawing the arena from a run's mint.jsonl header, shared by mint-plot
// (trajectories.png) and mint-render (the run's video): the canvas and its
// arena-inch -> pixel mapping, the robots' palette, dashed and dotted lines,
// and the static scene (1 ft grid, border, obstacles, camera footprints).
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mint::ns2::drawing {

constexpr double kPxPerIn = 6.0;
constexpr int kMargin = 60;

inline const cv::Scalar& palette(size_t i) {
  static const cv::Scalar colours[] = {{200, 80, 20}, {30, 30, 220}, {40, 160, 40}, {180, 40, 180},
                                       {0, 140, 220}, {140, 140, 0}, {90, 60, 160}, {60, 120, 200}};
  return colours[i % (sizeof(colours) / sizeof(colours[0]))];
}

class Canvas {
 public:
  Canvas(double width_in, double height_in)
      : height_in_(height_in),
        image_(static_cast<int>(height_in * kPxPerIn) + 2 * kMargin,
               static_cast<int>(width_in * kPxPerIn) + 2 * kMargin, CV_8UC3, cv::Scalar(255, 255, 255)) {}
  // Arena y points up; image rows go down.
  cv::Point px(const cv::Point2d& in) const {
    return {static_cast<int>(std::lround(kMargin + in.x * kPxPerIn)),
            static_cast<int>(std::lround(kMargin + (height_in_ - in.y) * kPxPerIn))};
  }
  cv::Mat& image() { return image_; }

 private:
  double height_in_;
  cv::Mat image_;
};

inline void dashed_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& color) {
  const double len = cv::norm(b - a);
  const int dashes = std::max(1, static_cast<int>(len / 8));
  for (int i = 0; i < dashes; i += 2) {
    const cv::Point p = a + (b - a) * (static_cast<double>(i) / dashes);
    const cv::Point q = a + (b - a) * (static_cast<double>(std::min(i + 1, dashes)) / dashes);
    cv::line(img, p, q, color, 1, cv::LINE_AA);
  }
}

inline void dotted_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& color) {
  const double len = cv::norm(b - a);
  const int dots = std::max(1, static_cast<int>(len / 5));
  for (int i = 0; i <= dots; ++i) cv::circle(img, a + (b - a) * (static_cast<double>(i) / dots), 1, color, cv::FILLED);
}

// Simulation metres -> arena inches by the header's scale.
inline cv::Point2d to_arena(const nlohmann::json& header, double x_m, double y_m) {
  // at(), not []: the header is const, and [] of a missing key on a const
  // json is undefined; at() throws nlohmann::json::exception, which the
  // tools report naming the log.
  const double s = header.at("scale").at("sim_m_per_arena_in").get<double>();
  const auto& o = header.at("scale").at("origin_sim_m");
  return {(x_m - o.at(0).get<double>()) / s, (y_m - o.at(1).get<double>()) / s};
}

// Grid every foot, the arena's border, obstacles and camera footprints.
inline void draw_arena(Canvas& canvas, const nlohmann::json& header) {
  cv::Mat& img = canvas.image();
  const double w = header.at("arena").at("width_in"), h = header.at("arena").at("height_in");
  for (double x = 0; x <= w + 1e-9; x += 12) cv::line(img, canvas.px({x, 0}), canvas.px({x, h}), {235, 235, 235}, 1);
  for (double y = 0; y <= h + 1e-9; y += 12) cv::line(img, canvas.px({0, y}), canvas.px({w, y}), {235, 235, 235}, 1);
  cv::rectangle(img, canvas.px({0, h}), canvas.px({w, 0}), {0, 0, 0}, 2);
  for (const auto& poly : header.at("obstacles")) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(canvas.px({p.at(0).get<double>(), p.at(1).get<double>()}));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, {170, 170, 170}, cv::LINE_AA);
  }
  for (const auto& camera : header.at("cameras")) {
    if (!camera.contains("footprint_in")) continue;
    std::vector<cv::Point> pts;
    for (const auto& p : camera.at("footprint_in")) pts.push_back(canvas.px({p.at(0).get<double>(), p.at(1).get<double>()}));
    if (pts.empty()) continue;
    cv::polylines(img, pts, true, {150, 150, 150}, 1, cv::LINE_AA);
    cv::putText(img, camera.value("id", ""), pts[0] + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4, {130, 130, 130},
                1, cv::LINE_AA);
  }
}

}  // namespace mint::ns2::drawing
