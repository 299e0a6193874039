#pragma once
// The one door to OpenCV's imgcodecs and videoio: reading image files (tag
// images, still cameras) and opening capture devices and video files.
// Those two modules pull about 230 shared libraries (FFmpeg, GDAL, HDF5, ...)
// into a process, and loading and initialising them costs every process that
// links them ~0.2 s of CPU before main: more than a 12-robot minute of the
// virtual testbed with pose_source model takes in all. So they live in a
// plug-in, libmint_opencv_io.so (tracker/capture_sources.cc), loaded on first
// use: a virtual testbed with builtin tags never loads it.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "tracker/frame_source.hpp"

namespace mint::tracker {

// cv::imread(path, imread_flags): an empty Mat if the file is missing or not
// an image. Throws FrameSourceError if the plug-in cannot be loaded.
cv::Mat read_image_file(const std::string& path, int imread_flags);

// What the plug-in exports (C linkage, one symbol: mint_opencv_io_v1).
struct OpenCvIoEntryPoints {
  cv::Mat (*read_image)(const std::string& path, int imread_flags);
  std::unique_ptr<FrameSource> (*open_capture)(const std::string& id, const std::string& uri, cv::Size expected_size);
};

}  // namespace mint::tracker

extern "C" const mint::tracker::OpenCvIoEntryPoints* mint_opencv_io_v1();
