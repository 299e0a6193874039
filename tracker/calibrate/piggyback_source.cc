#include "tracker/calibrate/piggyback_source.hpp"

#include <stdexcept>
#include <utility>

namespace mint::tracker::calibrate {
namespace {

// The part of `frame` from ROI `from` on (images and ROIs), same stamps.
tracker::Frame tail(const tracker::Frame& frame, size_t from) {
  tracker::Frame part = frame;
  part.rois.assign(frame.rois.begin() + static_cast<std::ptrdiff_t>(from), frame.rois.end());
  part.images.assign(frame.images.begin() + static_cast<std::ptrdiff_t>(from), frame.images.end());
  return part;
}

}  // namespace

PiggybackSource::PiggybackSource(std::shared_ptr<tracker::FrameSource> inner) : inner_(std::move(inner)) {
  if (!inner_) throw std::invalid_argument("PiggybackSource needs a source");
}

tracker::Frame PiggybackSource::capture(double t_s, const std::vector<cv::Rect>& rois) {
  if (pending_.empty()) return inner_->capture(t_s, rois);
  // The ROIs the tracker gets back, said explicitly (no ROIs would mean the
  // whole frame), so that the extras after them can be split off.
  std::vector<cv::Rect> asked = tracker::delivered_rois(rois, size());
  const size_t own = asked.size();
  asked.insert(asked.end(), pending_.begin(), pending_.end());
  tracker::Frame frame = inner_->capture(t_s, asked);
  if (frame.rois.size() != frame.images.size() || frame.rois.size() < own)
    throw tracker::FrameSourceError("camera '" + id() + "': a frame without the ROIs asked for");
  delivered_ = tail(frame, own);
  pending_.clear();
  frame.rois.resize(own);
  frame.images.resize(own);
  return frame;
}

void PiggybackSource::request(std::vector<cv::Rect> rois) { pending_ = std::move(rois); }

void PiggybackSource::capture_pending(double t_s) {
  if (pending_.empty()) return;
  delivered_ = inner_->capture(t_s, pending_);
  pending_.clear();
}

std::optional<tracker::Frame> PiggybackSource::take_delivered() { return std::exchange(delivered_, std::nullopt); }

}  // namespace mint::tracker::calibrate
