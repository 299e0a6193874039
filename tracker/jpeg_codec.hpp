#pragma once
// JPEG through libjpeg(-turbo) directly, for the two places that code JPEG in
// memory: the virtual camera's MJPEG degradation and the live view's camera
// panel. Same settings as OpenCV's imencode/imdecode (libjpeg defaults,
// baseline quality tables, 4:2:0, islow DCT), so the bytes and pixels are
// the same; without OpenCV's imgcodecs, which alone pulls ~140 shared
// libraries (GDAL, HDF5, ...) into every process that links it.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>

namespace mint::tracker {

class JpegError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Encodes a CV_8UC3 (BGR) or CV_8UC1 image at `quality` (1..100).
std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality);
// Decodes to CV_8UC3 (BGR). Throws JpegError for data that is not a JPEG.
cv::Mat decode_jpeg_bgr(const std::vector<std::uint8_t>& jpeg);

}  // namespace mint::tracker
