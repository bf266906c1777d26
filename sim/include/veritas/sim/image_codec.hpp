#pragma once
// PNG and JPEG in and out of the vision filters (8-bit BGR, OpenCV's order), with the size checked
// from the file's header before anything is decoded (a small file can claim a huge image).
#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace veritas::sim {

struct ImageLimits {
  int max_side_px = 8192;
  std::size_t max_pixels = 16u << 20;  ///< 16 Mpx: 48 MB as 8-bit BGR
};

/// A body that is no image (`NotAnImage`) or one over the limits (`TooLarge`).
class ImageError : public std::invalid_argument {
 public:
  enum class Kind { NotAnImage, TooLarge };
  ImageError(Kind kind, const std::string& message) : std::invalid_argument(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// The width and height a PNG's IHDR or a JPEG's SOF marker states; throws ImageError(NotAnImage)
/// for anything else (GIF, text, a truncated header).
cv::Size image_header_size(std::string_view bytes);

/// Decodes a PNG or JPEG (grey, colour or with alpha; 8 or 16 bits) to CV_8UC3 BGR (alpha dropped).
/// Throws ImageError.
cv::Mat decode_image(std::string_view bytes, const ImageLimits& limits = {});

/// CV_8UC3 BGR as PNG bytes.
std::string encode_png(const cv::Mat& bgr);

}  // namespace veritas::sim
