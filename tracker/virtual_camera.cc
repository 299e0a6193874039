#include "tracker/virtual_camera.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/robot_top.hpp"

namespace mint::tracker {

namespace {

constexpr int kJpegBlock = 16;  // MJPEG MCU with 4:2:0 chroma

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// 4096 standard normal quantiles: a hash picks one per pixel and channel,
// so the noise depends only on (seed, time, pixel), cheaply.
struct NormalTable {
  float v[4096];
  NormalTable() {
    for (int i = 0; i < 4096; ++i) {
      // Inverse CDF by bisection on erfc: exact enough, computed once.
      const double p = (i + 0.5) / 4096.0;
      double lo = -6, hi = 6;
      for (int k = 0; k < 60; ++k) {
        const double mid = (lo + hi) / 2;
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      v[i] = static_cast<float>((lo + hi) / 2);
    }
  }
};
const NormalTable& normal_table() {
  static const NormalTable table;  // immutable after construction
  return table;
}

void validate(const RenderOptions& o, const std::string& id) {
  if (o.supersample < 1 || o.supersample > 8 || !(o.noise_sigma >= 0 && o.noise_sigma < 100) ||
      !(o.blur_sigma >= 0 && o.blur_sigma < 20) || !(o.exposure_s >= 0 && o.exposure_s < 1) || o.jpeg_quality < 0 ||
      o.jpeg_quality > 100 || !(o.vignetting >= 0 && o.vignetting < 1))
    throw std::invalid_argument("virtual camera '" + id +
                                "': render options out of range (supersample 1..8, noise < 100, blur < 20 px, "
                                "exposure < 1 s, JPEG quality 0..100, vignetting 0..1)");
}

}  // namespace

RenderOptions clean_render_options() {
  RenderOptions o;
  o.noise_sigma = 0;
  o.blur_sigma = 0;
  o.exposure_s = 0;
  o.jpeg_quality = 0;
  o.vignetting = 0;
  o.lighting = false;
  return o;
}

VirtualCamera::VirtualCamera(VirtualCameraConfig config, const Scene& scene, uint64_t seed)
    : config_(std::move(config)),
      scene_(scene),
      seed_(seed),
      model_(config_.id, config_.size, config_.image_to_arena, config_.lens) {
  validate(config_.render, config_.id);
  if (config_.lens) {
    const int w = config_.size.width + 2, h = config_.size.height + 2;
    std::vector<cv::Point2d> grid;
    grid.reserve(static_cast<size_t>(w) * h);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) grid.emplace_back(i - 1, j - 1);
    const std::vector<cv::Point2d> ideal = undistort_image_points(grid, *config_.lens);
    ideal_map_ = cv::Mat(ideal, true).reshape(2, h);
  }
}

void VirtualCamera::set_options(const RenderOptions& options) {
  validate(options, config_.id);
  config_.render = options;
}

cv::Mat VirtualCamera::arena_grid(const cv::Rect& region, int ss) const {
  cv::Mat out(region.height * ss, region.width * ss, CV_32FC2);
  const cv::Matx33d& h = config_.image_to_arena;
  const double inv = 1.0 / ss;
  for (int j = 0; j < out.rows; ++j) {
    auto* row = out.ptr<cv::Vec2f>(j);
    const double v = region.y - 0.5 + (j + 0.5) * inv;
    for (int i = 0; i < out.cols; ++i) {
      double x = region.x - 0.5 + (i + 0.5) * inv, y = v;
      if (!ideal_map_.empty()) {
        // Bilinear lookup of the undistortion (smooth at pixel scale).
        const double gx = std::min(std::max(x + 1.0, 0.0), ideal_map_.cols - 1.001);
        const double gy = std::min(std::max(y + 1.0, 0.0), ideal_map_.rows - 1.001);
        const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
        const double fx = gx - ix, fy = gy - iy;
        const auto* r0 = ideal_map_.ptr<cv::Vec2d>(iy);
        const auto* r1 = ideal_map_.ptr<cv::Vec2d>(iy + 1);
        const cv::Vec2d p =
            (1 - fy) * ((1 - fx) * r0[ix] + fx * r0[ix + 1]) + fy * ((1 - fx) * r1[ix] + fx * r1[ix + 1]);
        x = p[0], y = p[1];
      }
      const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
      row[i] = cv::Vec2f(static_cast<float>((h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w),
                         static_cast<float>((h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w));
    }
  }
  return out;
}

cv::Mat VirtualCamera::render_region(double t_s, const cv::Rect& region) const {
  const RenderOptions& o = config_.render;
  const int ss = o.supersample;
  const cv::Mat arena = arena_grid(region, 1);

  // Floor (obstacles painted in) at one sample per pixel: its texture is
  // smooth at camera scale; edges that need anti-aliasing are the robots'.
  const double fppi = Scene::kFloorPxPerIn;
  const cv::Matx23d to_floor(fppi, 0, -0.5, 0, -fppi, scene_.height_in() * fppi - 0.5);
  cv::Mat floor_map;
  cv::transform(arena, floor_map, to_floor);
  cv::Mat floor8, out;
  cv::remap(scene_.floor_bgr(), floor8, floor_map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(35, 35, 38));
  floor8.convertTo(out, CV_32FC3);

  // Robots: supersampled over their bounding box, averaged over sub-exposures
  // along their motion, then box-filtered down and composited.
  const double tppi = Scene::kRobotTexturePxPerIn;
  for (const auto& robot : scene_.robots()) {
    if (!robot.present || robot.top_bgra.empty()) continue;
    const double speed = std::hypot(robot.velocity_in_s.x, robot.velocity_in_s.y);
    const double travel_in = o.exposure_s * (speed + std::abs(robot.omega_rad_s) * robot_top::kDiscRadiusIn);
    const cv::Rect box =
        model_.roi_for_disc({robot.pose.x, robot.pose.y}, robot_top::kDiscRadiusIn + travel_in + 0.3) & region;
    if (box.empty()) continue;
    const cv::Mat arena_ss = arena_grid(box, ss);
    const double local_ppi = std::max(1.0, model_.px_per_in_at({robot.pose.x, robot.pose.y}));
    const int steps = std::clamp(static_cast<int>(std::ceil(travel_in * local_ppi * ss)), 1, 12);
    cv::Mat acc(arena_ss.size(), CV_32FC4, cv::Scalar::all(0));  // premultiplied colour + coverage
    const double c = (robot.top_bgra.cols - 1) / 2.0;
    for (int k = 0; k < steps; ++k) {
      const double dt = o.exposure_s * ((k + 0.5) / steps - 0.5);
      const double th = robot.pose.theta + robot.omega_rad_s * dt;
      const double px = robot.pose.x + robot.velocity_in_s.x * dt, py = robot.pose.y + robot.velocity_in_s.y * dt;
      const double ct = std::cos(th), st = std::sin(th);
      // arena -> robot frame -> texture pixel
      const cv::Matx23d m(tppi * ct, tppi * st, c - tppi * (ct * px + st * py), tppi * st, -tppi * ct,
                          c - tppi * (st * px - ct * py));
      cv::Mat tex_map, sample;
      cv::transform(arena_ss, tex_map, m);
      cv::remap(robot.top_bgra, sample, tex_map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                cv::Scalar(0, 0, 0, 0));
      for (int j = 0; j < sample.rows; ++j) {
        const auto* sp = sample.ptr<cv::Vec4b>(j);
        auto* ap = acc.ptr<cv::Vec4f>(j);
        for (int i = 0; i < sample.cols; ++i) {
          if (!sp[i][3]) continue;
          const float al = sp[i][3] * (1.0f / 255.0f);
          ap[i] += cv::Vec4f(sp[i][0] * al, sp[i][1] * al, sp[i][2] * al, al);
        }
      }
    }
    cv::Mat small;
    if (ss > 1)
      cv::resize(acc, small, box.size(), 0, 0, cv::INTER_AREA);  // exact box average of ss x ss samples
    else
      small = acc;
    const float inv_steps = 1.0f / steps;
    cv::Mat dst = out(box - region.tl());
    for (int j = 0; j < dst.rows; ++j) {
      const auto* ap = small.ptr<cv::Vec4f>(j);
      auto* p = dst.ptr<cv::Vec3f>(j);
      for (int i = 0; i < dst.cols; ++i) {
        const float al = ap[i][3] * inv_steps;
        if (al <= 0) continue;
        p[i] = p[i] * (1.0f - al) + cv::Vec3f(ap[i][0], ap[i][1], ap[i][2]) * inv_steps;
      }
    }
  }

  // Occluders, projected through the same camera, anti-aliased coverage.
  for (const auto& occ : scene_.occluders) {
    std::vector<cv::Point> pts;
    for (const auto& v : occ.polygon_in) {
      const auto q = model_.arena_to_image(v);
      if (!q) continue;
      pts.emplace_back(cvRound((q->x - region.x) * 16), cvRound((q->y - region.y) * 16));
    }
    if (pts.size() < 3) continue;
    cv::Mat cover(region.size(), CV_8UC1, cv::Scalar(0));
    cv::fillPoly(cover, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_AA, 4);
    const cv::Vec3f colour(static_cast<float>(occ.bgr[0]), static_cast<float>(occ.bgr[1]),
                           static_cast<float>(occ.bgr[2]));
    for (int j = 0; j < out.rows; ++j) {
      const auto* cp = cover.ptr<uchar>(j);
      auto* p = out.ptr<cv::Vec3f>(j);
      for (int i = 0; i < out.cols; ++i)
        if (cp[i]) {
          const float al = cp[i] * (1.0f / 255.0f);
          p[i] = p[i] * (1.0f - al) + colour * al;
        }
    }
  }

  // Lighting: vignetting of the lens, the scene's pool of light and its gain over time.
  if (o.lighting || o.vignetting > 0) {
    const cv::Mat& arena1 = arena;
    const Lighting& l = scene_.lighting;
    const double g0 = o.lighting ? l.gain_at(t_s) : 1.0;
    const double cx = (config_.size.width - 1) / 2.0, cy = (config_.size.height - 1) / 2.0, r2max = cx * cx + cy * cy;
    const double s2 = 2.0 * l.spot_radius_in * l.spot_radius_in;
    for (int j = 0; j < out.rows; ++j) {
      auto* p = out.ptr<cv::Vec3f>(j);
      const double v = region.y + j;
      for (int i = 0; i < out.cols; ++i) {
        const double u = region.x + i;
        double g = g0 * (1.0 - o.vignetting * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max);
        if (o.lighting) {
          const auto a = arena1.at<cv::Vec2f>(j, i);
          const double dx = a[0] - l.spot_in.x, dy = a[1] - l.spot_in.y;
          g *= 1.0 + l.spot_gain * std::exp(-(dx * dx + dy * dy) / s2);
        }
        p[i] *= static_cast<float>(g);
      }
    }
  }
  if (o.blur_sigma > 0) cv::GaussianBlur(out, out, cv::Size(), o.blur_sigma, o.blur_sigma, cv::BORDER_REFLECT_101);
  if (o.noise_sigma > 0) {
    const uint64_t frame_key = splitmix64(seed_ ^ splitmix64(static_cast<uint64_t>(std::llround(t_s * 1e6))));
    const float* table = normal_table().v;
    const float sigma = static_cast<float>(o.noise_sigma);
    for (int j = 0; j < out.rows; ++j) {
      auto* p = out.ptr<cv::Vec3f>(j);
      for (int i = 0; i < out.cols; ++i) {
        const uint64_t h = splitmix64(
            frame_key ^ (static_cast<uint64_t>(region.y + j) * 65536u + static_cast<uint64_t>(region.x + i)));
        p[i][0] += sigma * table[h & 4095];
        p[i][1] += sigma * table[(h >> 12) & 4095];
        p[i][2] += sigma * table[(h >> 24) & 4095];
      }
    }
  }
  cv::Mat out8;
  out.convertTo(out8, CV_8UC3);
  if (o.jpeg_quality > 0) {
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", out8, jpeg, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    out8 = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  }
  return out8;
}

Frame VirtualCamera::capture(double t_s, const std::vector<cv::Rect>& rois) {
  if (!connected_) throw FrameSourceError("camera '" + config_.id + "': not connected (virtual camera unplugged)");
  if (!std::isfinite(t_s)) throw FrameSourceError("camera '" + config_.id + "': capture time is not finite");
  const cv::Rect all(0, 0, config_.size.width, config_.size.height);
  const RenderOptions& o = config_.render;
  const int margin = static_cast<int>(std::ceil(3.0 * o.blur_sigma)) + 2;
  Frame f;
  f.camera_id = config_.id;
  f.index = index_++;
  f.time_s = t_s;
  f.size = config_.size;
  const std::vector<cv::Rect> wanted = rois.empty() ? std::vector<cv::Rect>{all} : rois;
  for (const auto& want : wanted) {
    const cv::Rect r = want & all;
    if (r.empty()) continue;
    // Render a margin for the blur, on the JPEG block grid so the blocks are
    // the ones a full frame would have.
    cv::Rect e(r.x - margin, r.y - margin, r.width + 2 * margin, r.height + 2 * margin);
    if (o.jpeg_quality > 0) {
      const int x0 = (std::max(e.x, 0) / kJpegBlock) * kJpegBlock, y0 = (std::max(e.y, 0) / kJpegBlock) * kJpegBlock;
      const int x1 = ((e.x + e.width + kJpegBlock - 1) / kJpegBlock) * kJpegBlock;
      const int y1 = ((e.y + e.height + kJpegBlock - 1) / kJpegBlock) * kJpegBlock;
      e = cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1));
    }
    e &= all;
    const cv::Mat img = render_region(t_s, e);
    f.rois.push_back(r);
    f.images.push_back(img(cv::Rect(r.x - e.x, r.y - e.y, r.width, r.height)).clone());
  }
  return f;
}

}  // namespace mint::tracker
