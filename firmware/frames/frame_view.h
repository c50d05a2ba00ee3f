#pragma once
/// @file
/// A borrowed view of one 8-bit camera image: what a FrameSource produces and what the reward
/// pipeline (firmware/reward) consumes. No OpenCV here, so the reward core stays cv::Mat-free.
///
///   rapl::frames::FrameView v{pixels, 640, 480, 3, 640 * 3, rapl::frames::PixelOrder::kBgr};
#include <cstddef>
#include <cstdint>

namespace rapl::frames {

/// Channel order of a 3- or 4-channel image (ignored for 1 and 2 channels). OpenCV decodes to BGR.
enum class PixelOrder : std::uint8_t { kBgr = 0, kRgb = 1 };

/// Interleaved image, row-major: pixel (x, y) channel c is data[y * stride_bytes + x * channels + c].
/// The memory is owned by whoever made the view and must outlive its use.
struct FrameView {
  const std::uint8_t* data = nullptr;
  int width = 0;                       ///< pixels
  int height = 0;                      ///< pixels
  int channels = 0;                    ///< values per pixel
  std::size_t stride_bytes = 0;        ///< bytes from one row start to the next, >= width * channels * element_bytes
  PixelOrder order = PixelOrder::kBgr;
  int element_bytes = 1;               ///< bytes per channel value; the reward pipeline accepts 1 (8-bit) only
};

}  // namespace rapl::frames
