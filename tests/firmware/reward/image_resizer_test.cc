// ImageResizer against OpenCV's cv::resize (INTER_LINEAR, INTER_AREA): every pixel within ±1 LSB
// on random images of many sizes (shrinking, enlarging, integer and fractional ratios, mixed
// axes, 1-pixel images), channel counts 1, 3 and 4, and row strides wider than a row.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <vector>

#include "firmware/reward/image_resizer.h"
#include "shared/random/rng.h"

namespace rapl::reward {
namespace {

struct Diff {
  int max_abs = 0;
  double exact_fraction = 0;
};

Diff compare_with_opencv(int sw, int sh, int dw, int dh, int cn, artifact::ResizeMethod method, Rng& rng, bool smooth) {
  const std::size_t stride = static_cast<std::size_t>(sw) * cn + 5;  // padded rows
  std::vector<std::uint8_t> src(stride * sh);
  for (int y = 0; y < sh; ++y)
    for (int x = 0; x < sw * cn; ++x)
      src[y * stride + x] = smooth ? static_cast<std::uint8_t>((x * 7 + y * 3 + (rng.below(9))) % 256)
                                   : static_cast<std::uint8_t>(rng.below(256));
  ImageResizer r;
  std::string err;
  EXPECT_TRUE(r.init(dw, dh, cn, method, 1024, 1024, &err)) << err;
  std::vector<std::uint8_t> ours(static_cast<std::size_t>(dw) * dh * cn);
  r.resize(src.data(), sw, sh, stride, ours.data());
  cv::Mat s(sh, sw, CV_8UC(cn), src.data(), stride), d;
  cv::resize(s, d, cv::Size(dw, dh), 0, 0, method == artifact::ResizeMethod::kArea ? cv::INTER_AREA : cv::INTER_LINEAR);
  Diff out;
  std::size_t exact = 0;
  for (int y = 0; y < dh; ++y)
    for (int x = 0; x < dw * cn; ++x) {
      const int a = ours[static_cast<std::size_t>(y) * dw * cn + x], b = d.ptr<std::uint8_t>(y)[x];
      out.max_abs = std::max(out.max_abs, std::abs(a - b));
      exact += a == b;
    }
  out.exact_fraction = static_cast<double>(exact) / ours.size();
  return out;
}

TEST(ImageResizer, MatchesOpenCvWithinOneLsb) {
  Rng rng(5);
  double min_exact = 1;
  const int sizes[][4] = {
      {384, 384, 112, 112}, {640, 480, 112, 112}, {224, 224, 112, 112}, {336, 336, 112, 112}, {113, 97, 112, 112},
      {112, 112, 113, 111}, {50, 40, 112, 112},   {1, 1, 8, 8},         {7, 1, 3, 5},         {300, 20, 30, 60},
      {20, 300, 60, 30},    {1000, 3, 17, 2},     {64, 48, 32, 32},     {31, 33, 32, 32},     {2, 2, 1, 1},
  };
  for (auto method : {artifact::ResizeMethod::kBilinear, artifact::ResizeMethod::kArea})
    for (int cn : {1, 3, 4})
      for (const auto& sz : sizes)
        for (bool smooth : {false, true}) {
          const Diff d = compare_with_opencv(sz[0], sz[1], sz[2], sz[3], cn, method, rng, smooth);
          SCOPED_TRACE(::testing::Message() << (method == artifact::ResizeMethod::kArea ? "area " : "linear ") << sz[0]
                                            << "x" << sz[1] << " -> " << sz[2] << "x" << sz[3] << " cn " << cn);
          EXPECT_LE(d.max_abs, 1);
          // Within ±1 the filter is OpenCV's: most values are identical (the rest are rounding of
          // ties or OpenCV's scalar tails of short rows, which round differently from its SIMD body).
          if (sz[2] * cn >= 64) {
            EXPECT_GE(d.exact_fraction, 0.97);
            min_exact = std::min(min_exact, d.exact_fraction);
          }
        }
  std::printf("smallest fraction of values identical to cv::resize (rows >= 64 bytes): %.4f\n", min_exact);
}

TEST(ImageResizer, RandomSizes) {
  Rng rng(6);
  int worst = 0;
  for (int i = 0; i < 120; ++i) {
    const int sw = 1 + static_cast<int>(rng.below(500)), sh = 1 + static_cast<int>(rng.below(400));
    const int dw = 1 + static_cast<int>(rng.below(150)), dh = 1 + static_cast<int>(rng.below(150));
    const auto method = rng.bernoulli(0.5) ? artifact::ResizeMethod::kArea : artifact::ResizeMethod::kBilinear;
    const int cn = rng.bernoulli(0.5) ? 3 : 1;
    const Diff d = compare_with_opencv(sw, sh, dw, dh, cn, method, rng, false);
    EXPECT_LE(d.max_abs, 1) << sw << "x" << sh << " -> " << dw << "x" << dh << " cn " << cn << " area "
                            << (method == artifact::ResizeMethod::kArea);
    worst = std::max(worst, d.max_abs);
  }
  std::printf("worst |ours - cv::resize| over 120 random cases: %d\n", worst);
}

TEST(ImageResizer, SameSizeIsACopyAndSizeChangesRebuildTables) {
  ImageResizer r;
  std::string err;
  ASSERT_TRUE(r.init(4, 3, 1, artifact::ResizeMethod::kBilinear, 64, 64, &err));
  std::vector<std::uint8_t> src(3 * 10), dst(12);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<std::uint8_t>(i * 5);
  r.resize(src.data(), 4, 3, 10, dst.data());
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_EQ(dst[y * 4 + x], src[y * 10 + x]);
  // A constant image stays constant at any size.
  std::vector<std::uint8_t> flat(40 * 30, 77);
  r.resize(flat.data(), 40, 30, 40, dst.data());
  for (auto v : dst) EXPECT_EQ(v, 77);
}

TEST(ImageResizer, RejectsBadInit) {
  ImageResizer r;
  std::string err;
  EXPECT_FALSE(r.init(0, 3, 1, artifact::ResizeMethod::kBilinear, 64, 64, &err));
  EXPECT_FALSE(r.init(4, 3, 5, artifact::ResizeMethod::kBilinear, 64, 64, &err));
  EXPECT_NE(err.find("channels"), std::string::npos);
  EXPECT_FALSE(r.init(4, 3, 3, static_cast<artifact::ResizeMethod>(9), 64, 64, &err));
}

}  // namespace
}  // namespace rapl::reward
