#include "tracker/baselines/baselines.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "tracker/robot_top.hpp"

namespace mint::baselines {
namespace rt = tracker::robot_top;
namespace {

void check_views(const std::vector<CameraView>& views) {
  for (const auto& v : views) {
    if (!v.model) throw std::invalid_argument("baseline tracker: a camera view has no camera model");
    if (v.image.size() != v.model->size() || v.image.type() != CV_8UC3)
      throw std::invalid_argument("baseline tracker: camera " + v.model->id() + " frame must be a " +
                                  std::to_string(v.model->size().width) + "x" + std::to_string(v.model->size().height) +
                                  " BGR image");
  }
}

void check_ids(const std::vector<BaselineRobot>& robots) {
  std::set<std::string> ids;
  for (const auto& r : robots)
    if (!ids.insert(r.id).second) throw std::invalid_argument("baseline tracker: robot id " + r.id + " used twice");
}

double hue_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

struct Blob {
  cv::Point2d centroid_px;
  double area = 0;
};

// Connected blobs of `mask` whose area is plausible for a patch.
std::vector<Blob> blobs(const cv::Mat& mask, double min_area, double max_area) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> out;
  for (int k = 1; k < n; ++k) {
    const double area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area) continue;
    out.push_back({{centroids.at<double>(k, 0), centroids.at<double>(k, 1)}, area});
  }
  return out;
}

// Per robot, the poses the cameras estimated for it and which cameras did:
// each baseline's answer is their average.
class Sightings {
 public:
  explicit Sightings(size_t robots) : poses_(robots), cameras_(robots) {}
  void add(size_t robot, const Pose2& pose, const std::string& camera_id) {
    poses_[robot].push_back(pose);
    cameras_[robot].push_back(camera_id);
  }
  std::vector<BaselinePose> results(const std::vector<BaselineRobot>& robots) const {
    std::vector<BaselinePose> out;
    for (size_t r = 0; r < robots.size(); ++r) {
      BaselinePose p;
      p.robot_id = robots[r].id;
      p.found = !poses_[r].empty();
      if (p.found) p.pose = average_poses(poses_[r]);
      p.cameras = cameras_[r];
      out.push_back(std::move(p));
    }
    return out;
  }

 private:
  std::vector<std::vector<Pose2>> poses_;
  std::vector<std::vector<std::string>> cameras_;
};

}  // namespace

Pose2 average_poses(const std::vector<Pose2>& poses) {
  Pose2 mean;
  double c = 0, s = 0;
  for (const auto& p : poses) {
    mean.x += p.x / poses.size();
    mean.y += p.y / poses.size();
    c += std::cos(p.theta);
    s += std::sin(p.theta);
  }
  mean.theta = std::atan2(s, c);
  return mean;
}

ColorBlobTracker::ColorBlobTracker(std::vector<BaselineRobot> robots, ColorBlobOptions options)
    : robots_(std::move(robots)), options_(options) {
  check_ids(robots_);
  for (size_t i = 0; i < robots_.size(); ++i)
    for (size_t j = i + 1; j < robots_.size(); ++j)
      if (hue_distance(rt::front_patch_hue_deg(robots_[i].palette_index),
                       rt::front_patch_hue_deg(robots_[j].palette_index)) < 2 * options_.hue_tolerance_deg)
        throw std::invalid_argument("colour-blob tracker: robots " + robots_[i].id + " and " + robots_[j].id +
                                    " wear front patches of (nearly) the same hue");
}

