#include "tracker/scene.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "tracker/robot_top.hpp"

namespace mint::tracker {

double Lighting::gain_at(double t_s) const {
  const double period = flicker_period_s > 1e-6 ? flicker_period_s : 1.0;
  return gain * (1.0 + flicker_amplitude * std::sin(2 * kPi * t_s / period));
}

Scene::Scene(double width_in, double height_in, std::vector<Polygon> obstacles, unsigned seed)
    : width_in_(width_in), height_in_(height_in), obstacles_(std::move(obstacles)) {
  if (!(width_in > 1 && height_in > 1 && width_in < 2000 && height_in < 2000))
    throw std::invalid_argument("scene: arena " + std::to_string(width_in) + " x " + std::to_string(height_in) +
                                " in is not plausible");
  const int w = static_cast<int>(std::ceil(width_in * kFloorPxPerIn));
  const int h = static_cast<int>(std::ceil(height_in * kFloorPxPerIn));
  cv::RNG rng(seed * 2654435761u + 17u);
  // Floor: a warm gray with low-frequency mottling, fine grain, 12-in tiles
  // with grout lines and a few scuffs: texture SIFT has to ignore.
  cv::Mat mottle(std::max(2, h / 64), std::max(2, w / 64), CV_32FC1);
  rng.fill(mottle, cv::RNG::NORMAL, 0.0, 14.0);
  cv::resize(mottle, mottle, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::Mat grain(h, w, CV_32FC1);
  rng.fill(grain, cv::RNG::NORMAL, 0.0, 6.0);
  cv::GaussianBlur(grain, grain, cv::Size(), 1.2);
  // Luminance to a warm tint in one pass: the matrix expressions this
  // replaces (sum, three scaled copies, merge, convert) wrote ~150 MB of
  // fresh float images and were most of a virtual testbed's start-up.
  floor_.create(h, w, CV_8UC3);
  for (int j = 0; j < h; ++j) {
    const float* m = mottle.ptr<float>(j);
    const float* g = grain.ptr<float>(j);
    auto* out = floor_.ptr<cv::Vec3b>(j);
    for (int i = 0; i < w; ++i) {
      const float lum = m[i] + g[i] + 150.0f;
      out[i] = cv::Vec3b(cv::saturate_cast<uchar>(lum * 0.86f), cv::saturate_cast<uchar>(lum * 0.95f),
                         cv::saturate_cast<uchar>(lum));
    }
  }
  const cv::Scalar grout(95, 100, 105);
  for (double x = 12; x < width_in; x += 12)
    cv::line(floor_, cv::Point(cvRound(x * kFloorPxPerIn), 0), cv::Point(cvRound(x * kFloorPxPerIn), h - 1), grout, 2,
             cv::LINE_AA);
  for (double y = 12; y < height_in; y += 12)
    cv::line(floor_, cv::Point(0, cvRound((height_in - y) * kFloorPxPerIn)),
             cv::Point(w - 1, cvRound((height_in - y) * kFloorPxPerIn)), grout, 2, cv::LINE_AA);
  for (int i = 0; i < 60; ++i) {
    const cv::Point a(rng.uniform(0, w), rng.uniform(0, h));
    const cv::Point b = a + cv::Point(rng.uniform(-60, 60), rng.uniform(-60, 60));
    const int g = rng.uniform(90, 130);
    cv::line(floor_, a, b, cv::Scalar(g, g, g + 5), rng.uniform(1, 4), cv::LINE_AA);
  }
  // Cameras sample the floor once per pixel (~9 px/in): keep it free of
  // detail finer than they can resolve.
  cv::GaussianBlur(floor_, floor_, cv::Size(), 0.8);
  auto to_px = [&](const Point2& p) {
    return cv::Point(cvRound(p.x * kFloorPxPerIn * 16), cvRound((height_in_ - p.y) * kFloorPxPerIn * 16));
  };
  for (const auto& poly : obstacles_) {
    if (poly.size() < 3) throw std::invalid_argument("scene: an obstacle polygon needs at least 3 vertices");
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(to_px(p));
    cv::fillPoly(floor_, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(70, 90, 120), cv::LINE_AA, 4);
    cv::polylines(floor_, std::vector<std::vector<cv::Point>>{pts}, true, cv::Scalar(30, 40, 55), 6, cv::LINE_AA, 4);
  }
}

void Scene::paint_floor(const std::vector<Occluder>& marks) {
  const double shift = 16;  // fillPoly's 4 fractional bits
  for (const auto& mark : marks) {
    if (mark.polygon_in.size() < 3) throw std::invalid_argument("scene: a floor mark needs at least 3 vertices");
    std::vector<cv::Point> pts;
    for (const auto& p : mark.polygon_in)
      // Pixel centres sit at +0.5: a mark's corner lands where the arena says (markers are measured to a px).
      pts.emplace_back(cvRound((p.x * kFloorPxPerIn - 0.5) * shift),
                       cvRound(((height_in_ - p.y) * kFloorPxPerIn - 0.5) * shift));
    cv::fillPoly(floor_, std::vector<std::vector<cv::Point>>{pts}, mark.bgr, cv::LINE_AA, 4);
  }
}

size_t Scene::add_robot(const std::string& id, const cv::Mat& tag_gray, double tag_edge_in, int palette_index,
                        const Pose2& pose) {
  for (const auto& r : robots_)
    if (r.id == id) throw std::invalid_argument("scene: robot '" + id + "' added twice");
  SceneRobot r;
  r.id = id;
  r.pose = pose;
  r.palette_index = palette_index;
  r.tag_edge_in = tag_edge_in;
  r.top_bgra = robot_top::render(tag_gray, tag_edge_in, palette_index, kRobotTexturePxPerIn);
  robots_.push_back(std::move(r));
  return robots_.size() - 1;
}

SceneRobot& Scene::find(const std::string& id) { return robots_[static_cast<size_t>(&robot(id) - robots_.data())]; }

const SceneRobot& Scene::robot(const std::string& id) const {
  for (const auto& r : robots_)
    if (r.id == id) return r;
  throw std::out_of_range("scene: no robot '" + id + "'");
}

void Scene::set_robot_state(const std::string& id, const Pose2& pose, Point2 velocity_in_s, double omega_rad_s) {
  SceneRobot& r = find(id);
  r.pose = pose;
  r.velocity_in_s = velocity_in_s;
  r.omega_rad_s = omega_rad_s;
}

void Scene::set_robot_present(const std::string& id, bool present) { find(id).present = present; }

}  // namespace mint::tracker
