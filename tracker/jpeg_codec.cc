#include "tracker/jpeg_codec.hpp"

#include <csetjmp>
#include <cstdio>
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

// A destination manager writing into a vector that keeps its capacity.
struct VectorDest {
  jpeg_destination_mgr mgr;
  std::vector<std::uint8_t>* out;
};

void dest_init(j_compress_ptr info) {
  auto* d = reinterpret_cast<VectorDest*>(info->dest);
  if (d->out->size() < 4096) d->out->resize(4096);
  d->out->resize(d->out->capacity());
  d->mgr.next_output_byte = d->out->data();
  d->mgr.free_in_buffer = d->out->size();
}

boolean dest_grow(j_compress_ptr info) {
  auto* d = reinterpret_cast<VectorDest*>(info->dest);
  const size_t used = d->out->size();  // the whole buffer was handed out
  d->out->resize(used * 2);
  d->mgr.next_output_byte = d->out->data() + used;
  d->mgr.free_in_buffer = d->out->size() - used;
  return TRUE;
}

void dest_term(j_compress_ptr info) {
  auto* d = reinterpret_cast<VectorDest*>(info->dest);
  d->out->resize(d->out->size() - d->mgr.free_in_buffer);
}

}  // namespace

// libjpeg's state lives on the heap, made before any setjmp and never
// reassigned after it: a longjmp back leaves no local object indeterminate
// and skips no destructor. After an error the object is aborted (reusable).
struct JpegCodec::State {
  jpeg_compress_struct enc{};
  jpeg_decompress_struct dec{};
  ErrorJump enc_err{}, dec_err{};
  VectorDest dest{};
  std::vector<std::uint8_t> bytes;
  int quality = -1, components = -1;  // what enc's tables were set for
  std::vector<JSAMPROW> rows;
};

JpegCodec::JpegCodec() : st_(std::make_unique<State>()) {
  State& s = *st_;
  s.enc.err = jpeg_std_error(&s.enc_err.manager);
  s.enc_err.manager.error_exit = jump_on_error;
  s.dec.err = jpeg_std_error(&s.dec_err.manager);
  s.dec_err.manager.error_exit = jump_on_error;
  s.dec_err.manager.emit_message = silence_warnings;
  if (setjmp(s.enc_err.back)) throw JpegError(std::string("JPEG codec: ") + s.enc_err.message);
  jpeg_create_compress(&s.enc);
  if (setjmp(s.dec_err.back)) {
    jpeg_destroy_compress(&s.enc);
    throw JpegError(std::string("JPEG codec: ") + s.dec_err.message);
  }
  jpeg_create_decompress(&s.dec);
  s.dest.mgr.init_destination = dest_init;
  s.dest.mgr.empty_output_buffer = dest_grow;
  s.dest.mgr.term_destination = dest_term;
  s.dest.out = &s.bytes;
}

JpegCodec::~JpegCodec() {
  jpeg_destroy_compress(&st_->enc);
  jpeg_destroy_decompress(&st_->dec);
}

const std::vector<std::uint8_t>& JpegCodec::encode(const cv::Mat& image, int quality) {
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1))
    throw JpegError("encode_jpeg: wants a non-empty 8-bit BGR or gray image");
  if (quality < 1 || quality > 100) throw JpegError("encode_jpeg: quality " + std::to_string(quality) + " not 1..100");
  State& s = *st_;
  s.rows.resize(static_cast<size_t>(image.rows));
  for (int j = 0; j < image.rows; ++j) s.rows[static_cast<size_t>(j)] = const_cast<JSAMPROW>(image.ptr<uchar>(j));
  if (setjmp(s.enc_err.back)) {
    jpeg_abort_compress(&s.enc);
    s.quality = -1;
    throw JpegError(std::string("encode_jpeg: ") + s.enc_err.message);
  }
  s.enc.dest = &s.dest.mgr;
  s.enc.image_width = static_cast<JDIMENSION>(image.cols);
  s.enc.image_height = static_cast<JDIMENSION>(image.rows);
  if (s.quality != quality || s.components != image.channels()) {
    s.enc.input_components = image.channels();
    s.enc.in_color_space = image.channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
    jpeg_set_defaults(&s.enc);
    jpeg_set_quality(&s.enc, quality, TRUE);  // baseline tables, as OpenCV
    s.quality = quality, s.components = image.channels();
  }
  jpeg_start_compress(&s.enc, TRUE);
  while (s.enc.next_scanline < s.enc.image_height)
    jpeg_write_scanlines(&s.enc, &s.rows[s.enc.next_scanline], s.enc.image_height - s.enc.next_scanline);
  jpeg_finish_compress(&s.enc);
  return s.bytes;
}

cv::Size JpegCodec::size_of(const std::uint8_t* data, size_t size) {
  State& s = *st_;
  if (setjmp(s.dec_err.back)) {
    jpeg_abort_decompress(&s.dec);
    throw JpegError(std::string("decode_jpeg: ") + s.dec_err.message);
  }
  jpeg_mem_src(&s.dec, data, static_cast<unsigned long>(size));
  jpeg_read_header(&s.dec, TRUE);
  const cv::Size picture(static_cast<int>(s.dec.image_width), static_cast<int>(s.dec.image_height));
  jpeg_abort_decompress(&s.dec);
  return picture;
}

void JpegCodec::decode_rows(const std::uint8_t* data, size_t size, int first_row, cv::Mat& out) {
  State& s = *st_;
  if (setjmp(s.dec_err.back)) {
    jpeg_abort_decompress(&s.dec);
    throw JpegError(std::string("decode_jpeg: ") + s.dec_err.message);
  }
  jpeg_mem_src(&s.dec, data, static_cast<unsigned long>(size));
  jpeg_read_header(&s.dec, TRUE);
  s.dec.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&s.dec);
  if (out.type() != CV_8UC3 || out.cols != static_cast<int>(s.dec.output_width) || first_row < 0 ||
      first_row + out.rows > static_cast<int>(s.dec.output_height)) {
    jpeg_abort_decompress(&s.dec);
    throw JpegError("decode_jpeg: rows " + std::to_string(first_row) + ".." + std::to_string(first_row + out.rows) +
                    " x " + std::to_string(out.cols) + " are not in the " + std::to_string(s.dec.output_width) + "x" +
                    std::to_string(s.dec.output_height) + " picture");
  }
  if (first_row > 0) jpeg_skip_scanlines(&s.dec, static_cast<JDIMENSION>(first_row));
  const JDIMENSION end = static_cast<JDIMENSION>(first_row + out.rows);
  while (s.dec.output_scanline < end) {
    JSAMPROW row = out.ptr<std::uint8_t>(static_cast<int>(s.dec.output_scanline) - first_row);
    jpeg_read_scanlines(&s.dec, &row, 1);
  }
  // Rows below are not wanted: finishing would decode them.
  if (s.dec.output_scanline < s.dec.output_height)
    jpeg_abort_decompress(&s.dec);
  else
    jpeg_finish_decompress(&s.dec);
}

std::vector<std::uint8_t> encode_jpeg(const cv::Mat& image, int quality) {
  JpegCodec codec;
  return codec.encode(image, quality);
}

cv::Mat decode_jpeg_bgr(const std::vector<std::uint8_t>& jpeg) {
  JpegCodec codec;
  cv::Mat out(codec.size_of(jpeg.data(), jpeg.size()), CV_8UC3);
  codec.decode_rows(jpeg.data(), jpeg.size(), 0, out);
  return out;
}

}  // namespace mint::tracker
