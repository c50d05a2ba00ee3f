#include "firmware/frames/video_file_source.h"

#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>

namespace rapl::frames {
namespace {

class VideoFileSource : public FrameSource {
 public:
  VideoFileSource(std::string path, cv::VideoCapture cap) : path_(std::move(path)), cap_(std::move(cap)) {
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    frame_count_ = (std::isfinite(n) && n > 0) ? static_cast<std::int64_t>(n) : -1;
    width_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
  }

  SourceStatus next(CapturedFrame* out) override {
    if (done_) return SourceStatus::kEndOfStream;
    bool ok = false;
    try {
      ok = cap_.read(out->image) && !out->image.empty();
    } catch (const cv::Exception& e) {
      return fail("frame " + std::to_string(index_) + ": decoder error: " + e.what());
    }
    if (!ok) {
      done_ = true;
      // The container announced more frames than could be decoded: a truncated or corrupt file.
      if (frame_count_ > 0 && index_ < frame_count_)
        return fail("frame " + std::to_string(index_) + " of " + std::to_string(frame_count_) +
                    " could not be decoded (truncated or corrupt video)");
      if (index_ == 0) return fail("no decodable frame (corrupt video?)");
      return SourceStatus::kEndOfStream;
    }
    if (out->image.depth() != CV_8U)
      return fail("frame " + std::to_string(index_) + " is not 8-bit (OpenCV depth " +
                  std::to_string(out->image.depth()) + ")");
    out->index = index_;
    out->timestamp_s = fps_ > 0 ? static_cast<double>(index_) / fps_ : cap_.get(cv::CAP_PROP_POS_MSEC) * 1e-3;
    ++index_;
    return SourceStatus::kOk;
  }

  const std::string& error() const override { return error_; }

  std::string describe() const override {
    std::string s = "video " + path_ + " (";
    s += frame_count_ > 0 ? std::to_string(frame_count_) + " frames, " : std::string("unknown length, ");
    s += std::to_string(static_cast<int>(std::lround(fps_))) + " fps, " + std::to_string(width_) + "x" +
         std::to_string(height_) + ")";
    return s;
  }

 private:
  SourceStatus fail(const std::string& what) {
    done_ = true;
    error_ = path_ + ": " + what;
    return SourceStatus::kError;
  }

  std::string path_;
  cv::VideoCapture cap_;
  double fps_ = 0;
  std::int64_t frame_count_ = -1;
  int width_ = 0, height_ = 0;
  std::int64_t index_ = 0;
  bool done_ = false;
  std::string error_;
};

}  // namespace

std::unique_ptr<FrameSource> open_video_file(const std::string& path, std::string* error) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    *error = path + ": no such file";
    return nullptr;
  }
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a folder, not a video file (use --images for a folder of images)";
    return nullptr;
  }
  cv::VideoCapture cap;
  try {
    cap.open(path, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    *error = path + ": cannot open video: " + e.what();
    return nullptr;
  }
  if (!cap.isOpened()) {
    *error = path + ": cannot decode video (corrupt or unsupported codec)";
    return nullptr;
  }
  return std::make_unique<VideoFileSource>(path, std::move(cap));
}

}  // namespace rapl::frames
