#include "firmware/frames/socket_camera_source.h"

#include <sys/socket.h>
#include <sys/time.h>

#include <algorithm>

namespace rapl::frames {
namespace {

void set_receive_timeout(int fd, int timeout_ms) {
  timeval tv{};
  tv.tv_sec = timeout_ms / 1000;
  tv.tv_usec = (timeout_ms % 1000) * 1000;
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

}  // namespace

SocketCameraSource::SocketCameraSource(camera::UniqueFd fd, std::string name, const SocketCameraOptions& options)
    : fd_(std::move(fd)),
      name_(std::move(name)),
      options_(options),
      bytes_(fd_.get()),
      reader_(bytes_, name_),
      stream_({.capacity = options.queue_frames, .timeout_ms = options.frame_timeout_ms}) {}

std::unique_ptr<SocketCameraSource> SocketCameraSource::open(const std::string& endpoint,
                                                             const SocketCameraOptions& options, std::string* error) {
  camera::Endpoint ep;
  if (!camera::parse_endpoint(endpoint, &ep, error)) return nullptr;
  camera::UniqueFd fd = camera::connect_to(ep, options.connect_timeout_ms, error);
  if (!fd) return nullptr;
  const std::string name = ep.kind == camera::Endpoint::Kind::kUnix ? ep.path : ep.describe();
  std::unique_ptr<SocketCameraSource> src(new SocketCameraSource(std::move(fd), name, options));
  // The header is checked here, so a wrong peer or a newer protocol fails at open, not mid-run;
  // a receive timeout guards against a peer that accepts and says nothing.
  set_receive_timeout(src->fd_.get(), std::max(options.connect_timeout_ms, 1));
  if (!src->reader_.read_header()) {
    *error = src->reader_.error();
    return nullptr;
  }
  set_receive_timeout(src->fd_.get(), 0);  // from here a quiet camera is next()'s frame timeout
  src->receiver_ = std::thread([s = src.get()] { s->receive_loop(); });
  return src;
}

SocketCameraSource::~SocketCameraSource() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  shutdown(fd_.get(), SHUT_RDWR);  // wakes the receiver's recv()
  if (receiver_.joinable()) receiver_.join();
}

bool SocketCameraSource::push_frame(const camera::Message& m) {
  const camera::FrameHeader& h = m.frame;
  const int c = static_cast<int>(h.channels);
  const cv::Mat wire(static_cast<int>(h.height), static_cast<int>(h.width), CV_8UC(c),
                     const_cast<std::uint8_t*>(m.pixels.data()));
  const cv::Mat* image = &wire;
  // FrameSource promises 8-bit BGR (or grey): reorder RGB and drop an alpha channel.
  if (c >= 3 && (c == 4 || h.order == camera::WirePixelOrder::kRgb)) {
    const bool rgb = h.order == camera::WirePixelOrder::kRgb;
    const int from_to[] = {0, rgb ? 2 : 0, 1, 1, 2, rgb ? 0 : 2};
    converted_.create(wire.rows, wire.cols, CV_8UC3);
    cv::mixChannels(&wire, 1, &converted_, 1, from_to, 3);
    image = &converted_;
  }
  FrameTags tags;
  tags.index = h.index;
  tags.gt_reward = h.has_gt_reward ? h.gt_reward : std::numeric_limits<double>::quiet_NaN();
  {
    std::lock_guard lock(mutex_);
    tags.episode = episodes_.back().number;  // the reader guarantees an open episode
    ++episodes_.back().frames_received;
    ++frames_received_;
  }
  return stream_.push(*image, h.timestamp_s, tags) != HilFrameStream::PushResult::kBadFrame;
}

void SocketCameraSource::receive_loop() {
  camera::Message m;
  for (;;) {
    const camera::ReadResult r = reader_.next(&m);
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    if (r == camera::ReadResult::kEndOfStream) {
      lock.lock();
      ended_ = true;
      break;
    }
    if (r == camera::ReadResult::kError) {
      lock.lock();
      if (!stopping_) receiver_error_ = reader_.error();
      break;
    }
    if (m.type == camera::MessageType::kFrame) {
      if (!push_frame(m)) {
        lock.lock();
        receiver_error_ = name_ + ": frame index " + std::to_string(m.frame.index) + " could not be queued";
        break;
      }
    } else if (m.type == camera::MessageType::kEpisodeBegin) {
      lock.lock();
      episodes_.push_back({static_cast<std::int64_t>(m.begin.episode), m.begin.id});
    } else if (m.type == camera::MessageType::kEpisodeEnd) {
      lock.lock();
      CameraEpisode& e = episodes_.back();
      e.ended = true;
      e.frames_rendered = m.end.frames_rendered;
      e.dropped_by_camera = m.end.frames_dropped;
    }
  }
  stream_.close();  // next() drains what is queued, then reports the end (or the error)
}

SourceStatus SocketCameraSource::next(CapturedFrame* out) {
  const SourceStatus s = stream_.next(out);
  if (s == SourceStatus::kEndOfStream) {
    std::lock_guard lock(mutex_);
    if (!receiver_error_.empty()) {
      error_ = receiver_error_;
      return SourceStatus::kError;
    }
  }
  if (s == SourceStatus::kTimeout)
    error_ = name_ + ": no frame from the camera within " + std::to_string(options_.frame_timeout_ms) + " ms";
  return s;
}

std::string SocketCameraSource::describe() const {
  return "HIL camera " + name_ + " (protocol " + std::to_string(reader_.major_version()) + "." +
         std::to_string(reader_.minor_version()) + ", queue " + std::to_string(options_.queue_frames) +
         " frames, drop-oldest)";
}

std::vector<CameraEpisode> SocketCameraSource::episodes() const {
  std::lock_guard lock(mutex_);
  return episodes_;
}

std::optional<CameraEpisode> SocketCameraSource::episode(std::int64_t number) const {
  std::lock_guard lock(mutex_);
  for (const CameraEpisode& e : episodes_)
    if (e.number == number) return e;
  return std::nullopt;
}

std::int64_t SocketCameraSource::frames_received() const {
  std::lock_guard lock(mutex_);
  return frames_received_;
}

bool SocketCameraSource::ended() const {
  std::lock_guard lock(mutex_);
  return ended_;
}

}  // namespace rapl::frames
