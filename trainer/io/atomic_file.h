#pragma once
/// @file
/// Writing user-visible files and folders without ever leaving a half-written one in place:
/// everything is written under a temporary sibling name and renamed over the target at the end.
#include <filesystem>
#include <string>
#include <string_view>

namespace rapl::io {

/// A unique temporary sibling of `target` (same folder, so the final rename is atomic):
/// ".<name>.tmp-<pid>-<counter><extension>". The extension is kept so that writers that pick a
/// format from it (cv::imwrite) still work. A trailing slash ("out/") names the folder "out".
std::filesystem::path temp_sibling(const std::filesystem::path& target);

/// Writes `bytes` to `target` atomically (temp file, flush + fsync, rename).
/// @throws std::runtime_error naming the file on any failure; `target` is then untouched.
void write_file_atomic(const std::filesystem::path& target, std::string_view bytes);

/// Renames a finished temporary folder over `target`. When `target` exists it is replaced
/// only if `replace` is set (the old folder is moved aside first and removed after the swap).
/// @throws std::runtime_error naming the folder.
void commit_directory(const std::filesystem::path& temp_dir, const std::filesystem::path& target,
                      bool replace);

/// Removes a temporary file or folder on scope exit unless release() was called.
class TempGuard {
 public:
  explicit TempGuard(std::filesystem::path path) : path_(std::move(path)) {}
  ~TempGuard();
  TempGuard(const TempGuard&) = delete;
  TempGuard& operator=(const TempGuard&) = delete;
  void release() { path_.clear(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace rapl::io
