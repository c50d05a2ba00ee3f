#include "firmware/reward/image_resizer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace rapl::reward {
namespace {

constexpr int kCoefBits = 11;  // OpenCV's INTER_RESIZE_COEF_BITS
constexpr int kCoefScale = 1 << kCoefBits;

// cv::saturate_cast<short>(float): round to nearest even, then saturate.
std::int16_t to_coef(float v) {
  const long r = std::lrint(v);
  return static_cast<std::int16_t>(std::clamp<long>(r, -32768, 32767));
}

// OpenCV's resize() bilinear coefficient loop for one axis (ksize 2), including its area-mode
// variant, its clamping at the borders and its float arithmetic.
void bilinear_axis(int src, int dst, bool area_mode, int* ofs, std::int16_t* alpha) {
  const double inv_scale = static_cast<double>(dst) / src;
  const double scale = 1.0 / inv_scale;
  for (int d = 0; d < dst; ++d) {
    float f;
    int s;
    if (!area_mode) {
      f = static_cast<float>((d + 0.5) * scale - 0.5);
      s = static_cast<int>(std::floor(f));
      f -= static_cast<float>(s);
    } else {
      s = static_cast<int>(std::floor(d * scale));
      f = static_cast<float>((d + 1) - (s + 1) * inv_scale);
      f = f <= 0 ? 0.f : f - std::floor(f);
    }
    if (s < 0) f = 0, s = 0;
    if (s >= src - 1) f = 0, s = src - 1;
    ofs[d] = s;
    alpha[2 * d] = to_coef((1.f - f) * kCoefScale);
    alpha[2 * d + 1] = to_coef(f * kCoefScale);
  }
}

// OpenCV's computeResizeAreaTab. @return the number of entries (<= 2 * src).
template <class W>
int area_table(int src, int dst, double scale, W* tab) {
  int k = 0;
  for (int d = 0; d < dst; ++d) {
    const double fs1 = d * scale;
    const double fs2 = fs1 + scale;
    const double cell = std::min(scale, src - fs1);
    int s1 = static_cast<int>(std::ceil(fs1)), s2 = static_cast<int>(std::floor(fs2));
    s2 = std::min(s2, src - 1);
    s1 = std::min(s1, s2);
    if (s1 - fs1 > 1e-3) tab[k++] = {d, s1 - 1, static_cast<float>((s1 - fs1) / cell)};
    for (int s = s1; s < s2; ++s) tab[k++] = {d, s, static_cast<float>(1.0 / cell)};
    if (fs2 - s2 > 1e-3) tab[k++] = {d, s2, static_cast<float>(std::min(std::min(fs2 - s2, 1.), cell) / cell)};
  }
  return k;
}

std::uint8_t round_to_u8(float v) {
  const long r = std::lrint(v);  // cv::saturate_cast<uchar>(float)
  return static_cast<std::uint8_t>(std::clamp<long>(r, 0, 255));
}

// One (vertically combined) row through the horizontal area weights into buf.
template <int kCn, class W>
void area_row(const float* s, const W* tab, int n, float* buf) {
  for (int k = 0; k < n; ++k) {
    const int sxn = tab[k].si * kCn, dxn = tab[k].di * kCn;
    const float alpha = tab[k].alpha;
    for (int c = 0; c < kCn; ++c) buf[dxn + c] += s[sxn + c] * alpha;
  }
}

// One source row through the horizontal bilinear weights (11-bit fixed point).
template <int kCn>
void linear_row(const std::uint8_t* s, const int* xofs, const std::int16_t* alpha, int dst_w, int src_w, std::int32_t* out) {
  for (int dx = 0; dx < dst_w; ++dx) {
    const int x0 = xofs[dx] * kCn;
    const int x1 = std::min(xofs[dx] + 1, src_w - 1) * kCn;
    const std::int32_t a0 = alpha[2 * dx], a1 = alpha[2 * dx + 1];
    for (int c = 0; c < kCn; ++c) out[dx * kCn + c] = s[x0 + c] * a0 + s[x1 + c] * a1;
  }
}

}  // namespace

