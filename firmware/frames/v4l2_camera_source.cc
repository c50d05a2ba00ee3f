#include "firmware/frames/v4l2_camera_source.h"

#include <opencv2/videoio.hpp>

#include <chrono>
#include <filesystem>

namespace rapl::frames {
namespace {

class V4l2CameraSource : public FrameSource {
 public:
  V4l2CameraSource(std::string device, cv::VideoCapture cap) : device_(std::move(device)), cap_(std::move(cap)) {}

  SourceStatus next(CapturedFrame* out) override {
    bool ok = false;
    try {
      ok = cap_.read(out->image) && !out->image.empty();
    } catch (const cv::Exception& e) {
      return fail(std::string("driver error: ") + e.what());
    }
    if (!ok) return fail("read failed (camera unplugged or driver error)");
    const auto now = std::chrono::steady_clock::now();
    if (index_ == 0) start_ = now;
    out->index = index_++;
    out->timestamp_s = std::chrono::duration<double>(now - start_).count();
    return SourceStatus::kOk;
  }

  const std::string& error() const override { return error_; }

  std::string describe() const override {
    return "camera " + device_ + " (V4L2, " + std::to_string(static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH))) +
           "x" + std::to_string(static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT))) + ")";
  }

 private:
  SourceStatus fail(const std::string& what) {
    error_ = device_ + ": frame " + std::to_string(index_) + ": " + what;
    return SourceStatus::kError;
  }

  std::string device_;
  cv::VideoCapture cap_;
  std::int64_t index_ = 0;
  std::chrono::steady_clock::time_point start_{};
  std::string error_;
};

}  // namespace

std::unique_ptr<FrameSource> open_v4l2_camera(const std::string& device, const CameraOptions& options,
                                              std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(device, ec);
  if (!fs::exists(st)) {
    *error = device + ": no such device (is the camera connected? ls /dev/video*)";
    return nullptr;
  }
  if (!fs::is_character_file(st)) {
    *error = device + ": not a character device (a V4L2 camera is /dev/videoN)";
    return nullptr;
  }
  cv::VideoCapture cap;
  try {
    cap.open(device, cv::CAP_V4L2);
  } catch (const cv::Exception& e) {
    *error = device + ": cannot open with OpenCV's V4L2 backend: " + e.what();
    return nullptr;
  }
  if (!cap.isOpened()) {
    *error = device + ": cannot open with OpenCV's V4L2 backend (not a capture device, busy, or no permission)";
    return nullptr;
  }
  if (options.width_px > 0) cap.set(cv::CAP_PROP_FRAME_WIDTH, options.width_px);
  if (options.height_px > 0) cap.set(cv::CAP_PROP_FRAME_HEIGHT, options.height_px);
  if (options.fps > 0) cap.set(cv::CAP_PROP_FPS, options.fps);
  return std::make_unique<V4l2CameraSource>(device, std::move(cap));
}

}  // namespace rapl::frames
