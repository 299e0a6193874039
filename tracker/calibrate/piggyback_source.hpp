#pragma once
// A real camera's marker check without a capture of its own: a second
// capture between the tracker's would take a frame (a V4L2 buffer) from its
// stream, so the ROIs the marker check needs ride on the tracker's next
// capture of that camera. PiggybackSource wraps the camera's source; the
// tracker captures through it as before and gets exactly the ROIs it asked
// for; the requested extra ROIs come out of the same frame, for
// take_delivered(). When the tracker does not read the camera in a cycle
// (no robot in its view), capture_pending() reads them alone: the stream is
// idle then.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracker/frame_source.hpp"

namespace mint::tracker::calibrate {

class PiggybackSource final : public tracker::FrameSource {
 public:
  explicit PiggybackSource(std::shared_ptr<tracker::FrameSource> inner);

  const std::string& id() const override { return inner_->id(); }
  cv::Size size() const override { return inner_->size(); }
  // The caller's ROIs (a frame as the inner source gives it), plus any
  // pending extra ROIs captured in the same frame and kept for take_delivered().
  tracker::Frame capture(double t_s, const std::vector<cv::Rect>& rois) override;
  void reopen() override { inner_->reopen(); }

  // ROIs to carry on the next capture (replacing any not yet captured).
  void request(std::vector<cv::Rect> rois);
  bool pending() const { return !pending_.empty(); }
  // Captures the pending ROIs alone, now (throws what the source throws).
  void capture_pending(double t_s);
  // The frame the requested ROIs were captured in (only those ROIs), once.
  std::optional<tracker::Frame> take_delivered();

 private:
  std::shared_ptr<tracker::FrameSource> inner_;
  std::vector<cv::Rect> pending_;
  std::optional<tracker::Frame> delivered_;
};

}  // namespace mint::tracker::calibrate