bool ImageResizer::init(int dst_width, int dst_height, int channels, artifact::ResizeMethod method, int max_src_width,
                        int max_src_height, std::string* error) {
  if (dst_width < 1 || dst_height < 1 || max_src_width < 1 || max_src_height < 1) {
    *error = "resize: sizes must be >= 1";
    return false;
  }
  if (channels < 1 || channels > 4) {
    *error = "resize: channels must be 1..4, not " + std::to_string(channels);
    return false;
  }
  if (method != artifact::ResizeMethod::kBilinear && method != artifact::ResizeMethod::kArea) {
    *error = "resize: unknown method " + std::to_string(static_cast<unsigned>(method));
    return false;
  }
  dst_w_ = dst_width;
  dst_h_ = dst_height;
  cn_ = channels;
  method_ = method;
  max_src_w_ = max_src_width;
  max_src_h_ = max_src_height;
  const std::size_t row = static_cast<std::size_t>(dst_w_) * cn_;
  xofs_.assign(dst_w_, 0);
  yofs_.assign(dst_h_, 0);
  xalpha_.assign(2 * static_cast<std::size_t>(dst_w_), 0);
  ybeta_.assign(2 * static_cast<std::size_t>(dst_h_), 0);
  rows_.assign(2 * row, 0);
  if (method_ == artifact::ResizeMethod::kArea) {
    xtab_.assign(2 * static_cast<std::size_t>(max_src_w_) + 2, AreaWeight{});
    ytab_.assign(2 * static_cast<std::size_t>(max_src_h_) + 2, AreaWeight{});
    buf_.assign(row, 0.f);
    col_.assign(static_cast<std::size_t>(max_src_w_) * cn_, 0.f);
  }
  src_w_ = src_h_ = -1;
  return true;
}

void ImageResizer::prepare(int src_w, int src_h) {
  if (src_w == src_w_ && src_h == src_h_) return;
  src_w_ = src_w;
  src_h_ = src_h;
  row_src_[0] = row_src_[1] = -1;
  const double scale_x = 1.0 / (static_cast<double>(dst_w_) / src_w);
  const double scale_y = 1.0 / (static_cast<double>(dst_h_) / src_h);
  // True area averaging only when shrinking in both axes; OpenCV emulates the rest bilinearly.
  area_ = method_ == artifact::ResizeMethod::kArea && scale_x >= 1 && scale_y >= 1;
  // Integer ratios in both axes take OpenCV's resizeAreaFast (block sums); INTER_LINEAR at
  // exactly 2x2 does too (OpenCV switches to it).
  const int ix = static_cast<int>(std::lround(scale_x)), iy = static_cast<int>(std::lround(scale_y));
  const bool integer_ratio = std::abs(scale_x - ix) < std::numeric_limits<double>::epsilon() &&
                             std::abs(scale_y - iy) < std::numeric_limits<double>::epsilon();
  fast_x_ = fast_y_ = 0;
  if (integer_ratio && ((area_) || (ix == 2 && iy == 2))) {
    fast_x_ = ix;
    fast_y_ = iy;
  } else if (area_) {
    xtab_size_ = area_table(src_w, dst_w_, scale_x, xtab_.data());
    ytab_size_ = area_table(src_h, dst_h_, scale_y, ytab_.data());
  } else {
    const bool area_mode = method_ == artifact::ResizeMethod::kArea;
    bilinear_axis(src_w, dst_w_, area_mode, xofs_.data(), xalpha_.data());
    bilinear_axis(src_h, dst_h_, area_mode, yofs_.data(), ybeta_.data());
  }
}

void ImageResizer::resize(const std::uint8_t* src, int src_width, int src_height, std::size_t src_stride,
                          std::uint8_t* dst) {
  const std::size_t row = static_cast<std::size_t>(dst_w_) * cn_;
  if (src_width == dst_w_ && src_height == dst_h_) {  // cv::resize copies too
    for (int y = 0; y < dst_h_; ++y) std::memcpy(dst + y * row, src + y * src_stride, row);
    return;
  }
  prepare(src_width, src_height);
  if (fast_x_ > 0) {
    resize_area_fast(src, src_stride, dst);
  } else if (area_) {
    resize_area(src, src_stride, dst);
  } else {
    resize_linear(src, src_stride, dst);
  }
}

const std::int32_t* ImageResizer::horizontal_row(const std::uint8_t* src, std::size_t stride, int sy) {
  const std::size_t row = static_cast<std::size_t>(dst_w_) * cn_;
  for (int k = 0; k < 2; ++k)
    if (row_src_[k] == sy) return rows_.data() + k * row;
  // Replace the row the next destination row will not need (the lower source index).
  const int k = row_src_[0] < row_src_[1] ? 0 : 1;
  std::int32_t* out = rows_.data() + k * row;
  const std::uint8_t* s = src + static_cast<std::size_t>(sy) * stride;
  switch (cn_) {
    case 1: linear_row<1>(s, xofs_.data(), xalpha_.data(), dst_w_, src_w_, out); break;
    case 3: linear_row<3>(s, xofs_.data(), xalpha_.data(), dst_w_, src_w_, out); break;
    case 4: linear_row<4>(s, xofs_.data(), xalpha_.data(), dst_w_, src_w_, out); break;
    default: linear_row<2>(s, xofs_.data(), xalpha_.data(), dst_w_, src_w_, out); break;
  }
  row_src_[k] = sy;
  return out;
}

