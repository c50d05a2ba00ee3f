#pragma once
// Helpers of the trainer/graph tests: fixture path, test images, NHWC <-> NCHW, agreement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace rapl::graph::test_util {

inline std::filesystem::path resnet18_fixture() {
  return std::filesystem::path(RAPL_SOURCE_DIR) / ".." / "shared" / "fixtures" / "resnet18-features.onnx";
}

/// How far `got` is from `want`: relative L2 error, max abs error, and max abs error relative to
/// the largest |want|.
struct Agreement {
  double rel_l2 = 0, max_abs = 0, max_rel = 0;
};
inline Agreement agreement(std::span<const float> got, std::span<const float> want) {
  Agreement a;
  double diff2 = 0, norm2 = 0, peak = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const double d = static_cast<double>(got[i]) - want[i];
    diff2 += d * d;
    norm2 += static_cast<double>(want[i]) * want[i];
    a.max_abs = std::max(a.max_abs, std::abs(d));
    peak = std::max(peak, std::abs(static_cast<double>(want[i])));
  }
  a.rel_l2 = std::sqrt(diff2 / std::max(norm2, 1e-300));
  a.max_rel = a.max_abs / std::max(peak, 1e-300);
  return a;
}
inline std::ostream& operator<<(std::ostream& os, const Agreement& a) {
  return os << "rel L2 " << a.rel_l2 << ", max abs " << a.max_abs << ", max abs / max |ref| " << a.max_rel;
}

/// A "real-looking" frame: lit gradient background, coloured shapes, blur and sensor noise.
inline cv::Mat scene_frame(int h, int w, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat f(h, w, CV_8UC3);
  const cv::Vec3f a(rng.uniform(40, 200), rng.uniform(40, 200), rng.uniform(40, 200));
  const cv::Vec3f b(rng.uniform(40, 200), rng.uniform(40, 200), rng.uniform(40, 200));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float t = (static_cast<float>(x) / w + static_cast<float>(y) / h) / 2;
      const cv::Vec3f c = a * (1 - t) + b * t;
      f.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                                        cv::saturate_cast<uchar>(c[2]));
    }
  for (int i = 0; i < 6; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    const cv::Point p(rng.uniform(0, w), rng.uniform(0, h));
    if (i % 2) cv::circle(f, p, rng.uniform(4, h / 4 + 5), colour, cv::FILLED, cv::LINE_AA);
    else cv::rectangle(f, cv::Rect(p.x, p.y, rng.uniform(5, w / 2), rng.uniform(5, h / 2)), colour, cv::FILLED);
  }
  cv::GaussianBlur(f, f, cv::Size(3, 3), 0.8);
  cv::Mat noise(h, w, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  cv::add(f, noise, f);
  return f;
}

/// Uniformly random pixels.
inline cv::Mat noise_frame(int h, int w, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat f(h, w, CV_8UC3);
  rng.fill(f, cv::RNG::UNIFORM, 0, 256);
  return f;
}

/// Standard-normal HWC values (a random real-valued input tensor).
inline std::vector<float> random_input(std::size_t n, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> d(0.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = d(gen);
  return v;
}

/// HWC -> a 1 x C x H x W OpenCV blob.
inline cv::Mat nchw_blob(std::span<const float> hwc, int h, int w, int c) {
  const int sizes[4] = {1, c, h, w};
  cv::Mat blob(4, sizes, CV_32F);
  float* dst = blob.ptr<float>();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) dst[(static_cast<std::size_t>(k) * h + y) * w + x] = hwc[(static_cast<std::size_t>(y) * w + x) * c + k];
  return blob;
}

}  // namespace rapl::graph::test_util
