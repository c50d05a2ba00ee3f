#include "firmware/frames/frame_source.h"

namespace rapl::frames {

const char* to_string(SourceStatus s) {
  switch (s) {
    case SourceStatus::kOk: return "ok";
    case SourceStatus::kEndOfStream: return "end of stream";
    case SourceStatus::kTimeout: return "timeout";
    case SourceStatus::kError: return "error";
  }
  return "unknown";
}

FrameView view_of(const cv::Mat& image) {
  FrameView v;
  v.data = image.data;
  v.width = image.cols;
  v.height = image.rows;
  v.channels = image.channels();
  v.stride_bytes = image.step[0];
  v.order = PixelOrder::kBgr;
  v.element_bytes = static_cast<int>(image.elemSize1());
  if (image.empty()) v.width = v.height = 0;
  return v;
}

FrameView CapturedFrame::view() const { return view_of(image); }

}  // namespace rapl::frames