std::vector<BaselinePose> ColorBlobTracker::track(const std::vector<CameraView>& views) const {
  check_views(views);
  const double layout_dist = std::hypot(rt::kFrontPatchX - rt::kBackPatchX, rt::kFrontPatchY - rt::kBackPatchY);
  Sightings sightings(robots_.size());
  for (const auto& view : views) {
    cv::Mat f, hsv;
    view.image.convertTo(f, CV_32FC3, 1.0 / 255);
    cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);  // H in degrees, S and V in [0, 1]
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    const cv::Mat coloured = (ch[1] >= options_.min_saturation) & (ch[2] >= options_.min_value);
    const auto hue_mask = [&](double hue) {
      cv::Mat d = cv::abs(ch[0] - hue);  // circular distance
      cv::Mat wrapped = 360.0 - d;
      cv::min(d, wrapped, d);
      return cv::Mat((d <= options_.hue_tolerance_deg) & coloured);
    };
    // Expected patch area in this camera, from the ground resolution at its centre.
    const cv::Point2d centre_px(0.5 * (view.model->size().width - 1), 0.5 * (view.model->size().height - 1));
    const double ppi = view.model->px_per_in_at(view.model->image_to_arena(centre_px));
    const double area0 = kPi * std::pow(rt::kFrontPatchRadiusIn * ppi, 2);
    const auto back =
        blobs(hue_mask(rt::kBackPatchHueDeg), options_.min_area_fraction * area0, options_.max_area_fraction * area0);
    std::vector<Point2> back_in;
    for (const auto& b : back) back_in.push_back(view.model->image_to_arena(b.centroid_px));
    for (size_t r = 0; r < robots_.size(); ++r) {
      const auto front = blobs(hue_mask(rt::front_patch_hue_deg(robots_[r].palette_index)),
                               options_.min_area_fraction * area0, options_.max_area_fraction * area0);
      // The best front/back pair: distance closest to the layout's.
      double best = options_.pair_tolerance_in;
      std::optional<Pose2> pose;
      for (const auto& fb : front) {
        const Point2 fi = view.model->image_to_arena(fb.centroid_px);
        for (const auto& bi : back_in) {
          const double miss = std::abs(distance(fi, bi) - layout_dist);
          if (miss >= best) continue;
          best = miss;
          // Patches sit symmetric about the disc centre on the robot's x axis.
          pose = Pose2{0.5 * (fi.x + bi.x), 0.5 * (fi.y + bi.y), std::atan2(fi.y - bi.y, fi.x - bi.x)};
        }
      }
      if (pose) sightings.add(r, *pose, view.model->id());
    }
  }
  return sightings.results(robots_);
}

FiducialTracker::FiducialTracker(std::vector<BaselineRobot> robots, FiducialOptions options)
    : robots_(std::move(robots)), options_(options) {
  check_ids(robots_);
  std::set<int> ids;
  for (const auto& r : robots_)
    if (!ids.insert(rt::fiducial_id(r.palette_index)).second)
      throw std::invalid_argument("fiducial tracker: robot " + r.id + " shares its marker id with another robot");
}

std::vector<BaselinePose> FiducialTracker::track(const std::vector<CameraView>& views) const {
  check_views(views);
  const auto dictionary = cv::aruco::getPredefinedDictionary(rt::kFiducialDictionary);
  auto params = cv::aruco::DetectorParameters::create();
  if (options_.subpixel) {
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    params->cornerRefinementWinSize = 2;  // the marker is only ~18 px wide
  }
  // Small markers: accept short perimeters (default min rate 0.03 of the image's larger side).
  params->minMarkerPerimeterRate = 0.02;
  Sightings sightings(robots_.size());
  for (const auto& view : views) {
    cv::Mat gray;
    cv::cvtColor(view.image, gray, cv::COLOR_BGR2GRAY);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(gray, dictionary, corners, ids, params);
    for (size_t m = 0; m < ids.size(); ++m) {
      for (size_t r = 0; r < robots_.size(); ++r) {
        if (rt::fiducial_id(robots_[r].palette_index) != ids[m]) continue;
        const auto arena = view.model->image_to_arena(corners[m]);  // TL, TR, BR, BL of the printed marker
        const Point2 centre{0.25 * (arena[0].x + arena[1].x + arena[2].x + arena[3].x),
                            0.25 * (arena[0].y + arena[1].y + arena[2].y + arena[3].y)};
        // The marker's right (TL->TR, BL->BR) is the robot's +x.
        const double theta = std::atan2(arena[1].y - arena[0].y + arena[2].y - arena[3].y,
                                        arena[1].x - arena[0].x + arena[2].x - arena[3].x);
        // Robot centre: undo the marker's offset in the robot frame.
        const double c = std::cos(theta), s = std::sin(theta);
        const Pose2 pose{centre.x - (c * rt::kFiducialX - s * rt::kFiducialY),
                         centre.y - (s * rt::kFiducialX + c * rt::kFiducialY), theta};
        sightings.add(r, pose, view.model->id());
      }
    }
  }
  return sightings.results(robots_);
}

}  // namespace mint::baselines
