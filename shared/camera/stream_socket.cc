#include "shared/camera/stream_socket.h"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace rapl::camera {
namespace {

std::string errno_text() { return std::strerror(errno); }

bool fill_unix_address(const std::string& path, sockaddr_un* a, std::string* error) {
  std::memset(a, 0, sizeof *a);
  a->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a->sun_path) {
    *error = "socket path '" + path + "' is empty or longer than " + std::to_string(sizeof a->sun_path - 1) + " bytes";
    return false;
  }
  std::memcpy(a->sun_path, path.c_str(), path.size() + 1);
  return true;
}

// getaddrinfo for a TCP endpoint; the caller frees the list.
addrinfo* resolve(const Endpoint& ep, bool passive, std::string* error) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  if (passive) hints.ai_flags = AI_PASSIVE;
  addrinfo* list = nullptr;
  const int rc = getaddrinfo(ep.host.c_str(), std::to_string(ep.port).c_str(), &hints, &list);
  if (rc != 0) {
    *error = ep.describe() + ": cannot resolve host: " + gai_strerror(rc);
    return nullptr;
  }
  return list;
}

// One connection attempt. *retry is set when the camera may simply not be there yet.
UniqueFd try_connect(const Endpoint& ep, bool* retry, std::string* error) {
  *retry = false;
  if (ep.kind == Endpoint::Kind::kUnix) {
    sockaddr_un a;
    if (!fill_unix_address(ep.path, &a, error)) return {};
    UniqueFd fd(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (!fd) return *error = "socket(): " + errno_text(), UniqueFd{};
    if (connect(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    *retry = errno == ENOENT || errno == ECONNREFUSED;
    *error = ep.path + ": cannot connect: " + errno_text();
    return {};
  }
  addrinfo* list = resolve(ep, false, error);
  if (!list) return {};
  UniqueFd result;
  for (addrinfo* ai = list; ai && !result; ai = ai->ai_next) {
    UniqueFd fd(socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol));
    if (fd && connect(fd.get(), ai->ai_addr, ai->ai_addrlen) == 0) result = std::move(fd);
    else {
      *retry = errno == ECONNREFUSED;
      *error = ep.describe() + ": cannot connect: " + errno_text();
    }
  }
  freeaddrinfo(list);
  return result;
}

}  // namespace

std::string Endpoint::describe() const {
  return kind == Kind::kUnix ? "unix:" + path : "tcp:" + host + ":" + std::to_string(port);
}

bool parse_endpoint(const std::string& spec, Endpoint* out, std::string* error) {
  *out = Endpoint{};
  if (spec.rfind("tcp:", 0) == 0) {
    const std::string rest = spec.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0) {
      *error = "'" + spec + "': expected tcp:<host>:<port>";
      return false;
    }
    out->kind = Endpoint::Kind::kTcp;
    out->host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p < 0 || p > 65535) {
      *error = "'" + spec + "': port '" + port + "' is not a number in [0, 65535]";
      return false;
    }
    out->port = static_cast<int>(p);
    return true;
  }
  const std::string path = spec.rfind("unix:", 0) == 0 ? spec.substr(5) : spec;
  sockaddr_un a;
  if (!fill_unix_address(path, &a, error)) return false;
  out->path = path;
  return true;
}

UniqueFd& UniqueFd::operator=(UniqueFd&& o) noexcept {
  if (this != &o) reset(o.release());
  return *this;
}

int UniqueFd::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void UniqueFd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

UniqueFd listen_on(const Endpoint& ep, std::string* error) {
  UniqueFd fd;
  if (ep.kind == Endpoint::Kind::kUnix) {
    sockaddr_un a;
    if (!fill_unix_address(ep.path, &a, error)) return {};
    struct stat st;
    if (lstat(ep.path.c_str(), &st) == 0) {
      if (!S_ISSOCK(st.st_mode)) return *error = ep.path + ": exists and is not a socket", UniqueFd{};
      unlink(ep.path.c_str());  // a stale socket of an earlier run
    }
    fd.reset(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (!fd || bind(fd.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      return *error = ep.path + ": cannot bind: " + errno_text(), UniqueFd{};
  } else {
    addrinfo* list = resolve(ep, true, error);
    if (!list) return {};
    fd.reset(socket(list->ai_family, list->ai_socktype | SOCK_CLOEXEC, list->ai_protocol));
    const int one = 1;
    if (fd) setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const bool bound = fd && bind(fd.get(), list->ai_addr, list->ai_addrlen) == 0;
    freeaddrinfo(list);
    if (!bound) return *error = ep.describe() + ": cannot bind: " + errno_text(), UniqueFd{};
  }
  if (listen(fd.get(), 1) != 0) return *error = ep.describe() + ": cannot listen: " + errno_text(), UniqueFd{};
  return fd;
}

int bound_tcp_port(int listen_fd) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (getsockname(listen_fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) return -1;
  if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
  if (a.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port);
  return -1;
}

UniqueFd accept_client(int listen_fd, int timeout_ms, std::string* error) {
  pollfd p{listen_fd, POLLIN, 0};
  int rc;
  while ((rc = poll(&p, 1, timeout_ms)) < 0 && errno == EINTR) {
  }
  if (rc == 0) return *error = "no reader connected within " + std::to_string(timeout_ms) + " ms", UniqueFd{};
  if (rc < 0) return *error = "poll(): " + errno_text(), UniqueFd{};
  UniqueFd fd(accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC));
  if (!fd) *error = "accept(): " + errno_text();
  return fd;
}

UniqueFd connect_to(const Endpoint& ep, int timeout_ms, std::string* error) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  for (;;) {
    bool retry = false;
    UniqueFd fd = try_connect(ep, &retry, error);
    if (fd || !retry) return fd;
    if (std::chrono::steady_clock::now() >= deadline) {
      *error += " (waited " + std::to_string(timeout_ms) + " ms; is rapl-hil-camera running?)";
      return {};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool write_all(int fd, const std::uint8_t* data, std::size_t n, std::string* error) {
  while (n > 0) {
    const ssize_t k = send(fd, data, n, MSG_NOSIGNAL);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK)
        *error = "reader stalled (no progress within the send timeout)";
      else if (errno == EPIPE || errno == ECONNRESET)
        *error = "reader disconnected";
      else
        *error = "send(): " + errno_text();
      return false;
    }
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

bool set_send_timeout(int fd, int timeout_ms, std::string* error) {
  timeval tv{};
  tv.tv_sec = timeout_ms / 1000;
  tv.tv_usec = (timeout_ms % 1000) * 1000;
  if (setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv) == 0) return true;
  *error = "SO_SNDTIMEO: " + errno_text();
  return false;
}

bool set_send_buffer(int fd, int bytes, std::string* error) {
  if (setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes) == 0) return true;
  *error = "SO_SNDBUF: " + errno_text();
  return false;
}

long FdByteSource::read_some(std::uint8_t* dst, std::size_t n, std::string* error) {
  for (;;) {
    const ssize_t k = recv(fd_, dst, n, 0);
    if (k >= 0) return static_cast<long>(k);
    if (errno == EINTR) continue;
    *error = errno == ECONNRESET ? "connection reset by the camera" : "recv(): " + errno_text();
    return -1;
  }
}

}  // namespace rapl::camera
