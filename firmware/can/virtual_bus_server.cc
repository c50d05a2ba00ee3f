#include "firmware/can/virtual_bus_server.h"

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>

#include "firmware/can/virtual_bus_protocol.h"

namespace rapl::can {
namespace {

std::int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

VirtualBusServer::~VirtualBusServer() {
  stop();
  close_all();
}

bool VirtualBusServer::listen(const std::string& path, std::string* error) {
  auto fail = [&](const char* what) {
    if (error) *error = std::string("virtual bus ") + path + ": " + what + ": " + std::strerror(errno);
    if (listen_fd_ >= 0) ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  };
  sockaddr_un addr{};
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    errno = ENAMETOOLONG;
    return fail("socket path empty or too long");
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) return fail("socket");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  // For AF_UNIX SOCK_SEQPACKET the listen backlog also bounds how many records may wait in
  // each accepted client's receive queue: a small one makes a briefly descheduled receiver
  // lose frames. SOMAXCONN (capped by net.core.somaxconn, 4096 here) lets it lag that far.
  if (::listen(listen_fd_, SOMAXCONN) < 0) return fail("listen");
  path_ = path;
  return true;
}

void VirtualBusServer::handle_client(std::size_t index) {
  vbus::Record r;
  const ssize_t n = ::recv(clients_[index].fd, &r, sizeof r, MSG_DONTWAIT);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
  if (n <= 0 || n != static_cast<ssize_t>(sizeof r) || r.magic != vbus::kMagic ||
      r.version != vbus::kVersion) {
    // Closed, or a peer that does not speak this protocol: drop the connection.
    ::close(clients_[index].fd);
    clients_[index].fd = -1;
    return;
  }
  Client& sender = clients_[index];
  if (r.type == vbus::kHello) {
    sender.hello = true;
    sender.receive_own = (r.flags & vbus::kHelloReceiveOwn) != 0;
    // The acknowledgement takes its place in the bus order: the client sees every record
    // ordered after it (connect() returns once it arrives).
    vbus::Record ack;
    ack.type = vbus::kHello;
    ack.timestamp_us = wall_us();
    ack.sequence = sequence_;
    ::send(sender.fd, &ack, sizeof ack, MSG_DONTWAIT | MSG_NOSIGNAL);
    return;
  }
  if (r.type != vbus::kFrame && r.type != vbus::kEvent) return;
  r.timestamp_us = wall_us();
  r.sequence = ++sequence_;
  // Counted before it goes out: a client that has received a frame sees it counted.
  if (r.type == vbus::kFrame) frames_routed_.fetch_add(1);
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    Client& c = clients_[i];
    if (c.fd < 0) continue;
    if (i == index && !c.receive_own) continue;
    vbus::Record out = r;
    if (r.type == vbus::kFrame) out.count = c.lost;
    const ssize_t w = ::send(c.fd, &out, sizeof out, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (w == static_cast<ssize_t>(sizeof out)) {
      if (r.type == vbus::kFrame) c.lost = 0;
    } else if (w < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
      ++c.lost;
      frames_dropped_.fetch_add(1);
    }
  }
}

void VirtualBusServer::run(const std::atomic<bool>& stop_flag) {
  std::vector<pollfd> fds;
  while (!stop_flag.load() && !stop_.load()) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const Client& c : clients_) fds.push_back({c.fd, POLLIN, 0});
    const int k = ::poll(fds.data(), fds.size(), 50);
    if (k <= 0) continue;
    // Clients first, in connection order: frames that arrived together are ordered by client.
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      const short re = fds[i + 1].revents;
      if (re & POLLIN) {
        // Drain what this client has queued, bounded so that one client cannot starve others.
        for (int burst = 0; burst < 64 && clients_[i].fd >= 0; ++burst) {
          pollfd one{clients_[i].fd, POLLIN, 0};
          if (burst > 0 && ::poll(&one, 1, 0) <= 0) break;
          handle_client(i);
        }
      } else if (re & (POLLHUP | POLLERR | POLLNVAL)) {
        ::close(clients_[i].fd);
        clients_[i].fd = -1;
      }
    }
    std::size_t w = 0;
    for (std::size_t i = 0; i < clients_.size(); ++i)
      if (clients_[i].fd >= 0) clients_[w++] = clients_[i];
    clients_.resize(w);
    if (fds[0].revents & POLLIN) {
      for (;;) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (fd < 0) break;
        const int buf = 1 << 20;
        ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
        clients_.push_back(Client{fd, false, false, 0});
      }
    }
    clients_count_.store(static_cast<int>(clients_.size()));
  }
}

void VirtualBusServer::start() {
  stop_.store(false);
  thread_ = std::thread([this] {
    std::atomic<bool> never{false};
    run(never);
  });
}

void VirtualBusServer::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void VirtualBusServer::close_all() {
  for (Client& c : clients_)
    if (c.fd >= 0) ::close(c.fd);
  clients_.clear();
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    ::unlink(path_.c_str());
  }
  listen_fd_ = -1;
}

}  // namespace rapl::can
