// The camera protocol's sockets (shared/camera/stream_socket.h): endpoint syntax, and a stream
// sent over a Unix and a TCP loopback connection read back by the reader.
#include <gtest/gtest.h>

#include <sys/socket.h>

#include <thread>

#include "shared/camera/camera_encoder.h"
#include "shared/camera/stream_socket.h"
#include "tests/support/temp_dir.h"

namespace rapl::camera {
namespace {

TEST(StreamSocket, ParsesEndpoints) {
  Endpoint ep;
  std::string err;
  ASSERT_TRUE(parse_endpoint("/tmp/cam.sock", &ep, &err));
  EXPECT_EQ(ep.kind, Endpoint::Kind::kUnix);
  EXPECT_EQ(ep.describe(), "unix:/tmp/cam.sock");
  ASSERT_TRUE(parse_endpoint("unix:/tmp/cam.sock", &ep, &err));
  EXPECT_EQ(ep.path, "/tmp/cam.sock");
  ASSERT_TRUE(parse_endpoint("tcp:127.0.0.1:5600", &ep, &err));
  EXPECT_EQ(ep.kind, Endpoint::Kind::kTcp);
  EXPECT_EQ(ep.host, "127.0.0.1");
  EXPECT_EQ(ep.port, 5600);
  EXPECT_FALSE(parse_endpoint("tcp:127.0.0.1:http", &ep, &err));
  EXPECT_EQ(err, "'tcp:127.0.0.1:http': port 'http' is not a number in [0, 65535]");
  EXPECT_FALSE(parse_endpoint("tcp:5600", &ep, &err));
  EXPECT_EQ(err, "'tcp:5600': expected tcp:<host>:<port>");
  EXPECT_FALSE(parse_endpoint("", &ep, &err));
  EXPECT_FALSE(parse_endpoint("/" + std::string(200, 'x'), &ep, &err));
  EXPECT_NE(err.find("longer than 107 bytes"), std::string::npos);
}

TEST(StreamSocket, MissingCameraIsNamedAfterTheWait) {
  testing_support::TempDir dir;
  Endpoint ep;
  std::string err;
  ASSERT_TRUE(parse_endpoint((dir / "none.sock").string(), &ep, &err));
  EXPECT_FALSE(connect_to(ep, 50, &err));
  EXPECT_NE(err.find("none.sock: cannot connect: No such file or directory (waited 50 ms; is rapl-hil-camera running?)"),
            std::string::npos)
      << err;
}

// Serves a one-frame stream on `ep` and reads it back; returns the reader's error or "".
std::string loopback(Endpoint ep) {
  std::string err;
  UniqueFd listener = listen_on(ep, &err);
  if (!listener) return "listen: " + err;
  if (ep.kind == Endpoint::Kind::kTcp) ep.port = bound_tcp_port(listener.get());
  std::vector<std::uint8_t> s;
  append_stream_header(&s);
  append_episode_begin(&s, {0, "e"}, &err);
  FrameHeader h;
  h.width = 64, h.height = 48, h.channels = 3;
  const std::vector<std::uint8_t> px(64 * 48 * 3, 9);
  append_frame(&s, h, px.data(), 64 * 3, {}, &err);
  append_episode_end(&s, {0, 1, 0});
  append_end_of_stream(&s, {1, 1, 0});
  std::thread camera([&] {
    std::string e;
    UniqueFd client = accept_client(listener.get(), 10000, &e);
    if (client) write_all(client.get(), s.data(), s.size(), &e);
  });
  UniqueFd fd = connect_to(ep, 10000, &err);
  if (!fd) {
    camera.join();
    return "connect: " + err;
  }
  FdByteSource in(fd.get());
  CameraStreamReader r(in, ep.describe());
  Message m;
  int frames = 0;
  ReadResult res;
  while ((res = r.next(&m)) == ReadResult::kMessage) frames += m.type == MessageType::kFrame && m.pixels[100] == 9;
  camera.join();
  if (res != ReadResult::kEndOfStream) return r.error();
  return frames == 1 ? "" : "frames: " + std::to_string(frames);
}

TEST(StreamSocket, UnixLoopback) {
  testing_support::TempDir dir;
  Endpoint ep;
  std::string err;
  ASSERT_TRUE(parse_endpoint((dir / "c.sock").string(), &ep, &err));
  EXPECT_EQ(loopback(ep), "");
  EXPECT_EQ(loopback(ep), "") << "a stale socket file of an earlier run is replaced";
}

TEST(StreamSocket, TcpLoopback) {
  Endpoint ep;
  std::string err;
  ASSERT_TRUE(parse_endpoint("tcp:127.0.0.1:0", &ep, &err));
  EXPECT_EQ(loopback(ep), "");
}

TEST(StreamSocket, WriteToAClosedReaderFailsWithoutSignal) {
  int sv[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  UniqueFd a(sv[0]), b(sv[1]);
  b.reset();
  const std::uint8_t x[4] = {1, 2, 3, 4};
  std::string err;
  EXPECT_FALSE(write_all(a.get(), x, sizeof x, &err));  // no SIGPIPE: the test process survives
  EXPECT_EQ(err, "reader disconnected");
}

}  // namespace
}  // namespace rapl::camera
