// Frame sources on files written here: an FFV1 .avi as the project's datasets store episodes
// (docs/formats.md), an image folder, a missing V4L2 device, and the HIL stream with a producer
// thread; errors name the file or device and the frame.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <fstream>
#include <thread>

#include "firmware/frames/hil_frame_stream.h"
#include "firmware/frames/image_folder_source.h"
#include "firmware/frames/v4l2_camera_source.h"
#include "firmware/frames/video_file_source.h"
#include "tests/support/temp_dir.h"

namespace rapl::frames {
namespace {

using testing_support::TempDir;

cv::Mat test_image(int w, int h, int t) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x * 3 + t), static_cast<uchar>(y * 5), static_cast<uchar>(t * 17));
  return m;
}

std::vector<cv::Mat> write_ffv1(const std::string& path, int n, int w, int h, double fps) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps, cv::Size(w, h), true);
  EXPECT_TRUE(writer.isOpened());
  std::vector<cv::Mat> frames;
  for (int t = 0; t < n; ++t) {
    frames.push_back(test_image(w, h, t));
    writer.write(frames.back());
  }
  writer.release();
  return frames;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(VideoFileSource, ReadsAnFfv1EpisodeLosslessly) {
  TempDir dir;
  const std::string path = (dir / "ep-0000.avi").string();
  const auto written = write_ffv1(path, 12, 64, 48, 8.0);
  std::string err;
  auto src = open_video_file(path, &err);
  ASSERT_TRUE(src) << err;
  EXPECT_NE(src->describe().find("12 frames, 8 fps, 64x48"), std::string::npos) << src->describe();
  CapturedFrame f;
  for (int t = 0; t < 12; ++t) {
    ASSERT_EQ(src->next(&f), SourceStatus::kOk) << src->error();
    EXPECT_EQ(f.index, t);
    EXPECT_DOUBLE_EQ(f.timestamp_s, t / 8.0);
    EXPECT_TRUE(same(f.image, written[t])) << "frame " << t;
    const FrameView v = f.view();
    EXPECT_EQ(v.width, 64);
    EXPECT_EQ(v.height, 48);
    EXPECT_EQ(v.channels, 3);
    EXPECT_EQ(v.element_bytes, 1);
    EXPECT_EQ(v.order, PixelOrder::kBgr);
  }
  EXPECT_EQ(src->next(&f), SourceStatus::kEndOfStream);
  EXPECT_EQ(src->next(&f), SourceStatus::kEndOfStream);
  EXPECT_TRUE(src->error().empty());
}

TEST(VideoFileSource, ErrorsNameTheFile) {
  TempDir dir;
  std::string err;
  EXPECT_FALSE(open_video_file((dir / "missing.avi").string(), &err));
  EXPECT_NE(err.find("missing.avi: no such file"), std::string::npos) << err;
  {
    std::ofstream((dir / "garbage.avi").string()) << "this is not a video at all";
  }
  EXPECT_FALSE(open_video_file((dir / "garbage.avi").string(), &err));
  EXPECT_NE(err.find("garbage.avi: cannot decode video"), std::string::npos) << err;
  EXPECT_FALSE(open_video_file(dir.path().string(), &err));
  EXPECT_NE(err.find("is a folder"), std::string::npos) << err;
}

TEST(VideoFileSource, TruncatedVideoReportsTheFrame) {
  TempDir dir;
  const std::string path = (dir / "ep.avi").string();
  write_ffv1(path, 20, 64, 48, 8.0);
  // Keep the header and index-less first part: the container still announces 20 frames.
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string cut = (dir / "cut.avi").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::string err;
  auto src = open_video_file(cut, &err);
  if (!src) {  // the demuxer may refuse it outright: also a clear error
    EXPECT_NE(err.find("cut.avi"), std::string::npos) << err;
    return;
  }
  CapturedFrame f;
  SourceStatus s;
  int n = 0;
  while ((s = src->next(&f)) == SourceStatus::kOk) ++n;
  EXPECT_LT(n, 20);
  ASSERT_EQ(s, SourceStatus::kError) << "read " << n << " frames, then end of stream";
  EXPECT_NE(src->error().find("cut.avi: frame " + std::to_string(n) + " of 20"), std::string::npos) << src->error();
}

