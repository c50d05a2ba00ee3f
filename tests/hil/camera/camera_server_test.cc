// The simulated camera (hil/camera): scenes of both worlds, and CameraServer streaming them over a
// socket pair to the protocol's reader — order, GT side channel, determinism by seed, and the
// drop accounting when the reader does not read.
#include <gtest/gtest.h>

#include <sys/socket.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <thread>

#include "hil/camera/camera_server.h"
#include "shared/camera/camera_stream_reader.h"
#include "shared/camera/stream_socket.h"

namespace rapl::hil_camera {
namespace {

SceneOptions small_scene(std::uint64_t seed) {
  SceneOptions o;
  o.world = "2d";
  o.task = "avoid";
  o.seed = seed;
  o.length = 10;
  return o;
}

struct Received {
  std::vector<camera::Message> messages;       // pixels cleared
  std::vector<std::vector<std::uint8_t>> pixels;  // per message (empty unless a frame)
  std::string error;                           // "" when end-of-stream was reached
  std::uint64_t hash = 1469598103934665603ull; // FNV-1a of every frame's pixels and GT
};

Received read_stream(int fd) {
  Received r;
  camera::FdByteSource in(fd);
  camera::CameraStreamReader reader(in, "pair");
  camera::Message m;
  camera::ReadResult res;
  while ((res = reader.next(&m)) == camera::ReadResult::kMessage || res == camera::ReadResult::kEndOfStream) {
    r.pixels.emplace_back(m.pixels.begin(), m.pixels.end());
    for (std::uint8_t b : r.pixels.back()) r.hash = (r.hash ^ b) * 1099511628211ull;
    if (m.type == camera::MessageType::kFrame) r.hash = (r.hash ^ static_cast<std::uint64_t>(m.frame.gt_reward * 1e6)) * 1099511628211ull;
    m.pixels = {};
    r.messages.push_back(m);
    if (res == camera::ReadResult::kEndOfStream) return r;
  }
  r.error = reader.error();
  return r;
}

// Serves `episodes` of the scene over a socket pair and reads everything back.
Received serve_and_read(const SceneOptions& so, CameraOptions co, CameraResult* result = nullptr) {
  int sv[2];
  EXPECT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  camera::UniqueFd cam_end(sv[0]), reader_end(sv[1]);
  auto scene = make_scene(so);
  CameraServer server(*scene, co);
  CameraResult res;
  std::thread camera([&] {
    res = server.serve(cam_end.get());
    shutdown(cam_end.get(), SHUT_WR);
  });
  Received r = read_stream(reader_end.get());
  camera.join();
  if (result) *result = res;
  return r;
}

TEST(SimulatedScene, BothWorldsRenderBgrFramesWithFiniteGt) {
  for (const char* world : {"2d", "arm"}) {
    SceneOptions o;
    o.world = world;
    o.task = "group";
    o.length = 3;
    auto scene = make_scene(o);
    scene->begin_episode(0);
    ASSERT_EQ(scene->length(), 3) << world;
    for (int t = 0; t < 3; ++t) {
      const cv::Mat im = scene->render(t);
      EXPECT_EQ(im.type(), CV_8UC3) << world;
      EXPECT_EQ(im.cols, 112);
      EXPECT_TRUE(std::isfinite(scene->gt_reward(t)));
    }
    EXPECT_EQ(scene->episode_id().rfind("ep-0000 ", 0), 0u) << scene->episode_id();
  }
}

TEST(SimulatedScene, RefusesBadOptionsWithTheValidValues) {
  SceneOptions o = small_scene(0);
  o.behaviour = "dance";
  EXPECT_THROW(
      {
        try {
          make_scene(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("unknown behaviour 'dance' (valid: mixed, expert, skirt"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  o = small_scene(0);
  o.world = "3d";
  EXPECT_THROW(make_scene(o), std::invalid_argument);
  o = small_scene(0);
  o.image_size = 8;
  EXPECT_THROW(make_scene(o), std::invalid_argument);
  o = small_scene(0);
  o.behaviour = "through";  // a tag: every episode shows it
  auto scene = make_scene(o);
  for (int k = 0; k < 3; ++k) {
    scene->begin_episode(k);
    EXPECT_EQ(scene->episode_id().substr(8), "through");
  }
}

TEST(CameraServer, StreamsEveryEpisodeInOrderWithItsGt) {
  CameraOptions co;
  co.episodes = 3;
  co.fps = 0;
  co.policy = SlowReaderPolicy::kBlock;
  CameraResult res;
  const Received r = serve_and_read(small_scene(5), co, &res);
  ASSERT_EQ(r.error, "");
  ASSERT_TRUE(res.ok) << res.error;
  EXPECT_EQ(res.frames_rendered, 30);
  EXPECT_EQ(res.frames_sent, 30);
  ASSERT_EQ(r.messages.size(), 3u * 12 + 1);
  auto twin = make_scene(small_scene(5));  // the same options render the same episodes
  std::size_t i = 0;
  for (int k = 0; k < 3; ++k) {
    twin->begin_episode(k);
    ASSERT_EQ(r.messages[i].type, camera::MessageType::kEpisodeBegin);
    EXPECT_EQ(r.messages[i].begin.id, twin->episode_id());
    ++i;
    for (int t = 0; t < 10; ++t, ++i) {
      const camera::FrameHeader& h = r.messages[i].frame;
      ASSERT_EQ(r.messages[i].type, camera::MessageType::kFrame);
      EXPECT_EQ(h.index, k * 10 + t);
      EXPECT_EQ(h.episode_frame, static_cast<std::uint32_t>(t));
      EXPECT_DOUBLE_EQ(h.timestamp_s, (k * 10 + t) / 8.0);
      EXPECT_TRUE(h.has_gt_reward);
      EXPECT_EQ(h.gt_reward, twin->gt_reward(t));
      const cv::Mat im = twin->render(t);
      EXPECT_TRUE(std::equal(r.pixels[i].begin(), r.pixels[i].end(), im.data)) << "frame " << h.index;
    }
    EXPECT_EQ(r.messages[i].end.frames_dropped, 0u);
    ++i;
  }
  EXPECT_EQ(r.messages[i].eos.frames_rendered, 30u);
}

TEST(CameraServer, DeterministicBySeed) {
  CameraOptions co;
  co.episodes = 2;
  co.fps = 0;
  co.policy = SlowReaderPolicy::kBlock;
  const Received a = serve_and_read(small_scene(11), co), b = serve_and_read(small_scene(11), co),
                 c = serve_and_read(small_scene(12), co);
  ASSERT_EQ(a.error, "");
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_NE(a.hash, c.hash);
  co.gt_side_channel = false;
  const Received d = serve_and_read(small_scene(11), co);
  ASSERT_EQ(d.error, "");
  EXPECT_FALSE(d.messages[1].frame.has_gt_reward);
}

TEST(CameraServer, DropsForAReaderThatDoesNotReadAndSaysHowMany) {
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  camera::UniqueFd cam_end(sv[0]), reader_end(sv[1]);
  std::string err;
  ASSERT_TRUE(camera::set_send_buffer(cam_end.get(), 4096, &err)) << err;
  auto scene = make_scene(small_scene(3));
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  CameraOptions co;
  co.episodes = 6;
  co.fps = 0;
  co.policy = SlowReaderPolicy::kDrop;
  co.queue_frames = 2;
  co.on_simulation_done = [&](std::int64_t, std::int64_t) {
    std::lock_guard lock(m);
    done = true;
    cv.notify_all();
  };
  CameraServer server(*scene, co);
  CameraResult res;
  std::thread camera([&] {
    res = server.serve(cam_end.get());
    shutdown(cam_end.get(), SHUT_WR);
  });
  {
    // The reader reads nothing until every frame is rendered: the camera must not wait for it.
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(120), [&] { return done; })) << "hang guard";
  }
  const Received r = read_stream(reader_end.get());
  camera.join();
  ASSERT_EQ(r.error, "") << "the episode-end and end-of-stream counts agree with what arrived";
  ASSERT_TRUE(res.ok) << res.error;
  EXPECT_EQ(res.frames_rendered, 60);
  EXPECT_GT(res.frames_rendered - res.frames_sent, 40) << "most frames were dropped";
  EXPECT_LE(res.queue.max_queued_frames, 2u);
  EXPECT_LE(res.queue.buffers_allocated, 4u);
  EXPECT_EQ(r.messages.back().eos.frames_dropped, static_cast<std::uint64_t>(res.frames_rendered - res.frames_sent));
  int begins = 0;
  for (const auto& msg : r.messages) begins += msg.type == camera::MessageType::kEpisodeBegin;
  EXPECT_EQ(begins, 6) << "episode messages are never dropped";
}

}  // namespace
}  // namespace rapl::hil_camera