void ImageResizer::resize_linear(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst) {
  const std::size_t row = static_cast<std::size_t>(dst_w_) * cn_;
  constexpr int kShift = 2 * kCoefBits;  // OpenCV's FixedPtCast<int, uchar, 22>
  row_src_[0] = row_src_[1] = -1;         // a new image: nothing cached
  for (int dy = 0; dy < dst_h_; ++dy) {
    const int sy0 = yofs_[dy];
    const int sy1 = std::min(sy0 + 1, src_h_ - 1);
    const std::int32_t* r0 = horizontal_row(src, stride, sy0);
    const std::int32_t* r1 = horizontal_row(src, stride, sy1);
    const std::int32_t b0 = ybeta_[2 * dy], b1 = ybeta_[2 * dy + 1];
    std::uint8_t* d = dst + dy * row;
    // OpenCV's vector path (VResizeLinearVec_32s8u, used for all but a row's last few bytes):
    // 16-bit high products of (row >> 4) and the weight, then (x + 2) >> 2. The scalar
    // FixedPtCast<int, uchar, 22> rounds (r0 b0 + r1 b1 + 2^21) >> 22, within 1 of this.
    static_assert(kShift == 22);
    for (std::size_t i = 0; i < row; ++i) {
      const std::int32_t x = (((r0[i] >> 4) * b0) >> 16) + (((r1[i] >> 4) * b1) >> 16);
      d[i] = static_cast<std::uint8_t>(std::clamp((x + 2) >> 2, 0, 255));
    }
  }
}

void ImageResizer::resize_area_fast(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst) {
  // OpenCV's ResizeAreaFast_Invoker: sum of each fast_x_ x fast_y_ block; 2x2 rounds (s + 2) >> 2
  // (its vector op), other blocks round s * (1 / area) to nearest.
  const int cn = cn_, bx = fast_x_, by = fast_y_;
  const float inv_area = 1.f / static_cast<float>(bx * by);
  for (int dy = 0; dy < dst_h_; ++dy) {
    std::uint8_t* d = dst + static_cast<std::size_t>(dy) * dst_w_ * cn;
    const std::uint8_t* s0 = src + static_cast<std::size_t>(dy) * by * stride;
    for (int dx = 0; dx < dst_w_; ++dx)
      for (int c = 0; c < cn; ++c) {
        int sum = 0;
        for (int j = 0; j < by; ++j)
          for (int i = 0; i < bx; ++i) sum += s0[j * stride + static_cast<std::size_t>(dx * bx + i) * cn + c];
        d[dx * cn + c] = bx == 2 && by == 2 ? static_cast<std::uint8_t>((sum + 2) >> 2)
                                            : round_to_u8(static_cast<float>(sum) * inv_area);
      }
  }
}

void ImageResizer::resize_area(const std::uint8_t* src, std::size_t stride, std::uint8_t* dst) {
  // OpenCV's ResizeArea_Invoker weights (computeResizeAreaTab), applied vertically first: per
  // destination row, the beta-weighted sum of its source rows (contiguous, vectorisable), then
  // the horizontal alpha weights on that one row. OpenCV sums horizontally first; the different
  // float order changes results only at rounding ties (the ±1 LSB of the test).
  const std::size_t row = static_cast<std::size_t>(dst_w_) * cn_;
  const std::size_t src_row = static_cast<std::size_t>(src_w_) * cn_;
  float* col = col_.data();
  int j = 0;
  for (int dy = 0; dy < dst_h_; ++dy) {
    const int j0 = j;
    while (j < ytab_size_ && ytab_[j].di == dy) ++j;
    std::uint8_t* d = dst + static_cast<std::size_t>(dy) * row;
    if (j == j0) {  // cannot happen for scale >= 1 (every cell covers a source row); stay defined
      std::fill(d, d + row, std::uint8_t{0});
      continue;
    }
    {
      const std::uint8_t* s = src + static_cast<std::size_t>(ytab_[j0].si) * stride;
      const float beta = ytab_[j0].alpha;
      for (std::size_t i = 0; i < src_row; ++i) col[i] = beta * static_cast<float>(s[i]);
    }
    for (int k = j0 + 1; k < j; ++k) {
      const std::uint8_t* s = src + static_cast<std::size_t>(ytab_[k].si) * stride;
      const float beta = ytab_[k].alpha;
      for (std::size_t i = 0; i < src_row; ++i) col[i] += beta * static_cast<float>(s[i]);
    }
    float* buf = buf_.data();
    std::fill(buf, buf + row, 0.f);
    switch (cn_) {  // the channel count as a constant lets the compiler unroll the inner loop
      case 1: area_row<1>(col, xtab_.data(), xtab_size_, buf); break;
      case 3: area_row<3>(col, xtab_.data(), xtab_size_, buf); break;
      case 4: area_row<4>(col, xtab_.data(), xtab_size_, buf); break;
      default: area_row<2>(col, xtab_.data(), xtab_size_, buf); break;
    }
    for (std::size_t i = 0; i < row; ++i) d[i] = round_to_u8(buf[i]);
  }
}

}  // namespace rapl::reward
