#include "tracker/virtual_camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/jpeg_codec.hpp"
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
  // Where every pixel centre (and a one-pixel border) looks in the arena:
  // undistorted, then through the true homography.
  const int w = config_.size.width + 2, h = config_.size.height + 2;
  std::vector<cv::Point2d> grid;
  grid.reserve(static_cast<size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) grid.emplace_back(i - 1, j - 1);
  if (config_.lens) grid = undistort_image_points(grid, *config_.lens);
  layers_.arena.create(h, w, CV_32FC2);
  const cv::Matx33d& hm = config_.image_to_arena;
  for (int j = 0; j < h; ++j) {
    auto* row = layers_.arena.ptr<cv::Vec2f>(j);
    for (int i = 0; i < w; ++i) {
      const cv::Point2d& p = grid[static_cast<size_t>(j) * w + i];
      const double d = hm(2, 0) * p.x + hm(2, 1) * p.y + hm(2, 2);
      row[i] = cv::Vec2f(static_cast<float>((hm(0, 0) * p.x + hm(0, 1) * p.y + hm(0, 2)) / d),
                         static_cast<float>((hm(1, 0) * p.x + hm(1, 1) * p.y + hm(1, 2)) / d));
    }
  }
  // The floor (obstacles painted in) at one sample per pixel: its texture is
  // smooth at camera scale; edges that need anti-aliasing are the robots'.
  const double fppi = Scene::kFloorPxPerIn;
  const cv::Matx23d to_floor(fppi, 0, -0.5, 0, -fppi, scene_.height_in() * fppi - 0.5);
  cv::Mat floor_map;
  cv::transform(arena_grid(cv::Rect(cv::Point(0, 0), config_.size)), floor_map, to_floor);
  cv::remap(scene_.floor_bgr(), layers_.floor, floor_map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(35, 35, 38));
}

void VirtualCamera::set_options(const RenderOptions& options) {
  validate(options, config_.id);
  config_.render = options;
}

std::vector<double> VirtualCamera::light_key() const {
  const RenderOptions& o = config_.render;
  const Lighting& l = scene_.lighting;
  return {o.vignetting, o.lighting ? 1.0 : 0.0, l.spot_in.x, l.spot_in.y, l.spot_gain, l.spot_radius_in};
}

void VirtualCamera::prepare_static_layers() {
  std::vector<double> key = light_key();
  if (key == layers_.light_key) return;
  const RenderOptions& o = config_.render;
  layers_.light_key = std::move(key);
  layers_.light.release();
  if (!o.lighting && o.vignetting <= 0) return;
  // Vignetting of the lens and the scene's pool of light; the gain over time
  // multiplies it frame by frame.
  const Lighting& l = scene_.lighting;
  const double cx = (config_.size.width - 1) / 2.0, cy = (config_.size.height - 1) / 2.0, r2max = cx * cx + cy * cy;
  const double s2 = 2.0 * l.spot_radius_in * l.spot_radius_in;
  layers_.light.create(config_.size, CV_32FC1);
  const cv::Mat arena = arena_grid(cv::Rect(cv::Point(0, 0), config_.size));
  for (int v = 0; v < config_.size.height; ++v) {
    auto* g = layers_.light.ptr<float>(v);
    const auto* a = arena.ptr<cv::Vec2f>(v);
    for (int u = 0; u < config_.size.width; ++u) {
      double f = 1.0 - o.vignetting * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
      if (o.lighting) {
        const double dx = a[u][0] - l.spot_in.x, dy = a[u][1] - l.spot_in.y;
        f *= 1.0 + l.spot_gain * std::exp(-(dx * dx + dy * dy) / s2);
      }
      g[u] = static_cast<float>(f);
    }
  }
}

