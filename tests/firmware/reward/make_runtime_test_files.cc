// Writes the files the rapl-runtime CLI test uses into DIR: a synthetic artifact and broken copies
// of it (truncated, a flipped payload byte, wrong magic), FFV1 videos as the datasets store
// episodes (one with an all-black frame, one longer than the artifact's max_frames, one cut in
// half) and an image folder. With --default-backbone it writes only DIR/default.rapl: the default
// backbone's size (synthetic_artifact.h) and DIR/ep112.avi (a 50-frame 112x112 episode), for
// `rapl-runtime bench` and the memory figures of docs/runtime.md.
//   make_runtime_test_files DIR [--default-backbone]
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/firmware/reward/synthetic_artifact.h"

namespace {

using rapl::reward::testing::scene_frame;

cv::Mat frame_mat(int w, int h, double phase, double variant) {
  const std::vector<std::uint8_t> f = scene_frame(w, h, phase, variant);
  return cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(f.data())).clone();
}

bool write_video(const std::string& path, int n, int w, int h, int black_frame) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 8.0, cv::Size(w, h), true);
  if (!writer.isOpened()) return false;
  for (int t = 0; t < n; ++t)
    writer.write(t == black_frame ? cv::Mat(h, w, CV_8UC3, cv::Scalar::all(0)) : frame_mat(w, h, t / double(n - 1), 0.3));
  return true;
}

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), {});
}

void write_all(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

int fail(const std::string& what) {
  std::fprintf(stderr, "make_runtime_test_files: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return fail("usage: make_runtime_test_files DIR [--default-backbone]");
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  std::string err;
  if (argc > 2 && std::string(argv[2]) == "--default-backbone") {
    const auto a = rapl::reward::testing::make_synthetic_artifact(rapl::reward::testing::default_backbone_spec());
    if (!rapl::artifact::write_artifact_file(a, dir + "/default.rapl", &err)) return fail(err);
    if (!write_video(dir + "/ep112.avi", 50, 112, 112, -1)) return fail("cannot write FFV1 video");
    return 0;
  }
  rapl::reward::testing::SyntheticSpec spec;
  spec.max_frames = 30;
  spec.reward_scale = 10.0;
  spec.reward_offset = 20.0;
  const auto a = rapl::reward::testing::make_synthetic_artifact(spec);
  const std::string robot = dir + "/robot.rapl";
  if (!rapl::artifact::write_artifact_file(a, robot, &err)) return fail(err);
  std::vector<std::uint8_t> bytes = read_all(robot);
  write_all(dir + "/truncated.rapl", std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + bytes.size() / 2));
  std::vector<std::uint8_t> corrupt = bytes;
  corrupt[corrupt.size() - 100] ^= 0x5A;  // inside the last section's payload
  write_all(dir + "/corrupt.rapl", corrupt);
  std::vector<std::uint8_t> magic = bytes;
  magic[0] = 'X';
  write_all(dir + "/badmagic.rapl", magic);

  if (!write_video(dir + "/ep.avi", 20, 64, 48, 5)) return fail("cannot write FFV1 video");
  if (!write_video(dir + "/long.avi", 34, 64, 48, -1)) return fail("cannot write FFV1 video");
  write_video(dir + "/full.avi", 20, 64, 48, -1);
  const std::vector<std::uint8_t> full = read_all(dir + "/full.avi");
  write_all(dir + "/cut.avi", std::vector<std::uint8_t>(full.begin(), full.begin() + full.size() / 2));
  std::filesystem::create_directories(dir + "/images");
  for (int t = 0; t < 10; ++t) {
    char name[64];
    std::snprintf(name, sizeof(name), "/images/frame-%04d.png", t);
    cv::imwrite(dir + name, frame_mat(80, 60, t / 9.0, 0.0));
  }
  std::ofstream(dir + "/images/README.txt") << "not an image";
  return 0;
}
