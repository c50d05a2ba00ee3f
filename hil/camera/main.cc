// rapl-hil-camera: a simulated camera. Serves rendered episodes of a simulated world (2D pushing
// or tabletop arm) to one reader (rapl-runtime reward --source hil:...) over the camera protocol
// (shared/camera, docs/camera.md), with each frame's GT reward as a side channel. docs/hil.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "hil/camera/camera_server.h"
#include "shared/camera/stream_socket.h"

namespace {

using rapl::hil_camera::SlowReaderPolicy;

struct Args {
  std::string listen;
  rapl::hil_camera::SceneOptions scene;
  rapl::hil_camera::CameraOptions camera;
  std::string when_slow = "drop";
  bool no_gt = false;
  double accept_timeout_s = 0, stall_timeout_s = 10;
  int send_buffer_bytes = 0;
};

void add_options(CLI::App& app, Args* a) {
  app.add_option("--listen", a->listen, "socket to serve on: a path (Unix domain) or tcp:<host>:<port>")->required();
  app.add_option("--world", a->scene.world, "2d or arm")->capture_default_str();
  app.add_option("--task", a->scene.task, "2d: avoid, group; arm: group, clutter")->capture_default_str();
  app.add_option("--embodiment", a->scene.embodiment, "2d: short-stick, medium-stick, gripper; arm: panda, iiwa");
  app.add_option("--behaviour", a->scene.behaviour, "mixed, expert, or one behaviour tag of the task")->capture_default_str();
  app.add_option("--episodes", a->camera.episodes, "episodes to serve")->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--length", a->scene.length, "frames per episode (0: the world's default)")->check(CLI::Range(0, 100000));
  app.add_option("--image-size", a->scene.image_size, "frame size, pixels, square")->capture_default_str();
  app.add_option("--seed", a->scene.seed, "seed of every random choice (episode k uses its fork k)")->capture_default_str();
  app.add_option("--fps", a->camera.fps, "frames per second of wall time (0: as fast as the reader takes them)")
      ->check(CLI::Range(0.0, 10000.0))->capture_default_str();
  app.add_option("--when-slow", a->when_slow, "slow reader: drop (the oldest queued frame, like a camera) or block")
      ->check(CLI::IsMember({"drop", "block"}))->capture_default_str();
  app.add_option("--queue-frames", a->camera.queue_frames, "frames held for a slow reader, at most")
      ->check(CLI::Range(1, 1024))->capture_default_str();
  app.add_flag("--no-gt", a->no_gt, "do not send the GT reward side channel");
  app.add_option("--accept-timeout-s", a->accept_timeout_s, "give up when no reader connects within this (0: wait forever)");
  app.add_option("--stall-timeout-s", a->stall_timeout_s, "give up when a write makes no progress this long (0: never)")
      ->capture_default_str();
  app.add_option("--send-buffer-bytes", a->send_buffer_bytes, "socket send buffer (0: the system's default)");
}

// Prints "rapl-hil-camera: <message>" to stderr; returns the exit code.
int fail(int code, const std::string& message) {
  std::cerr << "rapl-hil-camera: " << message << "\n";
  return code;
}

long vm_hwm_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  long kb = 0;
  while (std::getline(in, line))
    if (std::sscanf(line.c_str(), "VmHWM: %ld kB", &kb) == 1) return kb;
  return 0;
}

// Socket options of the accepted connection; *error on failure.
bool configure_client(int fd, const Args& a, std::string* error) {
  if (a.stall_timeout_s > 0 && !rapl::camera::set_send_timeout(fd, static_cast<int>(a.stall_timeout_s * 1000), error))
    return false;
  return a.send_buffer_bytes <= 0 || rapl::camera::set_send_buffer(fd, a.send_buffer_bytes, error);
}

void print_result(const rapl::hil_camera::CameraResult& r) {
  std::printf(
      "rapl-hil-camera: %lld episodes, %lld frames rendered, %lld sent, %lld dropped; queue high-water %zu frames "
      "(%zu bytes), %zu frame buffers; VmHWM %ld kB\n",
      static_cast<long long>(r.episodes_begun), static_cast<long long>(r.frames_rendered),
      static_cast<long long>(r.frames_sent), static_cast<long long>(r.frames_rendered - r.frames_sent),
      r.queue.max_queued_frames, r.queue.max_queued_bytes, r.queue.buffers_allocated, vm_hwm_kb());
  std::fflush(stdout);
}

int run(Args& a) {
  a.camera.policy = a.when_slow == "block" ? SlowReaderPolicy::kBlock : SlowReaderPolicy::kDrop;
  a.camera.gt_side_channel = !a.no_gt;
  std::unique_ptr<rapl::hil_camera::SimulatedScene> scene;
  try {
    scene = rapl::hil_camera::make_scene(a.scene);
  } catch (const std::exception& e) {
    return fail(2, e.what());
  }
  rapl::camera::Endpoint ep;
  std::string err;
  if (!rapl::camera::parse_endpoint(a.listen, &ep, &err)) return fail(2, "--listen " + err);
  rapl::camera::UniqueFd listener = rapl::camera::listen_on(ep, &err);
  if (!listener) return fail(2, err);
  if (ep.kind == rapl::camera::Endpoint::Kind::kTcp) ep.port = rapl::camera::bound_tcp_port(listener.get());
  std::printf("rapl-hil-camera: listening on %s: %s, %d episodes, fps %g, %s when the reader is slow (queue %zu frames)\n",
              ep.describe().c_str(), scene->describe().c_str(), a.camera.episodes, a.camera.fps, a.when_slow.c_str(),
              a.camera.queue_frames);
  std::fflush(stdout);
  const int accept_ms = a.accept_timeout_s > 0 ? static_cast<int>(a.accept_timeout_s * 1000) : -1;
  rapl::camera::UniqueFd client = rapl::camera::accept_client(listener.get(), accept_ms, &err);
  if (ep.kind == rapl::camera::Endpoint::Kind::kUnix) unlink(ep.path.c_str());  // one reader per run
  if (!client || !configure_client(client.get(), a, &err)) return fail(1, err);
  a.camera.on_simulation_done = [](std::int64_t rendered, std::int64_t dropped) {
    std::printf("rapl-hil-camera: simulation done: %lld frames rendered, %lld dropped so far\n",
                static_cast<long long>(rendered), static_cast<long long>(dropped));
    std::fflush(stdout);
  };
  rapl::hil_camera::CameraServer server(*scene, a.camera);
  const rapl::hil_camera::CameraResult r = server.serve(client.get());
  print_result(r);
  return r.ok ? 0 : fail(1, r.error);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapl-hil-camera: a simulated camera serving rendered episodes over the camera protocol"};
  Args args;
  add_options(app, &args);
  CLI11_PARSE(app, argc, argv);
  try {
    return run(args);
  } catch (const std::exception& e) {
    return fail(2, std::string("error: ") + e.what());
  }
}