void VirtualCamera::prepare_textures() {
  // The camera's scale at the image centre: the lens and the view angle
  // change it little across the image, and the filter is a pixel's share.
  const int ss = config_.render.supersample;
  const cv::Vec2f mid = layers_.arena.at<cv::Vec2f>(layers_.arena.rows / 2, layers_.arena.cols / 2);
  const double ppi = std::max(1.0, model_.px_per_in_at({mid[0], mid[1]}));
  textures_.resize(scene_.robots().size());
  for (size_t k = 0; k < textures_.size(); ++k) {
    const cv::Mat& src = scene_.robots()[k].top_bgra;
    RobotTexture& t = textures_[k];
    if (src.empty() || (t.source == src.data && t.ss == ss)) continue;
    t.source = src.data;
    t.ss = ss;
    cv::Mat pre(src.size(), CV_8UC4);
    for (int j = 0; j < src.rows; ++j) {
      const auto* p = src.ptr<cv::Vec4b>(j);
      auto* q = pre.ptr<cv::Vec4b>(j);
      for (int i = 0; i < src.cols; ++i) {
        const int a = p[i][3];
        q[i] = cv::Vec4b(static_cast<uchar>((p[i][0] * a + 127) / 255), static_cast<uchar>((p[i][1] * a + 127) / 255),
                         static_cast<uchar>((p[i][2] * a + 127) / 255), static_cast<uchar>(a));
      }
    }
    // Two texels per sample spacing (never finer than the scene's texture),
    // area-filtered and smoothed a little more, so that texture filter and
    // bilinear read together weigh about one sample spacing (what ss x ss
    // point samples of the fine texture did, without their aliasing).
    const int n = std::min(src.cols, std::max(4, cvRound(src.cols * 2 * ss * ppi / Scene::kRobotTexturePxPerIn)));
    t.scale = static_cast<double>(src.cols) / n;
    if (n == src.cols) {
      t.premultiplied = pre;
    } else {
      cv::resize(pre, t.premultiplied, cv::Size(n, n), 0, 0, cv::INTER_AREA);
      cv::GaussianBlur(t.premultiplied, t.premultiplied, cv::Size(3, 3), 0.3, 0.3, cv::BORDER_CONSTANT);
    }
    // Texel x covers scene texture px [x * scale - 0.5, (x + 1) * scale - 0.5].
    t.centre = static_cast<float>(((src.cols - 1) / 2.0 + 0.5) / t.scale - 0.5);
    double reach2 = 0;
    for (int j = 0; j < n; ++j) {
      const auto* q = t.premultiplied.ptr<cv::Vec4b>(j);
      for (int i = 0; i < n; ++i)
        if (q[i][3]) reach2 = std::max(reach2, std::pow(i - t.centre, 2.0) + std::pow(j - t.centre, 2.0));
    }
    t.reach = static_cast<float>(std::sqrt(reach2) + 1.5);  // plus a bilinear read's reach
  }
}

cv::Mat VirtualCamera::arena_grid(const cv::Rect& region) const { return layers_.arena(region + cv::Point(1, 1)); }

std::optional<VirtualCamera::RobotExposure> VirtualCamera::plan_exposure(const SceneRobot& robot,
                                                                         const RobotTexture& tex,
                                                                         const cv::Rect& region) const {
  // The exposure is sampled stratified: `steps` sub-exposure times (a
  // multiple of ss when moving) in sets of ss; in one pass each sample of a
  // pixel sees the robot at one time of a set, the times taken in turn along
  // the sample rows and columns (and shifted pixel to pixel). A robot costs
  // one pass per set, not one per sub-exposure.
  const RenderOptions& o = config_.render;
  RobotExposure e;
  e.ss = o.supersample;
  const double speed = std::hypot(robot.velocity_in_s.x, robot.velocity_in_s.y);
  const double travel_in = o.exposure_s * (speed + std::abs(robot.omega_rad_s) * robot_top::kDiscRadiusIn);
  const cv::Rect whole = model_.roi_for_disc({robot.pose.x, robot.pose.y}, robot_top::kDiscRadiusIn + travel_in + 0.3);
  e.box = whole & region;
  if (e.box.empty()) return std::nullopt;
  e.origin = whole.tl();
  const double local_ppi = std::max(1.0, model_.px_per_in_at({robot.pose.x, robot.pose.y}));
  // At least kTimeSamplesPerPx sub-exposures per pixel of travel, however few samples a pixel has.
  constexpr int kTimeSamplesPerPx = 3;
  e.steps = std::clamp(static_cast<int>(std::ceil(travel_in * local_ppi * std::max(e.ss, kTimeSamplesPerPx))), 1, 12);
  e.per_pass = e.steps > 1 ? e.ss : 1;
  e.steps = (e.steps + e.per_pass - 1) / e.per_pass * e.per_pass;
  // arena -> robot frame -> scene texture pixel -> this camera's texel, at each sub-exposure time
  const double tppi = Scene::kRobotTexturePxPerIn / tex.scale;
  const double c = tex.centre;
  for (int k = 0; k < e.steps; ++k) {
    const double dt = o.exposure_s * ((k + 0.5) / e.steps - 0.5);
    const double th = robot.pose.theta + robot.omega_rad_s * dt;
    const double px = robot.pose.x + robot.velocity_in_s.x * dt, py = robot.pose.y + robot.velocity_in_s.y * dt;
    const double ct = std::cos(th), st = std::sin(th);
    e.to_texture.emplace_back(cv::Matx23d(tppi * ct, tppi * st, c - tppi * (ct * px + st * py), tppi * st, -tppi * ct,
                                          c - tppi * (st * px - ct * py)));
  }
  return e;
}

