#include "tracker/robot_top.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

namespace mint::tracker::robot_top {

double front_patch_hue_deg(int palette_index) {
  // Eight hues 36 deg apart from red to violet, skipping the magenta back hue.
  const int i = ((palette_index % kPaletteSize) + kPaletteSize) % kPaletteSize;
  return std::fmod(i * 36.0, 360.0);  // 0, 36, ..., 252; back is 300
}

namespace {

cv::Scalar hsv_to_bgr(double hue_deg, double s, double v) {
  cv::Mat hsv(1, 1, CV_32FC3, cv::Scalar(hue_deg, s, v)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto p = bgr.at<cv::Vec3f>(0, 0);
  return cv::Scalar(p[0] * 255, p[1] * 255, p[2] * 255, 255);
}

}  // namespace

cv::Mat render(const cv::Mat& tag_gray, double tag_edge_in, int palette_index, double px_per_in) {
  if (tag_gray.empty() || tag_gray.type() != CV_8UC1)
    throw std::invalid_argument("robot top: tag must be a grayscale image");
  if (!(tag_edge_in > 0 && tag_edge_in <= kMaxTagEdgeIn))
    throw std::invalid_argument("robot top: tag edge " + std::to_string(tag_edge_in) +
                                " in does not fit the layout (max " + std::to_string(kMaxTagEdgeIn) + " in)");
  if (!(px_per_in >= 4 && px_per_in <= 200)) throw std::invalid_argument("robot top: px_per_in out of range");
  const int size = static_cast<int>(std::ceil(2 * kDiscRadiusIn * px_per_in)) + 4;
  const double c = (size - 1) / 2.0;
  auto px = [&](double x, double y) { return cv::Point2d(c + x * px_per_in, c - y * px_per_in); };
  constexpr int kShift = 4;  // sub-pixel drawing
  auto fixed = [](cv::Point2d p) { return cv::Point(cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift))); };

  cv::Mat top(size, size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  cv::circle(top, fixed(px(0, 0)), cvRound(kDiscRadiusIn * px_per_in * (1 << kShift)),
             cv::Scalar(kDiscGray, kDiscGray, kDiscGray, 255), cv::FILLED, cv::LINE_AA, kShift);
  // A slightly lighter bumper ring, as a Roomba has.
  cv::circle(top, fixed(px(0, 0)), cvRound((kDiscRadiusIn - 0.35) * px_per_in * (1 << kShift)),
             cv::Scalar(95, 95, 95, 255), std::max(1, cvRound(0.25 * px_per_in)), cv::LINE_AA, kShift);

  // SIFT tag: image resampled so that its edge spans tag_edge_in exactly.
  const cv::Point2d tl = px(-tag_edge_in / 2, tag_edge_in / 2);  // continuous corner
  const double tag_px = tag_edge_in * px_per_in;
  cv::Mat tag_small;  // area-resampled first: the warp below only shifts by a sub-pixel
  const int n = std::max(1, cvRound(tag_px));
  cv::resize(tag_gray, tag_small, cv::Size(n, n), 0, 0, cv::INTER_AREA);
  const double sc = tag_px / n;  // tag pixel u spans [u - 0.5, u + 0.5] -> x = tl.x + (u + 0.5) * sc
  const cv::Matx23d a(sc, 0, tl.x + 0.5 * sc, 0, sc, tl.y + 0.5 * sc);
  cv::Mat tag_bgra, warped, mask;
  cv::cvtColor(tag_small, tag_bgra, cv::COLOR_GRAY2BGRA);
  cv::warpAffine(tag_bgra, warped, a, top.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat ones(tag_small.size(), CV_8UC1, cv::Scalar(255));
  cv::warpAffine(ones, mask, a, top.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  // Blend by coverage so the tag edge stays anti-aliased.
  for (int j = 0; j < size; ++j) {
    auto* t = top.ptr<cv::Vec4b>(j);
    const auto* w = warped.ptr<cv::Vec4b>(j);
    const auto* m = mask.ptr<uchar>(j);
    for (int i = 0; i < size; ++i) {
      if (!m[i]) continue;
      const double f = m[i] / 255.0;
      for (int ch = 0; ch < 3; ++ch) t[i][ch] = cv::saturate_cast<uchar>(t[i][ch] * (1 - f) + w[i][ch] * f);
    }
  }

  cv::circle(top, fixed(px(kFrontPatchX, kFrontPatchY)), cvRound(kFrontPatchRadiusIn * px_per_in * (1 << kShift)),
             hsv_to_bgr(front_patch_hue_deg(palette_index), kPatchSaturation, kPatchValue), cv::FILLED, cv::LINE_AA,
             kShift);
  cv::circle(top, fixed(px(kBackPatchX, kBackPatchY)), cvRound(kBackPatchRadiusIn * px_per_in * (1 << kShift)),
             hsv_to_bgr(kBackPatchHueDeg, kPatchSaturation, kPatchValue), cv::FILLED, cv::LINE_AA, kShift);

  // Fiducial: black marker with a one-cell white quiet zone.
  const auto dict = cv::aruco::getPredefinedDictionary(kFiducialDictionary);
  const int cells = dict->markerSize + 2;  // data + black border
  const int marker_px = cvRound(kFiducialEdgeIn * px_per_in);
  cv::Mat marker, marker_big;
  cv::aruco::drawMarker(dict, fiducial_id(palette_index), cells * 16, marker, 1);
  cv::resize(marker, marker_big, cv::Size(marker_px, marker_px), 0, 0, cv::INTER_AREA);
  const double quiet = kFiducialEdgeIn / cells;
  const cv::Point2d q0 = px(kFiducialX - kFiducialEdgeIn / 2 - quiet, kFiducialY + kFiducialEdgeIn / 2 + quiet);
  const cv::Point2d q1 = px(kFiducialX + kFiducialEdgeIn / 2 + quiet, kFiducialY - kFiducialEdgeIn / 2 - quiet);
  cv::rectangle(top, cv::Rect(cv::Point(cvRound(q0.x), cvRound(q0.y)), cv::Point(cvRound(q1.x), cvRound(q1.y))),
                cv::Scalar(245, 245, 245, 255), cv::FILLED);
  const cv::Point2d m0 = px(kFiducialX - kFiducialEdgeIn / 2, kFiducialY + kFiducialEdgeIn / 2);
  const cv::Rect mr(cvRound(m0.x + 0.5), cvRound(m0.y + 0.5), marker_px, marker_px);
  cv::Mat marker_bgra;
  cv::cvtColor(marker_big, marker_bgra, cv::COLOR_GRAY2BGRA);
  marker_bgra.copyTo(top(mr & cv::Rect(0, 0, size, size)));
  return top;
}

}  // namespace mint::tracker::robot_top
