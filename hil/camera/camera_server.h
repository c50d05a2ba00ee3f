#pragma once
/// @file
/// The simulated camera: serves episodes of a SimulatedScene to one reader over the camera
/// protocol (shared/camera). The simulation thread renders each state, encodes it with its GT
/// reward (side channel) and queues it (send_queue.h, drop or block for a slow reader) at
/// `fps` frames per second of wall time (0: unpaced); a sender thread writes the queue to the
/// socket.
///
/// Usage:
///   CameraServer server(*scene, {.episodes = 3, .fps = 8});
///   UniqueFd client = camera::accept_client(listen_fd, -1, &err);
///   CameraResult r = server.serve(client.get());
#include <cstdint>
#include <functional>
#include <string>

#include "hil/camera/send_queue.h"
#include "hil/camera/simulated_scene.h"

namespace rapl::hil_camera {

struct CameraOptions {
  int episodes = 1;
  double fps = 8;                  ///< frames per second of wall time; 0 = as fast as possible
  SlowReaderPolicy policy = SlowReaderPolicy::kDrop;
  std::size_t queue_frames = 4;    ///< frames the camera holds for a slow reader, at most
  bool gt_side_channel = true;     ///< send each frame's GT reward (evaluation only)
  /// Called (on the simulation thread) once every frame is rendered, before the queue drains.
  std::function<void(std::int64_t rendered, std::int64_t dropped)> on_simulation_done;
};

struct CameraResult {
  bool ok = false;                 ///< the whole stream reached the reader
  std::string error;               ///< why not: "reader disconnected", "reader stalled ..."
  std::int64_t episodes_begun = 0;
  std::int64_t frames_rendered = 0;
  std::int64_t frames_sent = 0;
  QueueStats queue;
};

class CameraServer {
 public:
  CameraServer(SimulatedScene& scene, const CameraOptions& options);
  /// Streams every episode to the connected socket `fd`, then end-of-stream.
  CameraResult serve(int fd);

 private:
  struct SenderState;
  void send_loop(int fd, SendQueue& queue, SenderState* state);
  bool send_item(int fd, QueueItem& item, SenderState* state);
  bool simulate(SendQueue& queue, CameraResult* result);

  SimulatedScene& scene_;
  CameraOptions options_;
};

}  // namespace rapl::hil_camera