void VirtualCamera::arena_samples(const RobotExposure& e, int v, BandScratch& s) const {
  // Sample (i, j) of pixel (u, v) sits at (u - 0.5 + (i + 0.5) / ss, ...),
  // bilinear between the pixel centres of the arena layer (the arena
  // position is smooth at pixel scale; the layer's one-pixel border serves
  // the edge pixels). Row by row: vertically into `row`, then across.
  const int ss = e.ss, w = e.box.width;
  s.row.resize(static_cast<size_t>(w) + 2);
  s.arena.resize(static_cast<size_t>(ss) * w * ss);
  for (int j = 0; j < ss; ++j) {
    const double y = v - 0.5 + (j + 0.5) / ss;
    const int y0 = static_cast<int>(std::floor(y));
    const float fy = static_cast<float>(y - y0);
    // Layer coordinates are pixel + 1: these rows hold pixels box.x - 1 .. box.x + w.
    const cv::Vec2f* r0 = layers_.arena.ptr<cv::Vec2f>(y0 + 1) + e.box.x;
    const cv::Vec2f* r1 = layers_.arena.ptr<cv::Vec2f>(std::min(y0 + 2, layers_.arena.rows - 1)) + e.box.x;
    for (int k = 0; k < w + 2; ++k) s.row[static_cast<size_t>(k)] = r0[k] * (1.0f - fy) + r1[k] * fy;
    cv::Vec2f* out = &s.arena[static_cast<size_t>(j) * w * ss];
    for (int i = 0; i < ss; ++i) {
      const double x = (i + 0.5) / ss - 0.5;  // the sample's offset from its pixel centre
      const int x0 = static_cast<int>(std::floor(x));
      const float fx = static_cast<float>(x - x0);
      const cv::Vec2f* r = &s.row[static_cast<size_t>(1 + x0)];
      for (int u = 0; u < w; ++u) out[u * ss + i] = r[u] * (1.0f - fx) + r[u + 1] * fx;
    }
  }
}

namespace {

// Four floats in one register (GCC/Clang vector extension: SSE on x86-64,
// NEON on ARM): a texel's BGRA, or a pixel's premultiplied colour + coverage.
typedef float Float4 __attribute__((vector_size(16)));
typedef unsigned char Byte4 __attribute__((vector_size(4)));

inline Float4 texel(const uchar* p) {
#ifdef __SSE2__
  // GCC converts a Byte4 lane by lane; unpacking is four instructions.
  int bits;
  std::memcpy(&bits, p, sizeof bits);
  const __m128i zero = _mm_setzero_si128();
  const __m128i x = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(bits), zero), zero);
  return reinterpret_cast<Float4>(_mm_cvtepi32_ps(x));
#else
  Byte4 b;
  std::memcpy(&b, p, sizeof b);
  return __builtin_convertvector(b, Float4);
#endif
}