TEST(ImageFolderSource, SortedFramesAndErrors) {
  TempDir dir;
  const std::vector<std::string> names = {"frame-0002.png", "frame-0000.png", "frame-0001.bmp", "frame-0010.PNG"};
  for (std::size_t i = 0; i < names.size(); ++i) cv::imwrite((dir / names[i]).string(), test_image(20, 10, static_cast<int>(i)));
  std::ofstream((dir / "notes.txt").string()) << "ignored";
  std::string err;
  auto src = open_image_folder(dir.path().string(), 4.0, &err);
  ASSERT_TRUE(src) << err;
  EXPECT_NE(src->describe().find("4 files, frame-0000.png .. frame-0010.PNG"), std::string::npos) << src->describe();
  const int order[] = {1, 2, 0, 3};  // frame-0000, -0001, -0002, -0010
  CapturedFrame f;
  for (int t = 0; t < 4; ++t) {
    ASSERT_EQ(src->next(&f), SourceStatus::kOk) << src->error();
    EXPECT_EQ(f.index, t);
    EXPECT_DOUBLE_EQ(f.timestamp_s, t / 4.0);
    EXPECT_TRUE(same(f.image, test_image(20, 10, order[t]))) << t;
  }
  EXPECT_EQ(src->next(&f), SourceStatus::kEndOfStream);

  // A corrupt image: the error names the file and the frame.
  std::ofstream((dir / "frame-0003.png").string()) << "not a png";
  src = open_image_folder(dir.path().string(), 0, &err);
  ASSERT_TRUE(src);
  for (int t = 0; t < 3; ++t) ASSERT_EQ(src->next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.timestamp_s, -1.0);
  EXPECT_EQ(src->next(&f), SourceStatus::kError);
  EXPECT_NE(src->error().find("frame-0003.png (frame 3): cannot decode image"), std::string::npos) << src->error();

  TempDir empty;
  EXPECT_FALSE(open_image_folder(empty.path().string(), 0, &err));
  EXPECT_NE(err.find("no image files"), std::string::npos) << err;
  EXPECT_FALSE(open_image_folder((empty / "nope").string(), 0, &err));
  EXPECT_NE(err.find("nope: no such folder"), std::string::npos) << err;
}

TEST(V4l2CameraSource, MissingDeviceGivesAClearError) {
  std::string err;
  EXPECT_FALSE(open_v4l2_camera("/dev/video-rapl-test-missing", {}, &err));
  EXPECT_NE(err.find("/dev/video-rapl-test-missing: no such device"), std::string::npos) << err;
  TempDir dir;
  std::ofstream((dir / "video0").string()) << "x";
  EXPECT_FALSE(open_v4l2_camera((dir / "video0").string(), {}, &err));
  EXPECT_NE(err.find("not a character device"), std::string::npos) << err;
  // A character device that is no camera.
  EXPECT_FALSE(open_v4l2_camera("/dev/null", {}, &err));
  EXPECT_NE(err.find("/dev/null: cannot open with OpenCV's V4L2 backend"), std::string::npos) << err;
}

TEST(HilFrameStream, ProducerThreadToConsumer) {
  HilFrameStream stream({64, 2000});
  std::thread producer([&] {
    for (int t = 0; t < 40; ++t) ASSERT_EQ(stream.push(test_image(16, 8, t), 0.125 * t), HilFrameStream::PushResult::kQueued);
    stream.close();
  });
  CapturedFrame f;
  int n = 0;
  SourceStatus s;
  while ((s = stream.next(&f)) == SourceStatus::kOk) {
    EXPECT_EQ(f.index, n);
    EXPECT_DOUBLE_EQ(f.timestamp_s, 0.125 * n);
    EXPECT_TRUE(same(f.image, test_image(16, 8, n)));
    ++n;
  }
  producer.join();
  EXPECT_EQ(s, SourceStatus::kEndOfStream);
  EXPECT_EQ(n, 40);
  EXPECT_EQ(stream.pushed(), 40);
  EXPECT_EQ(stream.dropped(), 0);
  EXPECT_EQ(stream.push(test_image(16, 8, 0), 0), HilFrameStream::PushResult::kClosed);
}

TEST(HilFrameStream, DropsTheOldestWhenFullAndTimesOut) {
  HilFrameStream stream({2, 10});
  CapturedFrame f;
  EXPECT_EQ(stream.next(&f), SourceStatus::kTimeout);
  EXPECT_EQ(stream.push(test_image(8, 8, 0), 0.0), HilFrameStream::PushResult::kQueued);
  EXPECT_EQ(stream.push(test_image(8, 8, 1), 0.1), HilFrameStream::PushResult::kQueued);
  EXPECT_EQ(stream.push(test_image(8, 8, 2), 0.2), HilFrameStream::PushResult::kDroppedOldest);
  EXPECT_EQ(stream.push(cv::Mat(), 0.3), HilFrameStream::PushResult::kBadFrame);
  EXPECT_EQ(stream.push(cv::Mat(4, 4, CV_32FC3), 0.3), HilFrameStream::PushResult::kBadFrame);
  ASSERT_EQ(stream.next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.index, 1);
  EXPECT_TRUE(same(f.image, test_image(8, 8, 1)));
  ASSERT_EQ(stream.next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.index, 2);
  EXPECT_EQ(stream.dropped(), 1);
  EXPECT_NE(stream.describe().find("3 pushed, 1 dropped"), std::string::npos) << stream.describe();
  stream.close();
  EXPECT_EQ(stream.next(&f), SourceStatus::kEndOfStream);
}

}  // namespace
}  // namespace rapl::frames
