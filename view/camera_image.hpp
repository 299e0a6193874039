#pragma once
// The camera panel's picture: what the tracker last searched in one camera
// (agent::CameraRois), drawn as a JPEG for the page. The frame is black
// except for the ROIs' own pixels; each ROI is outlined and labelled with
// its robot, and its matched SIFT features are ringed.
#include <string>

#include "mobility-agent/agent.hpp"

namespace mint::view {

// JPEG bytes. Throws std::invalid_argument naming the ROI whose pixels do
// not match its size or lie outside the frame.
std::string camera_jpeg(const agent::CameraRois& rois);

}  // namespace mint::view