// Bilinear reads of a robot's premultiplied texture (transparent outside),
// summed. Samples beyond the texture's reach read only transparent texels.
class TextureSampler {
 public:
  TextureSampler(const cv::Mat& texture, float centre, float reach)
      : t_(texture), c_(centre), reach2_(reach * reach) {}

  void add(const cv::Matx23f& m, const cv::Vec2f& a, Float4& acc) const {
    const float tx = m(0, 0) * a[0] + m(0, 1) * a[1] + m(0, 2), ty = m(1, 0) * a[0] + m(1, 1) * a[1] + m(1, 2);
    const float dx = tx - c_, dy = ty - c_;
    if (!(dx * dx + dy * dy <= reach2_) || tx <= -1.0f || ty <= -1.0f || tx >= t_.cols || ty >= t_.rows) return;
    // tx, ty > -1 here: truncation of the shifted value is the floor.
    const int x0 = static_cast<int>(tx + 1.0f) - 1, y0 = static_cast<int>(ty + 1.0f) - 1;
    const float fx = tx - static_cast<float>(x0), fy = ty - static_cast<float>(y0);
    if (x0 >= 0 && y0 >= 0 && x0 + 1 < t_.cols && y0 + 1 < t_.rows) {
      const uchar* p0 = t_.ptr<uchar>(y0) + 4 * x0;
      const uchar* p1 = p0 + t_.step[0];
      const Float4 a00 = texel(p0), a01 = texel(p0 + 4), a10 = texel(p1), a11 = texel(p1 + 4);
      const Float4 top = a00 + fx * (a01 - a00), bottom = a10 + fx * (a11 - a10);
      acc += top + fy * (bottom - top);
    } else {
      acc += edge_sample(x0, y0, fx, fy);
    }
  }

 private:
  // At the texture's border: texels outside are transparent black.
  Float4 edge_sample(int x0, int y0, float fx, float fy) const {
    const float wts[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    Float4 v = {0, 0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const int x = x0 + (k & 1), y = y0 + (k >> 1);
      if (x >= 0 && y >= 0 && x < t_.cols && y < t_.rows) v += wts[k] * texel(t_.ptr<uchar>(y) + 4 * x);
    }
    return v;
  }

  const cv::Mat& t_;
  float c_, reach2_;
};

}  // namespace

void VirtualCamera::draw_rows(const RobotTexture& t, const RobotExposure& e, int v0, int v1,
                              const cv::Rect& region, cv::Mat& out, BandScratch& s) const {
  // Each pixel: its ss x ss samples over every pass, box-averaged (all weigh
  // the same) and composited. In a pass, sample (I, J) of the box sees
  // sub-exposure (I + J + I / ss + J / ss) % per_pass of that pass's set.
  const int ss = e.ss, w = e.box.width, n = e.per_pass, passes = e.steps / e.per_pass;
  const float weight = static_cast<float>(n) / static_cast<float>(e.steps * ss * ss);
  const TextureSampler tex(t.premultiplied, t.centre, t.reach);
  const cv::Matx23f* mats = e.to_texture.data();
  const auto wrap = [n](int k) { return k >= n ? k - n : k; };  // k < 2n
  s.phase.resize(static_cast<size_t>(ss));
  for (int v = v0; v < v1; ++v) {
    arena_samples(e, v, s);
    auto* p = out.ptr<cv::Vec3f>(v - region.y) + (e.box.x - region.x);
    for (int j = 0; j < ss; ++j) {
      const int jb = (v - e.origin.y) * ss + j;
      s.phase[static_cast<size_t>(j)] = (jb + jb / ss) % n;
    }
    // (I + I / ss) % n at the pixel's first sample column, I counted from the
    // unclipped box: a pixel's samples do not depend on the region.
    int column_phase = ((e.box.x - e.origin.x) * (ss + 1)) % n;
    for (int u = 0; u < w; ++u, column_phase = wrap(column_phase + (ss + 1) % n)) {
      Float4 acc = {0, 0, 0, 0};
      for (int j = 0; j < ss; ++j) {
        const cv::Vec2f* a = &s.arena[static_cast<size_t>((j * w + u) * ss)];
        int phase = wrap(s.phase[static_cast<size_t>(j)] + column_phase);
        for (int i = 0; i < ss; ++i, phase = wrap(phase + 1))
          for (int pass = 0; pass < passes; ++pass) tex.add(mats[pass * n + phase], a[i], acc);
      }
      if (acc[3] <= 0) continue;
      acc *= weight;  // premultiplied colour and coverage, 0..255
      p[u] = p[u] * (1.0f - acc[3] * (1.0f / 255.0f)) + cv::Vec3f(acc[0], acc[1], acc[2]);
    }
  }
}

