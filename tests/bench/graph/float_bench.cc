// Float encoders on ../shared/fixtures/resnet18-features.onnx at 112x112, one thread: OpenCV DNN
// fp32 (the reference the int8 encoder's speed target is measured against) and the project's
// FloatExecutor (the calibration / fidelity reference). Run:
// and the int8 encoder on the same file (BM_Int8Encoder). Run:
//   build/<dir>/bench/graph_float_bench --benchmark_min_time=2 --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "trainer/graph/float_executor.h"
#include "firmware/nn/encoder.h"
#include "trainer/export/quantize_graph.h"
#include "trainer/graph/onnx_import.h"

namespace {

std::filesystem::path fixture() {
  return std::filesystem::path(RAPL_SOURCE_DIR) / ".." / "shared" / "fixtures" / "resnet18-features.onnx";
}

cv::Mat test_frame() {
  cv::Mat f(112, 112, CV_8UC3);
  cv::RNG rng(1);
  rng.fill(f, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(f, f, cv::Size(5, 5), 2.0);
  return f;
}

constexpr double kResNet18Macs112 = 0.4545e9;  // multiply-accumulates per 112x112 frame

void BM_OpenCvDnnFp32_ResNet18_112(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::dnn::Net net = cv::dnn::readNetFromONNX(fixture().string());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const cv::Mat blob = cv::dnn::blobFromImage(test_frame(), 1.0 / 255, cv::Size(112, 112), cv::Scalar(), true, false);
  for (auto _ : state) {
    net.setInput(blob);
    cv::Mat out = net.forward();
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["GMAC/s"] = benchmark::Counter(kResNet18Macs112 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FloatExecutor_ResNet18_112(benchmark::State& state) {
  rapl::graph::FloatExecutor ex(rapl::graph::import_onnx(fixture()));
  const std::vector<float> x = rapl::graph::preprocess_frame(ex.graph(), test_frame());
  for (auto _ : state) {
    ex.run(x);
    benchmark::DoNotOptimize(ex.output().data());
  }
  state.counters["GMAC/s"] = benchmark::Counter(kResNet18Macs112 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The int8 encoder on the same ONNX file, calibrated (minmax, the export default) on 16 frames,
// with the best ISA and one thread: the issue's >= 3x target is against BM_OpenCvDnnFp32 above.
void BM_Int8Encoder_ResNet18_112(benchmark::State& state) {
  const rapl::graph::FloatGraph g = rapl::graph::import_onnx(fixture());
  std::vector<std::vector<float>> calib;
  for (int i = 0; i < 16; ++i) {
    cv::Mat f = test_frame();
    cv::RNG rng(100 + i);
    cv::Mat shift(f.size(), f.type());
    rng.fill(shift, cv::RNG::UNIFORM, 0, 64);
    calib.push_back(rapl::graph::preprocess_frame(g, f + shift));
  }
  const rapl::artifact::EncoderGraph q =
      rapl::exporting::calibrate_and_quantize(g, calib, rapl::exporting::CalibrationMethod::kMinMax, 100.0, 1);
  rapl::nn::Int8Encoder enc;
  std::string err;
  if (enc.init(q, rapl::nn::best_isa(), &err) != rapl::nn::EncoderStatus::kOk) {
    state.SkipWithError(err.c_str());
    return;
  }
  if (enc.set_input_real(calib.front()) != rapl::nn::EncoderStatus::kOk) {
    state.SkipWithError("input");
    return;
  }
  for (auto _ : state) {
    enc.run();
    benchmark::DoNotOptimize(enc.output().data());
  }
  state.SetLabel(rapl::nn::to_string(enc.isa()));
  state.counters["GMAC/s"] = benchmark::Counter(kResNet18Macs112 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ImportOnnx_ResNet18(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(rapl::graph::import_onnx(fixture()).ops.size());
}

BENCHMARK(BM_OpenCvDnnFp32_ResNet18_112)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FloatExecutor_ResNet18_112)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Int8Encoder_ResNet18_112)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ImportOnnx_ResNet18)->Unit(benchmark::kMillisecond);

}  // namespace
