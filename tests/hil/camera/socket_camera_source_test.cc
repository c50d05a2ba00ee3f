// The runtime's HIL camera source (firmware/frames/socket_camera_source.h) against a fake camera
// thread that writes hand-made streams to a Unix socket: frames with their episode, index and GT,
// colour order, episode information, drop-oldest for a late reader, and every failure named.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "firmware/frames/socket_camera_source.h"
#include "shared/camera/camera_encoder.h"
#include "tests/support/temp_dir.h"

namespace rapl::frames {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Listens at `path`, serves `bytes` to the first client, then holds the connection open until
// `release` (if given) is set, then closes.
class FakeCamera {
 public:
  FakeCamera(const std::string& path, Bytes bytes, const std::atomic<bool>* release = nullptr) {
    camera::Endpoint ep;
    std::string err;
    EXPECT_TRUE(camera::parse_endpoint(path, &ep, &err)) << err;
    listener_ = camera::listen_on(ep, &err);
    EXPECT_TRUE(listener_) << err;
    thread_ = std::thread([this, bytes = std::move(bytes), release] {
      std::string e;
      camera::UniqueFd c = camera::accept_client(listener_.get(), 30000, &e);
      if (!c) return;
      camera::write_all(c.get(), bytes.data(), bytes.size(), &e);
      for (int i = 0; release && !*release && i < 30000; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
  }
  ~FakeCamera() { thread_.join(); }

 private:
  camera::UniqueFd listener_;
  std::thread thread_;
};

void add_frame(Bytes* s, std::int64_t index, std::uint32_t episode_frame, std::uint32_t channels,
               camera::WirePixelOrder order, bool gt) {
  camera::FrameHeader h;
  h.index = index;
  h.timestamp_s = index * 0.125;
  h.width = 4;
  h.height = 2;
  h.channels = channels;
  h.order = order;
  h.episode_frame = episode_frame;
  h.has_gt_reward = gt;
  h.gt_reward = -1.0 - index;
  Bytes px(4 * 2 * channels);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i % channels == 0 ? 10 + index : i % channels * 100);
  std::string err;
  ASSERT_TRUE(camera::append_frame(s, h, px.data(), 4 * channels, {}, &err)) << err;
}

// Episode 0: a BGR frame with GT, an RGB frame with GT (index 2: the camera dropped index 1);
// episode 1: an RGBA frame without GT.
Bytes two_episodes(bool end_stream = true) {
  Bytes s;
  std::string err;
  camera::append_stream_header(&s);
  camera::append_episode_begin(&s, {0, "ep-0000 skirt"}, &err);
  add_frame(&s, 0, 0, 3, camera::WirePixelOrder::kBgr, true);
  add_frame(&s, 2, 2, 3, camera::WirePixelOrder::kRgb, true);
  camera::append_episode_end(&s, {0, 3, 1});
  camera::append_episode_begin(&s, {1, "ep-0001 clip"}, &err);
  add_frame(&s, 3, 0, 4, camera::WirePixelOrder::kRgb, false);
  camera::append_episode_end(&s, {1, 1, 0});
  if (end_stream) camera::append_end_of_stream(&s, {2, 4, 1});
  return s;
}

SocketCameraOptions roomy() {
  SocketCameraOptions o;
  o.queue_frames = 64;  // nothing dropped: the test reads after the fact
  o.frame_timeout_ms = 20000;
  return o;
}

TEST(SocketCameraSource, DeliversFramesWithEpisodeIndexGtAndBgrPixels) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  FakeCamera cam(path, two_episodes());
  std::string err;
  auto src = SocketCameraSource::open(path, roomy(), &err);
  ASSERT_TRUE(src) << err;
  EXPECT_NE(src->describe().find("protocol 1.0"), std::string::npos);
  CapturedFrame f;
  ASSERT_EQ(src->next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.episode, 0);
  EXPECT_EQ(f.index, 0);
  EXPECT_DOUBLE_EQ(f.gt_reward, -1.0);
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 100, 200));  // BGR as sent
  ASSERT_EQ(src->next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.index, 2);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 0.25);
  EXPECT_EQ(f.image.at<cv::Vec3b>(1, 3), cv::Vec3b(200, 100, 12)) << "RGB reordered to BGR";
  ASSERT_EQ(src->next(&f), SourceStatus::kOk);
  EXPECT_EQ(f.episode, 1);
  EXPECT_EQ(f.image.channels(), 3) << "alpha dropped";
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0), cv::Vec3b(200, 100, 13));
  EXPECT_TRUE(std::isnan(f.gt_reward));
  EXPECT_EQ(src->next(&f), SourceStatus::kEndOfStream);
  EXPECT_TRUE(src->ended());
  const std::vector<CameraEpisode> eps = src->episodes();
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].id, "ep-0000 skirt");
  EXPECT_TRUE(eps[0].ended);
  EXPECT_EQ(eps[0].frames_rendered, 3u);
  EXPECT_EQ(eps[0].dropped_by_camera, 1u);
  EXPECT_EQ(eps[0].frames_received, 2);
  EXPECT_EQ(src->episode(1)->id, "ep-0001 clip");
  EXPECT_FALSE(src->episode(2).has_value());
  EXPECT_EQ(src->dropped_in_queue(), 0);
}

