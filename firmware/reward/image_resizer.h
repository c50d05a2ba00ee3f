#pragma once
/// @file
/// Resizes 8-bit interleaved images to a fixed output size without allocating: OpenCV's
/// cv::resize allocates on every call (two heap allocations per call for INTER_LINEAR and
/// INTER_AREA with OpenCV 4.6, measured with tests/support/allocation_guard.h), so the runtime has
/// its own. Both methods follow OpenCV's 8-bit algorithms and agree with cv::resize within ±1 LSB
/// (tests/firmware/reward/image_resizer_test.cc checks every pixel on many sizes):
///   - kBilinear = INTER_LINEAR: half-pixel centres, 11-bit fixed-point weights (OpenCV's
///     INTER_RESIZE_COEF_BITS), edge pixels replicated, the vertical rounding of OpenCV's SIMD
///     path (its scalar tail of a row rounds differently, by ≤ 1); exactly 2x2 as a block average.
///   - kArea = INTER_AREA: for shrinking in both axes the exact pixel-area average (OpenCV's
///     computeResizeAreaTab weights, float accumulation, vertical pass first, round to nearest;
///     integer ratios as OpenCV's resizeAreaFast block sums); otherwise OpenCV's "area-mode"
///     bilinear weights.
/// Init allocates the tables and row buffers once for sources up to max_src_width x
/// max_src_height; resize() rebuilds the tables (into those buffers) only when the source size
/// changes.
///
/// Usage:
///   rapl::reward::ImageResizer r;
///   if (!r.init(112, 112, 3, rapl::artifact::ResizeMethod::kArea, 4096, 4096, &err)) ...;
///   r.resize(src, 640, 480, 640 * 3, dst);   // dst: 112 * 112 * 3 bytes
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "shared/artifact/format.h"

namespace rapl::reward {

class ImageResizer {
 public:
  /// Init phase (allocates). @return false with *error set for sizes < 1, channels outside 1..4
  /// or an unknown method.
  bool init(int dst_width, int dst_height, int channels, artifact::ResizeMethod method, int max_src_width,
            int max_src_height, std::string* error);

  /// Run phase, no allocation. Writes dst_height rows of dst_width * channels bytes, contiguous.
  /// @pre init() succeeded; 1 <= src_width <= max_src_width, 1 <= src_height <= max_src_height;
  ///      src_stride >= src_width * channels.
  void resize(const std::uint8_t* src, int src_width, int src_height, std::size_t src_stride, std::uint8_t* dst);

  int dst_width() const { return dst_w_; }
  int dst_height() const { return dst_h_; }
  int channels() const { return cn_; }
  int max_src_width() const { return max_src_w_; }
  int max_src_height() const { return max_src_h_; }

 private:
  struct AreaWeight {
    int di;  // destination index (pixel)
    int si;  // source index (pixel)
    float alpha;
  };
  void prepare(int src_w, int src_h);
  void resize_linear(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst);
  void resize_area(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst);
  void resize_area_fast(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst);
  const std::int32_t* horizontal_row(const std::uint8_t* src, std::size_t stride, int sy);

  int dst_w_ = 0, dst_h_ = 0, cn_ = 0, max_src_w_ = 0, max_src_h_ = 0;
  artifact::ResizeMethod method_ = artifact::ResizeMethod::kBilinear;
  int src_w_ = -1, src_h_ = -1;  // size the tables were built for
  bool area_ = false;            // true: area average; false: bilinear weights (possibly area-mode)
  int fast_x_ = 0, fast_y_ = 0;  // > 0: integer-ratio block average (OpenCV's resizeAreaFast)
  // Bilinear: source pixel and two 11-bit weights per destination column / row.
  std::vector<int> xofs_, yofs_;
  std::vector<std::int16_t> xalpha_, ybeta_;
  std::vector<std::int32_t> rows_;  // two horizontally filtered rows, dst_w * cn each
  int row_src_[2] = {-1, -1};       // which source row each holds
  // Area: OpenCV's DecimateAlpha tables (at most 2 entries per source pixel) and float rows.
  std::vector<AreaWeight> xtab_, ytab_;
  int xtab_size_ = 0, ytab_size_ = 0;
  std::vector<float> buf_;  // dst_w * cn: one destination row
  std::vector<float> col_;  // max_src_w * cn: the vertically weighted source row
};

}  // namespace rapl::reward
