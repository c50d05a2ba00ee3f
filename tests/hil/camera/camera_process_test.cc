// rapl-hil-camera as a process with a reader that connects and then never reads: the camera keeps
// rendering every episode (dropping frames, like a camera), its queue and memory stay bounded
// however many frames it renders, and with --when-slow block it gives up after --stall-timeout-s.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <regex>

#include "shared/camera/stream_socket.h"
#include "tests/support/temp_dir.h"

extern char** environ;

namespace rapl::hil_camera {
namespace {

// A running rapl-hil-camera with its stdout on a pipe.
class CameraProcess {
 public:
  explicit CameraProcess(std::vector<std::string> args) {
    args.insert(args.begin(), RAPL_HIL_CAMERA);
    int fds[2];
    EXPECT_EQ(pipe(fds), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fdopen(fds[0], "r");
  }
  ~CameraProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_) fclose(out_);
  }
  // Reads output lines until one contains `what` (false at end of output).
  bool read_until(const std::string& what, std::string* line) {
    char buf[4096];
    while (std::fgets(buf, sizeof buf, out_)) {
      output_ += buf;
      if (std::string(buf).find(what) != std::string::npos) return *line = buf, true;
    }
    return false;
  }
  // Waits for exit; returns the exit code and appends the rest of the output.
  int wait() {
    std::string ignored;
    read_until("\x01never", &ignored);
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  long vm_hwm_kb() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string l;
    long kb = 0;
    while (std::getline(in, l))
      if (std::sscanf(l.c_str(), "VmHWM: %ld kB", &kb) == 1) return kb;
    return 0;
  }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  FILE* out_ = nullptr;
  std::string output_;
};

// Connects and reads only the 16-byte stream header, then nothing.
camera::UniqueFd stalled_reader(const std::string& path) {
  camera::Endpoint ep;
  std::string err;
  EXPECT_TRUE(camera::parse_endpoint(path, &ep, &err));
  camera::UniqueFd fd = camera::connect_to(ep, 30000, &err);
  EXPECT_TRUE(fd) << err;
  std::uint8_t header[16];
  EXPECT_EQ(recv(fd.get(), header, sizeof header, MSG_WAITALL), 16);
  return fd;
}

struct StalledRun {
  long vm_hwm_kb = 0;
  int exit_code = -1;
  std::string summary;
};

StalledRun run_stalled(const testing_support::TempDir& dir, int episodes) {
  const std::string path = (dir / ("c" + std::to_string(episodes) + ".sock")).string();
  CameraProcess cam({"--listen", path, "--episodes", std::to_string(episodes), "--fps", "0", "--when-slow", "drop",
                     "--queue-frames", "4", "--seed", "1", "--accept-timeout-s", "60", "--stall-timeout-s", "0"});
  camera::UniqueFd reader = stalled_reader(path);
  StalledRun r;
  std::string line;
  EXPECT_TRUE(cam.read_until("simulation done", &line)) << cam.output();
  EXPECT_NE(line.find(std::to_string(episodes * 50) + " frames rendered"), std::string::npos) << line;
  r.vm_hwm_kb = cam.vm_hwm_kb();  // every frame is rendered; the camera is still alive
  reader.reset();                 // the reader goes away: the camera's pending write fails
  r.exit_code = cam.wait();
  r.summary = cam.output();
  return r;
}

TEST(CameraProcess, StalledReaderDoesNotGrowTheCameraOrStopIt) {
  testing_support::TempDir dir;
  const StalledRun small = run_stalled(dir, 4), large = run_stalled(dir, 40);
  for (const StalledRun* r : {&small, &large}) {
    EXPECT_EQ(r->exit_code, 1) << r->summary;
    EXPECT_NE(r->summary.find("reader disconnected"), std::string::npos) << r->summary;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r->summary, m, std::regex("queue high-water (\\d+) frames \\((\\d+) bytes\\), (\\d+) frame buffers")))
        << r->summary;
    EXPECT_LE(std::stol(m[1]), 4);
    EXPECT_LE(std::stol(m[3]), 6) << "at most queue + one being filled + one being sent";
  }
  EXPECT_NE(large.summary.find("40 episodes, 2000 frames rendered"), std::string::npos) << large.summary;
  // 2000 frames of 112x112x3 are 75 MB: had they been queued, the peak would show it.
  ASSERT_GT(small.vm_hwm_kb, 0) << "VmHWM of the camera process not read";
  EXPECT_LT(large.vm_hwm_kb, small.vm_hwm_kb + 8 * 1024) << "small " << small.vm_hwm_kb << " kB, large "
                                                          << large.vm_hwm_kb << " kB";
}

TEST(CameraProcess, BlockingCameraGivesUpOnAStalledReader) {
  testing_support::TempDir dir;
  const std::string path = (dir / "b.sock").string();
  CameraProcess cam({"--listen", path, "--episodes", "5", "--fps", "0", "--when-slow", "block", "--queue-frames", "2",
                     "--accept-timeout-s", "60", "--stall-timeout-s", "0.5", "--send-buffer-bytes", "4096"});
  camera::UniqueFd reader = stalled_reader(path);
  EXPECT_EQ(cam.wait(), 1) << cam.output();
  EXPECT_NE(cam.output().find("reader stalled"), std::string::npos) << cam.output();
  EXPECT_EQ(cam.output().find("simulation done"), std::string::npos) << "a blocking camera waits for its reader";
}

TEST(CameraProcess, NoReaderWithinTheAcceptTimeout) {
  testing_support::TempDir dir;
  CameraProcess cam({"--listen", (dir / "n.sock").string(), "--accept-timeout-s", "0.2"});
  EXPECT_EQ(cam.wait(), 1);
  EXPECT_NE(cam.output().find("no reader connected within 200 ms"), std::string::npos) << cam.output();
}

TEST(CameraProcess, BadOptionsExitTwoNamingThem) {
  CameraProcess bad_world({"--listen", "/tmp/unused.sock", "--world", "moon"});
  EXPECT_EQ(bad_world.wait(), 2);
  EXPECT_NE(bad_world.output().find("unknown world 'moon' (valid: 2d, arm)"), std::string::npos) << bad_world.output();
  CameraProcess bad_listen({"--listen", "tcp:localhost:port"});
  EXPECT_EQ(bad_listen.wait(), 2);
  EXPECT_NE(bad_listen.output().find("is not a number"), std::string::npos) << bad_listen.output();
}

}  // namespace
}  // namespace rapl::hil_camera
