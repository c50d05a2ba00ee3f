#pragma once
/// @file
/// The stream sockets the camera protocol travels on: a Unix domain socket (a path) or TCP
/// (host:port), POSIX only. Both ends use it: the simulated camera (hil/camera) listens, the
/// runtime's source (firmware/frames/socket_camera_source.h) connects.
///
/// Endpoint syntax: "/run/cam.sock" or "unix:/run/cam.sock"; "tcp:127.0.0.1:5600".
///
/// Usage:
///   rapl::camera::Endpoint ep;
///   std::string err;
///   if (!rapl::camera::parse_endpoint("tcp:127.0.0.1:5600", &ep, &err)) fail(err);
///   rapl::camera::UniqueFd fd = rapl::camera::connect_to(ep, 5000, &err);
///   if (!fd) fail(err);
///   rapl::camera::FdByteSource in(fd.get());
#include <cstdint>
#include <string>

#include "shared/camera/camera_stream_reader.h"

namespace rapl::camera {

struct Endpoint {
  enum class Kind { kUnix, kTcp };
  Kind kind = Kind::kUnix;
  std::string path;  ///< kUnix
  std::string host;  ///< kTcp
  int port = 0;      ///< kTcp
  /// "unix:/run/cam.sock" / "tcp:127.0.0.1:5600".
  std::string describe() const;
};
/// @return false with *error naming the problem (empty, unknown kind, bad port, path too long).
bool parse_endpoint(const std::string& spec, Endpoint* out, std::string* error);

/// An owned file descriptor, closed on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(o.release()) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }
  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }
  int release();
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

/// Listens (backlog 1). A stale Unix socket file at the path is replaced.
UniqueFd listen_on(const Endpoint& ep, std::string* error);
/// The port a TCP listener is bound to (for port 0 = any), or -1.
int bound_tcp_port(int listen_fd);
/// Waits up to timeout_ms (< 0: forever) for a client. Fails with *error on timeout.
UniqueFd accept_client(int listen_fd, int timeout_ms, std::string* error);
/// Connects, retrying while the camera is not there yet (no socket file, connection refused)
/// for up to timeout_ms, so a reader may start before the camera has bound its socket.
UniqueFd connect_to(const Endpoint& ep, int timeout_ms, std::string* error);

/// Sends all n bytes (no SIGPIPE). With a send timeout set (set_send_timeout), a write that
/// makes no progress for that long fails with "reader stalled". @return false with *error.
bool write_all(int fd, const std::uint8_t* data, std::size_t n, std::string* error);
/// SO_SNDTIMEO; 0 = wait forever.
bool set_send_timeout(int fd, int timeout_ms, std::string* error);
/// SO_SNDBUF (the kernel may round it); a small buffer makes a camera feel a slow reader sooner.
bool set_send_buffer(int fd, int bytes, std::string* error);

/// A ByteSource over a connected socket (retries EINTR). Does not own the descriptor.
class FdByteSource : public ByteSource {
 public:
  explicit FdByteSource(int fd) : fd_(fd) {}
  long read_some(std::uint8_t* dst, std::size_t n, std::string* error) override;

 private:
  int fd_;
};

}  // namespace rapl::camera