namespace {

// A header of `size` x `type` over `store` (grown when too small): working
// images of changing size without a fresh allocation (and page faults) per
// frame. The header has no parent, so filters see its edges as the image's.
cv::Mat sized(cv::Mat& store, cv::Size size, int type) {
  const size_t bytes = static_cast<size_t>(size.area()) * CV_ELEM_SIZE(type);
  if (store.total() * store.elemSize() < bytes) store.create(1, static_cast<int>(bytes), CV_8U);
  return cv::Mat(size, type, store.data);
}

// OpenCV's own kernel size for a float image (cv::GaussianBlur with ksize 0).
int blur_ksize(double sigma) { return sigma > 0 ? (cvRound(sigma * 4 * 2 + 1) | 1) : 1; }

}  // namespace

VirtualCamera::RegionPlan VirtualCamera::plan_region(const cv::Rect& roi) const {
  // The coded region: the MJPEG blocks around the ROI, with two pixels of
  // context (libjpeg's chroma upsampling reads the neighbouring chroma
  // sample), so the ROI decodes to exactly the full frame's pixels. Rendered:
  // that plus the blur kernel's reach, so the blur of the coded region is
  // the full frame's too (at the frame's edge both reflect the same way).
  const RenderOptions& o = config_.render;
  const cv::Rect all(0, 0, config_.size.width, config_.size.height);
  RegionPlan plan;
  plan.roi = roi;
  plan.coded = roi;
  if (o.jpeg_quality > 0) {
    const int x0 = std::max(roi.x - 2, 0) / kJpegBlock * kJpegBlock;
    const int y0 = std::max(roi.y - 2, 0) / kJpegBlock * kJpegBlock;
    const int x1 = (roi.x + roi.width + 2 + kJpegBlock - 1) / kJpegBlock * kJpegBlock;
    const int y1 = (roi.y + roi.height + 2 + kJpegBlock - 1) / kJpegBlock * kJpegBlock;
    plan.coded = cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & all;
  }
  const int reach = blur_ksize(o.blur_sigma) / 2;
  plan.rendered = cv::Rect(plan.coded.x - reach, plan.coded.y - reach, plan.coded.width + 2 * reach,
                           plan.coded.height + 2 * reach) &
                  all;
  return plan;
}

void VirtualCamera::plan_cover(const cv::Rect& region, RenderScratch& scratch) const {
  // What covers the region besides the floor: the robots' exposures, and the
  // occluders' coverage, each drawn over its own box of the frame (not the
  // region's: fillPoly's clipping would make it depend on the region).
  scratch.robots.clear();
  for (size_t k = 0; k < scene_.robots().size(); ++k) {
    const SceneRobot& robot = scene_.robots()[k];
    if (!robot.present || robot.top_bgra.empty()) continue;
    if (auto e = plan_exposure(robot, textures_.at(k), region)) scratch.robots.emplace_back(k, std::move(*e));
  }
  scratch.occluders.clear();
  const cv::Rect all(0, 0, config_.size.width, config_.size.height);
  for (const auto& occ : scene_.occluders) {
    std::vector<cv::Point2d> at;
    for (const auto& v : occ.polygon_in)
      if (const auto q = model_.arena_to_image(v)) at.push_back(*q);
    if (at.size() < 3) continue;
    double x0 = at[0].x, y0 = at[0].y, x1 = x0, y1 = y0;
    for (const auto& q : at) x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
    if (!(x1 - x0 < 1e5 && y1 - y0 < 1e5)) continue;  // projected off to infinity: not a polygon in the image
    OccluderCover c;
    c.box = cv::Rect(cv::Point(cvFloor(x0) - 2, cvFloor(y0) - 2), cv::Point(cvCeil(x1) + 3, cvCeil(y1) + 3)) & all;
    if ((c.box & region).empty()) continue;
    std::vector<cv::Point> pts;
    for (const auto& q : at) pts.emplace_back(cvRound((q.x - c.box.x) * 16), cvRound((q.y - c.box.y) * 16));
    c.cover = cv::Mat(c.box.size(), CV_8UC1, cv::Scalar(0));
    cv::fillPoly(c.cover, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_AA, 4);
    c.colour = cv::Vec3f(static_cast<float>(occ.bgr[0]), static_cast<float>(occ.bgr[1]), static_cast<float>(occ.bgr[2]));
    scratch.occluders.push_back(std::move(c));
  }
}

