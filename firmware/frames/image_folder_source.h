#pragma once
/// @file
/// Frames from a folder of image files, in sorted file-name order (byte-wise, so zero-padded
/// names such as frame-0007.png sort by number). Files with the extensions .png .jpg .jpeg .bmp
/// .ppm .pgm .pnm .tif .tiff .webp (any case) are frames; other files are ignored. Images are
/// decoded as 8-bit (cv::IMREAD_COLOR: BGR; grayscale files become 3 equal channels).
#include <memory>
#include <string>

#include "firmware/frames/frame_source.h"

namespace rapl::frames {

/// @param fps  timestamps are index / fps; fps <= 0 gives timestamp_s = -1 (unknown).
/// @return nullptr with *error set if the folder is missing, unreadable or holds no image.
std::unique_ptr<FrameSource> open_image_folder(const std::string& dir, double fps, std::string* error);

}  // namespace rapl::frames
