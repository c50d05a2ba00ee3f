#include "hil/camera/camera_server.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "shared/camera/camera_encoder.h"
#include "shared/camera/stream_socket.h"

namespace rapl::hil_camera {

// Written by the sender thread only; read by serve() after the join (error also through the
// mutex while running).
struct CameraServer::SenderState {
  std::vector<std::uint8_t> control;  // encoding buffer of control messages
  std::int64_t sent_total = 0;
  std::uint64_t sent_in_episode = 0;
  std::uint64_t rendered_total = 0, dropped_total = 0;
  std::mutex mutex;
  std::string error;
  std::atomic<bool> failed{false};
};

CameraServer::CameraServer(SimulatedScene& scene, const CameraOptions& options) : scene_(scene), options_(options) {}

bool CameraServer::send_item(int fd, QueueItem& item, SenderState* s) {
  std::string err;
  bool ok = true;
  s->control.clear();
  switch (item.type) {
    case camera::MessageType::kFrame:
      ok = camera::write_all(fd, item.frame_bytes.data(), item.frame_bytes.size(), &err);
      if (ok) ++s->sent_total, ++s->sent_in_episode;
      break;
    case camera::MessageType::kEpisodeBegin:
      s->sent_in_episode = 0;
      ok = camera::append_episode_begin(&s->control, {item.episode, item.episode_id}, &err);
      break;
    case camera::MessageType::kEpisodeEnd: {
      // Every frame of the episode is queued before its end, so by now each was sent or dropped.
      const std::uint64_t dropped = item.frames_rendered - s->sent_in_episode;
      camera::append_episode_end(&s->control, {item.episode, item.frames_rendered, dropped});
      s->rendered_total += item.frames_rendered;
      s->dropped_total += dropped;
      break;
    }
    case camera::MessageType::kEndOfStream:
      camera::append_end_of_stream(&s->control, {item.episode, s->rendered_total, s->dropped_total});
      break;
  }
  if (ok && !s->control.empty()) ok = camera::write_all(fd, s->control.data(), s->control.size(), &err);
  if (!ok) {
    std::lock_guard lock(s->mutex);
    s->error = err;
  }
  return ok;
}

void CameraServer::send_loop(int fd, SendQueue& queue, SenderState* s) {
  std::vector<std::uint8_t> header;
  camera::append_stream_header(&header);
  std::string err;
  if (!camera::write_all(fd, header.data(), header.size(), &err)) {
    std::lock_guard lock(s->mutex);
    s->error = err;
    s->failed = true;
    queue.abort();
    return;
  }
  QueueItem item;
  while (queue.pop(&item)) {
    const bool ok = send_item(fd, item, s);
    if (item.type == camera::MessageType::kFrame) queue.give_back(std::move(item.frame_bytes));
    if (!ok) {
      s->failed = true;
      queue.abort();  // the simulation stops at its next push
      return;
    }
  }
}

bool CameraServer::simulate(SendQueue& queue, CameraResult* r) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const camera::Limits limits;
  std::string err;
  for (int k = 0; k < options_.episodes; ++k) {
    scene_.begin_episode(k);
    QueueItem begin;
    begin.type = camera::MessageType::kEpisodeBegin;
    begin.episode = static_cast<std::uint64_t>(k);
    begin.episode_id = scene_.episode_id();
    if (!queue.push_control(std::move(begin))) return false;
    ++r->episodes_begun;
    for (int t = 0; t < scene_.length(); ++t) {
      if (options_.fps > 0)  // a camera delivers at its frame rate, whatever the reader does
        std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(r->frames_rendered / options_.fps)));
      const cv::Mat image = scene_.render(t);
      camera::FrameHeader h;
      h.index = r->frames_rendered;
      h.timestamp_s = static_cast<double>(r->frames_rendered) / scene_.control_hz();
      h.width = static_cast<std::uint32_t>(image.cols);
      h.height = static_cast<std::uint32_t>(image.rows);
      h.channels = static_cast<std::uint32_t>(image.channels());
      h.order = camera::WirePixelOrder::kBgr;
      h.episode_frame = static_cast<std::uint32_t>(t);
      h.has_gt_reward = options_.gt_side_channel;
      h.gt_reward = scene_.gt_reward(t);
      std::vector<std::uint8_t> buf = queue.take_buffer();
      if (!camera::append_frame(&buf, h, image.data, image.step[0], limits, &err))
        throw std::logic_error("rendered frame breaks the camera protocol: " + err);
      if (!queue.push_frame(std::move(buf))) return false;
      ++r->frames_rendered;
    }
    QueueItem end;
    end.type = camera::MessageType::kEpisodeEnd;
    end.episode = static_cast<std::uint64_t>(k);
    end.frames_rendered = static_cast<std::uint64_t>(scene_.length());
    if (!queue.push_control(std::move(end))) return false;
  }
  QueueItem eos;
  eos.type = camera::MessageType::kEndOfStream;
  eos.episode = static_cast<std::uint64_t>(options_.episodes);
  return queue.push_control(std::move(eos));
}

CameraResult CameraServer::serve(int fd) {
  CameraResult r;
  SendQueue queue(options_.queue_frames, options_.policy);
  SenderState state;
  std::thread sender([&] { send_loop(fd, queue, &state); });
  bool simulated = false;
  try {
    simulated = simulate(queue, &r);
  } catch (...) {
    queue.abort();
    sender.join();
    throw;
  }
  if (simulated && options_.on_simulation_done) options_.on_simulation_done(r.frames_rendered, queue.stats().frames_dropped);
  queue.finish();
  sender.join();
  r.frames_sent = state.sent_total;
  r.queue = queue.stats();
  r.ok = simulated && !state.failed;
  if (!r.ok) r.error = state.error.empty() ? "stream aborted" : state.error;
  return r;
}

}  // namespace rapl::hil_camera