void VirtualCamera::compose_rows(double t_s, const cv::Rect& region, int v0, int v1, cv::Mat& lit,
                                 RenderScratch& scratch, BandScratch& band) const {
  // Frame rows v0..v1 of the region: the floor, the robots, the occluders,
  // then the lighting of that instant (the static layer times the gain).
  const RenderOptions& o = config_.render;
  const cv::Range rows(v0 - region.y, v1 - region.y);
  layers_.floor(cv::Rect(region.x, v0, region.width, v1 - v0)).convertTo(lit.rowRange(rows), CV_32FC3);
  for (const auto& [k, e] : scratch.robots) {
    const int y0 = std::max(v0, e.box.y), y1 = std::min(v1, e.box.y + e.box.height);
    if (y0 < y1) draw_rows(textures_.at(k), e, y0, y1, region, lit, band);
  }
  for (const auto& c : scratch.occluders) {
    const cv::Rect both = c.box & cv::Rect(region.x, v0, region.width, v1 - v0);
    for (int j = both.y; j < both.y + both.height; ++j) {
      const auto* cp = c.cover.ptr<uchar>(j - c.box.y) + (both.x - c.box.x);
      auto* p = lit.ptr<cv::Vec3f>(j - region.y) + (both.x - region.x);
      for (int i = 0; i < both.width; ++i)
        if (cp[i]) {
          const float al = cp[i] * (1.0f / 255.0f);
          p[i] = p[i] * (1.0f - al) + c.colour * al;
        }
    }
  }
  if (layers_.light.empty()) return;
  const float g0 = static_cast<float>(o.lighting ? scene_.lighting.gain_at(t_s) : 1.0);
  for (int v = v0; v < v1; ++v) {
    auto* p = lit.ptr<cv::Vec3f>(v - region.y);
    const float* g = layers_.light.ptr<float>(v) + region.x;
    for (int i = 0; i < region.width; ++i) p[i] *= g0 * g[i];
  }
}

void VirtualCamera::finish_rows(double t_s, const RegionPlan& plan, int v0, int v1, RenderScratch& scratch) const {
  // Frame rows v0..v1 of the coded region: optical blur (reading the
  // rendered margin around), sensor noise (a hash of seed, time and pixel
  // picks each value, so it does not depend on which ROIs were asked for),
  // then 8 bits.
  const RenderOptions& o = config_.render;
  const cv::Rect& c = plan.coded;
  const cv::Rect band(c.x, v0, c.width, v1 - v0);
  cv::Mat image = sized(scratch.lit, plan.rendered.size(), CV_32FC3)(band - plan.rendered.tl());
  if (o.blur_sigma > 0) {
    cv::Mat blurred = sized(scratch.blurred, c.size(), CV_32FC3).rowRange(v0 - c.y, v1 - c.y);
    const int k = blur_ksize(o.blur_sigma);
    cv::GaussianBlur(image, blurred, cv::Size(k, k), o.blur_sigma, o.blur_sigma, cv::BORDER_REFLECT_101);
    image = blurred;
  }
  if (o.noise_sigma > 0) {
    const uint64_t frame_key = splitmix64(seed_ ^ splitmix64(static_cast<uint64_t>(std::llround(t_s * 1e6))));
    const float* table = normal_table().v;
    const float sigma = static_cast<float>(o.noise_sigma);
    for (int v = v0; v < v1; ++v) {
      auto* p = image.ptr<cv::Vec3f>(v - v0);
      const uint64_t row_key = frame_key ^ (static_cast<uint64_t>(v) * 65536u);  // x < 65536: ^ x is + x
      for (int i = 0; i < c.width; ++i) {
        const uint64_t h = splitmix64(row_key ^ static_cast<uint64_t>(c.x + i));
        p[i][0] += sigma * table[h & 4095];
        p[i][1] += sigma * table[(h >> 12) & 4095];
        p[i][2] += sigma * table[(h >> 24) & 4095];
      }
    }
  }
  cv::Mat bytes = sized(scratch.bytes, c.size(), CV_8UC3).rowRange(v0 - c.y, v1 - c.y);
  image.convertTo(bytes, CV_8UC3);
}