TEST(SocketCameraSource, BrokenStreamIsAnErrorAfterTheGoodFrames) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  Bytes s = two_episodes();
  // Cut inside the pixels of the third frame (message 5 = index 3): the camera died mid-frame.
  s.resize(s.size() - camera::kEndOfStreamBytes - camera::kMessageHeaderBytes - camera::kEpisodeEndBytes -
           camera::kMessageHeaderBytes - 10);
  FakeCamera cam(path, s);
  std::string err;
  auto src = SocketCameraSource::open(path, roomy(), &err);
  ASSERT_TRUE(src) << err;
  CapturedFrame f;
  EXPECT_EQ(src->next(&f), SourceStatus::kOk);
  EXPECT_EQ(src->next(&f), SourceStatus::kOk);
  ASSERT_EQ(src->next(&f), SourceStatus::kError);
  EXPECT_EQ(src->error(), path + ": message 5 (frame 2, index 3): truncated: pixels ends after 22 of 32 bytes");
}

TEST(SocketCameraSource, StreamWithoutEndIsAnError) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  FakeCamera cam(path, two_episodes(false));
  std::string err;
  auto src = SocketCameraSource::open(path, roomy(), &err);
  ASSERT_TRUE(src) << err;
  CapturedFrame f;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(src->next(&f), SourceStatus::kOk);
  ASSERT_EQ(src->next(&f), SourceStatus::kError);
  EXPECT_NE(src->error().find("without end-of-stream"), std::string::npos) << src->error();
}

TEST(SocketCameraSource, RefusesAWrongPeerOrANewerProtocolAtOpen) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  {
    FakeCamera cam(path, Bytes{'H', 'T', 'T', 'P', '/', '1', '.', '1', ' ', '2', '0', '0', ' ', 'O', 'K', '\n'});
    std::string err;
    EXPECT_FALSE(SocketCameraSource::open(path, roomy(), &err));
    EXPECT_EQ(err, path + ": bad magic: not a RAPL camera stream");
  }
  {
    Bytes s;
    camera::append_stream_header(&s, 3, 0);
    FakeCamera cam(path, s);
    std::string err;
    EXPECT_FALSE(SocketCameraSource::open(path, roomy(), &err));
    EXPECT_NE(err.find("camera protocol version 3.0 is not supported"), std::string::npos) << err;
  }
}

TEST(SocketCameraSource, MissingCameraAndBadEndpointAreNamed) {
  testing_support::TempDir dir;
  SocketCameraOptions o;
  o.connect_timeout_ms = 50;
  std::string err;
  EXPECT_FALSE(SocketCameraSource::open((dir / "none.sock").string(), o, &err));
  EXPECT_NE(err.find("none.sock: cannot connect"), std::string::npos) << err;
  EXPECT_FALSE(SocketCameraSource::open("tcp:localhost:99999", o, &err));
  EXPECT_NE(err.find("port '99999'"), std::string::npos) << err;
}

TEST(SocketCameraSource, ALateReaderLosesTheOldestFrames) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  Bytes s;
  std::string err;
  camera::append_stream_header(&s);
  camera::append_episode_begin(&s, {0, "e"}, &err);
  for (int i = 0; i < 20; ++i) add_frame(&s, i, static_cast<std::uint32_t>(i), 3, camera::WirePixelOrder::kBgr, true);
  camera::append_episode_end(&s, {0, 20, 0});
  camera::append_end_of_stream(&s, {1, 20, 0});
  FakeCamera cam(path, s);
  SocketCameraOptions o;
  o.queue_frames = 4;
  auto src = SocketCameraSource::open(path, o, &err);
  ASSERT_TRUE(src) << err;
  for (int i = 0; i < 20000 && !src->ended(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(src->ended()) << "hang guard";
  CapturedFrame f;
  std::vector<std::int64_t> got;
  while (src->next(&f) == SourceStatus::kOk) got.push_back(f.index);
  EXPECT_EQ(got, (std::vector<std::int64_t>{16, 17, 18, 19}));
  EXPECT_EQ(src->dropped_in_queue(), 16);
  EXPECT_EQ(src->episode(0)->frames_received, 20);
}

TEST(SocketCameraSource, QuietCameraTimesOut) {
  testing_support::TempDir dir;
  const std::string path = (dir / "c.sock").string();
  Bytes s;
  camera::append_stream_header(&s);
  std::atomic<bool> release{false};
  FakeCamera cam(path, s, &release);
  SocketCameraOptions o;
  o.frame_timeout_ms = 100;
  std::string err;
  auto src = SocketCameraSource::open(path, o, &err);
  ASSERT_TRUE(src) << err;
  CapturedFrame f;
  EXPECT_EQ(src->next(&f), SourceStatus::kTimeout);
  EXPECT_EQ(src->error(), path + ": no frame from the camera within 100 ms");
  release = true;
}

}  // namespace
}  // namespace rapl::frames
