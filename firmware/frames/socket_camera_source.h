#pragma once
/// @file
/// The HIL camera as a FrameSource: connects to rapl-hil-camera's socket (a Unix domain path or
/// tcp:host:port), reads the camera protocol (shared/camera, docs/camera.md) on a receiver thread
/// and pushes each decoded frame into a HilFrameStream, so a slow reader loses the oldest frames
/// as with a real camera (dropped_in_queue()). Frames carry their camera index, episode number
/// and GT reward (CapturedFrame::episode, ::gt_reward); a change of episode is an episode
/// boundary. episodes() tells what the camera said about each episode (id, frames rendered and
/// dropped at the camera).
///
/// Usage:
///   std::string err;
///   auto cam = rapl::frames::SocketCameraSource::open("/tmp/cam.sock", {}, &err);
///   if (!cam) fail(err);             // cannot connect, bad magic, newer protocol major version
///   rapl::frames::CapturedFrame f;
///   while (cam->next(&f) == rapl::frames::SourceStatus::kOk) use(f.episode, f.view(), f.gt_reward);
///
/// next() reports kError when the stream broke or was malformed (error() names the socket, the
/// message and the frame), kEndOfStream after the camera's end-of-stream, kTimeout when no frame
/// came within frame_timeout_ms.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "firmware/frames/hil_frame_stream.h"
#include "shared/camera/camera_stream_reader.h"
#include "shared/camera/stream_socket.h"

namespace rapl::frames {

struct SocketCameraOptions {
  std::size_t queue_frames = 4;   ///< frames held for a slow reader before the oldest is dropped
  int frame_timeout_ms = 10000;   ///< next() waits this long for a frame (< 0: forever)
  int connect_timeout_ms = 5000;  ///< keep trying to connect (and to get the stream header) this long
};

/// What the camera said about one episode.
struct CameraEpisode {
  std::int64_t number = 0;
  std::string id;                        ///< e.g. "ep-0002 skirt"
  bool ended = false;                    ///< its episode-end arrived
  std::uint64_t frames_rendered = 0;     ///< by the camera (valid once ended)
  std::uint64_t dropped_by_camera = 0;   ///< frames the camera never sent (valid once ended)
  std::int64_t frames_received = 0;      ///< frames that arrived here (some may then be dropped in the queue)
};

class SocketCameraSource : public FrameSource {
 public:
  /// @return nullptr with *error on failure to connect or a refused stream header.
  static std::unique_ptr<SocketCameraSource> open(const std::string& endpoint, const SocketCameraOptions& options,
                                                  std::string* error);
  ~SocketCameraSource() override;

  SourceStatus next(CapturedFrame* out) override;
  const std::string& error() const override { return error_; }
  std::string describe() const override;

  /// Every episode announced so far, in order.
  std::vector<CameraEpisode> episodes() const;
  std::optional<CameraEpisode> episode(std::int64_t number) const;
  /// Frames that arrived but were dropped because the reader was late.
  std::int64_t dropped_in_queue() const { return stream_.dropped(); }
  std::int64_t frames_received() const;
  /// True once the camera's end-of-stream arrived.
  bool ended() const;

 private:
  SocketCameraSource(camera::UniqueFd fd, std::string name, const SocketCameraOptions& options);
  void receive_loop();
  bool push_frame(const camera::Message& m);

  camera::UniqueFd fd_;
  std::string name_;
  SocketCameraOptions options_;
  camera::FdByteSource bytes_;
  camera::CameraStreamReader reader_;
  HilFrameStream stream_;
  cv::Mat converted_;                  // receiver thread: RGB / 4-channel frames as BGR
  mutable std::mutex mutex_;           // guards what follows
  std::vector<CameraEpisode> episodes_;
  std::int64_t frames_received_ = 0;
  bool ended_ = false;
  std::string receiver_error_;
  bool stopping_ = false;
  std::thread receiver_;
  std::string error_;                  // consumer thread only
};

}  // namespace rapl::frames