void VirtualCamera::code_rows(const RegionPlan& plan, int mcu0, int mcu1, cv::Mat& out, RenderScratch& scratch,
                              BandScratch& band) const {
  // MJPEG over block rows mcu0..mcu1 of the coded region, plus one block
  // row of context each side where there is one: libjpeg's vertical chroma
  // upsampling reads the neighbouring chroma row, so the band's own rows
  // decode to the pixels of the whole region (of the full frame). Then the
  // ROI's part of the band's rows goes into `out`.
  const cv::Rect& c = plan.coded;
  const int blocks = (c.height + kJpegBlock - 1) / kJpegBlock;
  const int y0 = mcu0 * kJpegBlock, y1 = std::min(c.height, mcu1 * kJpegBlock);  // the band's rows (in c)
  const int top = mcu0 > 0 ? y0 - kJpegBlock : 0, bottom = mcu1 < blocks ? y1 + kJpegBlock : c.height;
  const cv::Rect inside = plan.roi - c.tl();
  const int r0 = std::max(y0, inside.y), r1 = std::min(y1, inside.y + inside.height);  // ROI rows wanted
  if (r0 >= r1) return;
  const cv::Mat bytes = sized(scratch.bytes, c.size(), CV_8UC3);
  const int quality = config_.render.jpeg_quality;
  if (quality <= 0) {
    bytes(cv::Rect(inside.x, r0, inside.width, r1 - r0)).copyTo(out.rowRange(r0 - inside.y, r1 - inside.y));
    return;
  }
  const std::vector<std::uint8_t>& jpeg = band.jpeg.encode(bytes.rowRange(top, bottom), quality);
  cv::Mat decoded = sized(band.decoded, cv::Size(c.width, r1 - r0), CV_8UC3);
  band.jpeg.decode_rows(jpeg.data(), jpeg.size(), r0 - top, decoded);
  decoded.colRange(inside.x, inside.x + inside.width).copyTo(out.rowRange(r0 - inside.y, r1 - inside.y));
}

namespace {

// Body over bands 0..n: f(first band, end band) -- the range OpenCV hands
// a worker (all of it when nested inside another parallel_for_ or on one
// thread).
template <class F>
void in_bands(int n, F&& f) {
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) { f(r.start, r.end); }, n);
}

}  // namespace

