#include "tracker/tags.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_ flags only
#include <opencv2/imgproc.hpp>

#include "tracker/opencv_io.hpp"
#include "tracker/robot_top.hpp"
#include "tracker/sift_features.hpp"

namespace mint::tracker {

namespace {

cv::Scalar contrasting_gray(cv::RNG& rng) {
  // Bimodal gray levels: strong contrast gives stable features at ~70 px.
  return rng.uniform(0, 2) ? cv::Scalar(rng.uniform(10, 90)) : cv::Scalar(rng.uniform(165, 250));
}

}  // namespace

cv::Mat make_builtin_tag(int n, int size_px) {
  if (n < 0 || n >= kBuiltinTagCount)
    throw TagError("builtin tag " + std::to_string(n) + " does not exist (0.." + std::to_string(kBuiltinTagCount - 1) +
                   ")");
  if (size_px < 64) throw TagError("builtin tag size " + std::to_string(size_px) + " px is too small (>= 64)");
  cv::RNG rng(0x7a65u + 7919u * static_cast<unsigned>(n));
  const double s = size_px;
  cv::Mat tag(size_px, size_px, CV_8UC1, cv::Scalar(rng.uniform(120, 140)));
  // Large low-frequency regions first, small detail on top: features at
  // several scales, placed at random, so no symmetry survives.
  const int shapes = 70;
  for (int i = 0; i < shapes; ++i) {
    const double size = s * (i < 12 ? rng.uniform(0.12, 0.22) : rng.uniform(0.035, 0.11));
    const cv::Point2d c(rng.uniform(0.06, 0.94) * s, rng.uniform(0.06, 0.94) * s);
    const cv::Scalar g = contrasting_gray(rng);
    switch (rng.uniform(0, 4)) {
      case 0:
        cv::ellipse(tag, cv::RotatedRect(c, cv::Size2f(size, size * rng.uniform(0.4, 1.0)), rng.uniform(0.f, 180.f)), g,
                    cv::FILLED, cv::LINE_AA);
        break;
      case 1: {
        cv::Point2f pts[4];
        cv::RotatedRect(c, cv::Size2f(size, size * rng.uniform(0.3, 1.0)), rng.uniform(0.f, 180.f)).points(pts);
        std::vector<cv::Point> poly;
        for (const auto& p : pts) poly.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
        cv::fillConvexPoly(tag, poly, g, cv::LINE_AA, 4);
        break;
      }
      case 2: {
        std::vector<cv::Point> tri;
        for (int k = 0; k < 3; ++k) {
          const double a = rng.uniform(0.0, 2 * CV_PI);
          tri.emplace_back(cvRound((c.x + std::cos(a) * size * 0.6) * 16),
                           cvRound((c.y + std::sin(a) * size * 0.6) * 16));
        }
        cv::fillConvexPoly(tag, tri, g, cv::LINE_AA, 4);
        break;
      }
      default:
        cv::circle(tag, c, cvRound(size * 0.35), g, std::max(2, cvRound(size * 0.12)), cv::LINE_AA);
        break;
    }
  }
  // A solid corner mark and a thin frame: unambiguous orientation, and a
  // crisp tag boundary on any robot colour.
  const int m = cvRound(s * 0.04);
  cv::rectangle(tag, cv::Rect(m, m, cvRound(s * 0.2), cvRound(s * 0.09)), cv::Scalar(15), cv::FILLED);
  cv::rectangle(tag, cv::Rect(m, m, cvRound(s * 0.09), cvRound(s * 0.2)), cv::Scalar(15), cv::FILLED);
  cv::rectangle(tag, cv::Rect(0, 0, size_px, size_px), cv::Scalar(240), std::max(2, size_px / 64));
  return tag;
}

cv::Mat load_tag_image(const std::string& spec) {
  static const std::string kBuiltin = "builtin:";
  if (spec.rfind(kBuiltin, 0) == 0) {
    const std::string num = spec.substr(kBuiltin.size());
    if (num.empty() || num.size() > 4 ||
        !std::all_of(num.begin(), num.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      throw TagError("tag '" + spec + "': expected builtin:N with N in 0.." + std::to_string(kBuiltinTagCount - 1));
    return make_builtin_tag(std::stoi(num));
  }
  cv::Mat img = read_image_file(spec, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw TagError("tag image '" + spec + "' cannot be read (missing or not an image)");
  if (img.cols < 32 || img.rows < 32)
    throw TagError("tag image '" + spec + "' is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                   " px; at least 32x32 needed");
  return img;
}

TagModel train_tag(const std::string& id, const cv::Mat& image, double edge_in, const TagTrainingOptions& options) {
  if (image.empty() || image.type() != CV_8UC1) throw TagError("tag '" + id + "': training needs a grayscale image");
  if (!(edge_in > 0.5 && edge_in < 100))
    throw TagError("tag '" + id + "': edge length " + std::to_string(edge_in) + " in is not plausible");
  if (!(options.px_per_in > 0)) throw TagError("tag '" + id + "': px_per_in must be positive");
  TagModel model;
  model.id = id;
  model.edge_in = edge_in;
  model.image = image.clone();
  model.trained_px_per_in = options.px_per_in;
  // Square tags are printed square whatever the image's aspect ratio.
  std::vector<cv::Mat> rows;
  // Distinct feature locations away from the tag's outline (which any square has).
  std::vector<cv::Point2f> interior;
  for (double scale : options.scales) {
    const int n = std::max(16, cvRound(edge_in * options.px_per_in * scale));
    const double px_per_in = n / edge_in;
    cv::Mat small;
    cv::resize(image, small, cv::Size(n, n), 0, 0, cv::INTER_AREA);
    const int margin = std::max(8, n / 6);
    cv::Mat canvas(n + 2 * margin, n + 2 * margin, CV_8UC1, cv::Scalar(robot_top::kDiscGray));
    small.copyTo(canvas(cv::Rect(margin, margin, n, n)));
    const double c = margin + (n - 1) / 2.0;
    for (double sigma : options.blur_sigmas) {
      cv::Mat view = canvas;
      if (sigma > 0) cv::GaussianBlur(canvas, view, cv::Size(), sigma);
      SiftOptions all_features;  // training keeps every feature, at the image's own scale
      all_features.octave_layers = options.octave_layers;
      all_features.max_features = 0;
      all_features.contrast_threshold = 0.03;
      all_features.roi_scale = 1.0;
      const Features f = detect_sift(view, cv::Point2f(0, 0), all_features);
      for (size_t i = 0; i < f.points.size(); ++i) {
        const cv::Point2f t((f.points[i].x - c) / px_per_in, -(f.points[i].y - c) / px_per_in);
        if (std::abs(t.x) > edge_in / 2 + 0.3 || std::abs(t.y) > edge_in / 2 + 0.3) continue;
        model.points_in.push_back(t);
        rows.push_back(f.descriptors.row(static_cast<int>(i)));
        if (std::abs(t.x) < edge_in / 2 - 0.7 && std::abs(t.y) < edge_in / 2 - 0.7) {
          bool seen = false;
          for (const auto& q : interior)
            if (std::hypot(q.x - t.x, q.y - t.y) < 0.3) seen = true;
          if (!seen) interior.push_back(t);
        }
      }
    }
  }
  if (interior.size() < 12)
    throw TagError(
        "tag '" + id + "' has only " + std::to_string(interior.size()) +
        " distinct SIFT features inside its outline at camera scale; it needs more texture (or a larger tag)");
  cv::vconcat(rows, model.descriptors);
  return model;
}

TagTrainingOptions training_for(double camera_px_per_in, double roi_scale, int octave_layers) {
  TagTrainingOptions o;
  o.px_per_in = camera_px_per_in * roi_scale;
  o.octave_layers = octave_layers;
  return o;
}

namespace {

// train(i) for i < n on OpenCV's workers (a testbed trains every robot's tag
// for three SIFT scales at start-up), results in order; the first failure
// in index order is rethrown, as a serial loop would have thrown it.
template <class F>
std::vector<TagModel> train_all(size_t n, F&& train) {
  std::vector<TagModel> models(n);
  std::vector<std::exception_ptr> errors(n);
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(n)),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          try {
            models[static_cast<size_t>(i)] = train(static_cast<size_t>(i));
          } catch (...) {
            errors[static_cast<size_t>(i)] = std::current_exception();
          }
        }
      },
      static_cast<double>(n));
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  return models;
}

}  // namespace

TagLibrary TagLibrary::retrained(const TagTrainingOptions& options) const {
  TagLibrary out;
  for (auto& m : train_all(tags_.size(),
                           [&](size_t i) { return train_tag(tags_[i].id, tags_[i].image, tags_[i].edge_in, options); }))
    out.add(std::move(m));
  return out;
}

TagLibrary::TagLibrary(const std::vector<std::string>& specs, double edge_in, const TagTrainingOptions& options) {
  for (auto& m : train_all(specs.size(),
                           [&](size_t i) { return train_tag(specs[i], load_tag_image(specs[i]), edge_in, options); }))
    add(std::move(m));
}

void TagLibrary::add(TagModel model) {
  if (index_.count(model.id)) throw TagError("tag '" + model.id + "' is listed twice");
  index_[model.id] = tags_.size();
  tags_.push_back(std::move(model));
}

const TagModel& TagLibrary::at(const std::string& id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) throw TagError("unknown tag '" + id + "'");
  return tags_[it->second];
}

}  // namespace mint::tracker
