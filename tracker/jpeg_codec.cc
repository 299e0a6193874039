#include "tracker/jpeg_codec.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <jpeglib.h>

namespace mint::tracker {

namespace {

// libjpeg reports errors through error_exit, which must not return: jump back
// to the call with the message (no C++ exception through C frames).
struct ErrorJump {
  jpeg_error_mgr manager;
  std::jmp_buf back;
  char message[JMSG_LENGTH_MAX];
};

void jump_on_error(j_common_ptr info) {
  auto* err = reinterpret_cast<ErrorJump*>(info->err);
  err->manager.format_message(info, err->message);
  std::longjmp(err->back, 1);
}

void silence_warnings(j_common_ptr, int) {}

}  // namespace

// libjpeg's state lives on the heap, made before setjmp and never reassigned
// after it: a longjmp back then leaves no local object indeterminate and
// skips no destructor.
struct EncodeState {
  jpeg_compress_struct info{};
  ErrorJump err{};
  unsigned char* out = nullptr;
  unsigned long out_size = 0;
  ~EncodeState() {
    jpeg_destroy_compress(&info);  // safe on a struct never created (mem is null)
    std::free(out);
  }
};

struct DecodeState {
  jpeg_decompress_struct info{};
  ErrorJump err{};
  cv::Mat out;
  ~DecodeState() { jpeg_destroy_decompress(&info); }
};

std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality) {
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1))
    throw JpegError("encode_jpeg: wants a non-empty 8-bit BGR or gray image");
  if (quality < 1 || quality > 100) throw JpegError("encode_jpeg: quality " + std::to_string(quality) + " not 1..100");
  const cv::Mat src = image.isContinuous() ? image : image.clone();
  const auto st = std::make_unique<EncodeState>();
  st->info.err = jpeg_std_error(&st->err.manager);
  st->err.manager.error_exit = jump_on_error;
  if (setjmp(st->err.back)) throw JpegError(std::string("encode_jpeg: ") + st->err.message);
  jpeg_create_compress(&st->info);
  jpeg_mem_dest(&st->info, &st->out, &st->out_size);
  st->info.image_width = static_cast<JDIMENSION>(src.cols);
  st->info.image_height = static_cast<JDIMENSION>(src.rows);
  st->info.input_components = src.channels();
  st->info.in_color_space = src.channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(&st->info);
  jpeg_set_quality(&st->info, quality, TRUE);  // baseline tables, as OpenCV
  jpeg_start_compress(&st->info, TRUE);
  while (st->info.next_scanline < st->info.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(src.ptr<std::uint8_t>(static_cast<int>(st->info.next_scanline)));
    jpeg_write_scanlines(&st->info, &row, 1);
  }
  jpeg_finish_compress(&st->info);
  return std::vector<std::uint8_t>(st->out, st->out + st->out_size);
}

cv::Mat decode_jpeg_bgr(const std::vector<std::uint8_t>& jpeg) {
  const auto st = std::make_unique<DecodeState>();
  st->info.err = jpeg_std_error(&st->err.manager);
  st->err.manager.error_exit = jump_on_error;
  st->err.manager.emit_message = silence_warnings;
  if (setjmp(st->err.back)) throw JpegError(std::string("decode_jpeg: ") + st->err.message);
  jpeg_create_decompress(&st->info);
  jpeg_mem_src(&st->info, jpeg.data(), static_cast<unsigned long>(jpeg.size()));
  jpeg_read_header(&st->info, TRUE);
  st->info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&st->info);
  st->out.create(static_cast<int>(st->info.output_height), static_cast<int>(st->info.output_width), CV_8UC3);
  while (st->info.output_scanline < st->info.output_height) {
    JSAMPROW row = st->out.ptr<std::uint8_t>(static_cast<int>(st->info.output_scanline));
    jpeg_read_scanlines(&st->info, &row, 1);
  }
  jpeg_finish_decompress(&st->info);
  return st->out;
}

}  // namespace mint::tracker
