#pragma once
// JPEG through libjpeg(-turbo) directly, for the two places that code JPEG in
// memory: the virtual camera's MJPEG degradation and the live view's camera
// panel. Same settings as OpenCV's imencode/imdecode (libjpeg defaults,
// baseline quality tables, 4:2:0, islow DCT), so the bytes and pixels are
// the same; without OpenCV's imgcodecs, which alone pulls ~140 shared
// libraries (GDAL, HDF5, ...) into every process that links it.
#include <cstdint>
#include <memory>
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

// The same coding with libjpeg's state and the buffers kept from call to
// call (a virtual camera codes every ROI of every frame: set-up and fresh
// buffers were a third of its cost). Not shared between threads.
class JpegCodec {
 public:
  JpegCodec();
  ~JpegCodec();
  JpegCodec(const JpegCodec&) = delete;
  JpegCodec& operator=(const JpegCodec&) = delete;

  // encode_jpeg's bytes, in a buffer of the codec (valid until the next encode).
  const std::vector<std::uint8_t>& encode(const cv::Mat& image, int quality);
  // decode_jpeg_bgr's pixels of rows [first_row, first_row + out.rows) into
  // `out`, a CV_8UC3 image as wide as the picture (rows above are skipped).
  void decode_rows(const std::uint8_t* data, size_t size, int first_row, cv::Mat& out);
  // Picture size of a JPEG (header only).
  cv::Size size_of(const std::uint8_t* data, size_t size);

 private:
  struct State;
  std::unique_ptr<State> st_;
};

}  // namespace mint::tracker
