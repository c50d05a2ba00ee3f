#include "firmware/frames/image_folder_source.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

namespace rapl::frames {
namespace {

namespace fs = std::filesystem;

bool is_image_name(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm",
                                            ".pnm", ".tif", ".tiff", ".webp"};
  for (const char* e : kExtensions)
    if (ext == e) return true;
  return false;
}

class ImageFolderSource : public FrameSource {
 public:
  ImageFolderSource(std::string dir, std::vector<fs::path> files, double fps)
      : dir_(std::move(dir)), files_(std::move(files)), fps_(fps) {}

  SourceStatus next(CapturedFrame* out) override {
    if (failed_ || index_ >= files_.size()) return failed_ ? SourceStatus::kError : SourceStatus::kEndOfStream;
    const fs::path& file = files_[index_];
    cv::Mat img;
    try {
      img = cv::imread(file.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      return fail(file, std::string("decoder error: ") + e.what());
    }
    if (img.empty()) return fail(file, "cannot decode image (corrupt or unsupported format)");
    out->image = std::move(img);
    out->index = static_cast<std::int64_t>(index_);
    out->timestamp_s = fps_ > 0 ? static_cast<double>(index_) / fps_ : -1.0;
    ++index_;
    return SourceStatus::kOk;
  }

  const std::string& error() const override { return error_; }

  std::string describe() const override {
    return "images " + dir_ + " (" + std::to_string(files_.size()) + " files, " + files_.front().filename().string() +
           " .. " + files_.back().filename().string() + ")";
  }

 private:
  SourceStatus fail(const fs::path& file, const std::string& what) {
    failed_ = true;
    error_ = file.string() + " (frame " + std::to_string(index_) + "): " + what;
    return SourceStatus::kError;
  }

  std::string dir_;
  std::vector<fs::path> files_;
  double fps_;
  std::size_t index_ = 0;
  bool failed_ = false;
  std::string error_;
};

}  // namespace

std::unique_ptr<FrameSource> open_image_folder(const std::string& dir, double fps, std::string* error) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    *error = dir + ": no such folder";
    return nullptr;
  }
  if (!fs::is_directory(dir, ec)) {
    *error = dir + ": not a folder (use --video for a video file)";
    return nullptr;
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && is_image_name(it->path())) files.push_back(it->path());
  if (ec) {
    *error = dir + ": cannot list folder: " + ec.message();
    return nullptr;
  }
  if (files.empty()) {
    *error = dir + ": no image files (.png, .jpg, .bmp, .ppm, .tif, .webp) in the folder";
    return nullptr;
  }
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename().string() < b.filename().string(); });
  return std::make_unique<ImageFolderSource>(dir, std::move(files), fps);
}

}  // namespace rapl::frames