cv::Mat VirtualCamera::render_region(double t_s, const cv::Rect& roi, RenderScratch& scratch) const {
  // Rendered over plan.rendered, finished and coded over plan.coded,
  // delivered over the ROI: the full frame's pixels there, whichever bands
  // ran where.
  const RegionPlan plan = plan_region(roi);
  plan_cover(plan.rendered, scratch);
  constexpr int kBands = 4, kMinBandRows = 16, kCodeBands = 2;
  const int bands = std::clamp(plan.rendered.height / kMinBandRows, 1, kBands);
  while (scratch.bands.size() < kBands) scratch.bands.emplace_back();
  // Sized here, not in the bands (which only take headers of them).
  cv::Mat lit = sized(scratch.lit, plan.rendered.size(), CV_32FC3);
  sized(scratch.blurred, plan.coded.size(), CV_32FC3);
  sized(scratch.bytes, plan.coded.size(), CV_8UC3);
  const cv::Rect& r = plan.rendered;
  in_bands(bands, [&](int b0, int b1) {
    for (int b = b0; b < b1; ++b)
      compose_rows(t_s, r, r.y + r.height * b / bands, r.y + r.height * (b + 1) / bands, lit, scratch,
                   scratch.bands[static_cast<size_t>(b)]);
  });
  const cv::Rect& c = plan.coded;
  const int finish_bands = std::clamp(c.height / kMinBandRows, 1, kBands);
  in_bands(finish_bands, [&](int b0, int b1) {
    finish_rows(t_s, plan, c.y + c.height * b0 / finish_bands, c.y + c.height * b1 / finish_bands, scratch);
  });
  cv::Mat out(roi.size(), CV_8UC3);
  const int blocks = (c.height + kJpegBlock - 1) / kJpegBlock;
  const int code_bands = std::clamp(blocks / 2, 1, kCodeBands);
  in_bands(code_bands, [&](int b0, int b1) {
    code_rows(plan, blocks * b0 / code_bands, blocks * b1 / code_bands, out, scratch,
              scratch.bands[static_cast<size_t>(b0)]);
  });
  return out;
}

Frame VirtualCamera::capture(double t_s, const std::vector<cv::Rect>& rois) {
  Frame f = begin_capture(t_s, rois);
  if (f.images.size() == f.rois.size()) return f;
  for (size_t i = 0; i < f.rois.size(); ++i) f.images.push_back(render_part(f, i));
  return f;
}

Frame VirtualCamera::begin_capture(double t_s, const std::vector<cv::Rect>& rois) {
  if (!connected_) throw FrameSourceError("camera '" + config_.id + "': not connected (virtual camera unplugged)");
  if (!std::isfinite(t_s)) throw FrameSourceError("camera '" + config_.id + "': capture time is not finite");
  if (frozen_) {
    Frame again = crop_frame(config_.id, frozen_->index, frozen_->time_s, frozen_->images.at(0), rois);
    again.stamped = true;
    return again;
  }
  last_t_s_ = t_s;
  prepare_static_layers();
  prepare_textures();
  Frame f;
  f.camera_id = config_.id;
  f.index = index_++;
  f.time_s = t_s;
  // The render counter: a repeated frame repeats it. (No stamp: asking for
  // the same time twice renders it twice, a new frame each time.)
  f.stamped = true;
  f.size = config_.size;
  f.rois = delivered_rois(rois, config_.size);
  while (scratch_.size() < f.rois.size()) scratch_.emplace_back();
  return f;
}

cv::Mat VirtualCamera::render_part(const Frame& frame, size_t i) {
  if (i < frame.images.size() && !frame.images[i].empty()) return frame.images[i];  // delivered (a frozen camera's crop)
  return render_region(frame.time_s, frame.rois.at(i), scratch_.at(i));
}

void VirtualCamera::set_frozen(bool frozen) {
  if (!frozen) {
    frozen_.reset();
    return;
  }
  if (frozen_) return;
  // The last frame, whole: what a stuck driver keeps handing out.
  const uint64_t index = index_ > 0 ? index_ - 1 : 0;
  const bool was_connected = connected_;
  connected_ = true;
  Frame last = capture(last_t_s_, {});
  connected_ = was_connected;
  index_ = index + 1;
  last.index = index;
  frozen_ = std::move(last);
}

void VirtualCamera::move_to(const cv::Matx33d& image_to_arena) {
  // The geometry layers are the constructor's: build a camera at the new
  // pose and take them over, keeping this one's counters and state.
  VirtualCameraConfig moved_config = config_;
  moved_config.image_to_arena = image_to_arena;
  VirtualCamera moved(moved_config, scene_, seed_);
  config_ = std::move(moved.config_);
  model_ = std::move(moved.model_);
  layers_ = std::move(moved.layers_);
  textures_.clear();  // filtered for the old scale
}

}  // namespace mint::tracker
