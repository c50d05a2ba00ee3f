// The fidelity target on the ResNet-18 ONNX fixture: the int8 encoder produced by the
// export's calibration + quantization follows the float graph (cosine >= 0.99 mean on frames
// the calibration never saw).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "firmware/nn/encoder.h"
#include "tests/trainer/graph/graph_test_util.h"
#include "trainer/export/quantize_graph.h"
#include "trainer/graph/float_executor.h"
#include "trainer/graph/onnx_import.h"

namespace rapl::exporting {
namespace {

TEST(OnnxFidelity, ResNet18FixtureInt8FollowsFloat) {
  const graph::FloatGraph g = graph::import_onnx(graph::test_util::resnet18_fixture());
  std::vector<std::vector<float>> calib;
  for (unsigned i = 0; i < 24; ++i) calib.push_back(graph::preprocess_frame(g, graph::test_util::scene_frame(112, 112, i)));
  for (CalibrationMethod method : {CalibrationMethod::kMinMax, CalibrationMethod::kPercentile}) {
    const artifact::EncoderGraph q = calibrate_and_quantize(g, calib, method, 99.99, 1);
    nn::Int8Encoder enc;
    std::string err;
    ASSERT_EQ(enc.init(q, nn::best_isa(), &err), nn::EncoderStatus::kOk) << err;
    graph::FloatExecutor ex(g);
    std::vector<float> out(enc.output_elements());
    double sum = 0, min_cos = 1;
    const int n = 12;
    for (unsigned i = 1000; i < 1000 + n; ++i) {
      const std::vector<float> x = graph::preprocess_frame(g, graph::test_util::scene_frame(112, 112, i));
      ex.run(x);
      ASSERT_EQ(enc.set_input_real(x), nn::EncoderStatus::kOk);
      enc.run();
      enc.output_real(out);
      const auto want = ex.output();
      double ab = 0, aa = 0, bb = 0;
      for (std::size_t k = 0; k < out.size(); ++k) ab += out[k] * want[k], aa += out[k] * out[k], bb += want[k] * want[k];
      const double c = ab / std::sqrt(aa * bb);
      sum += c;
      min_cos = std::min(min_cos, c);
    }
    std::printf("[ figures ] ResNet-18 fixture, %s: int8 vs float cosine mean %.5f, min %.5f over %d frames\n",
                to_string(method), sum / n, min_cos, n);
    EXPECT_GT(sum / n, 0.99) << to_string(method);
  }
}

}  // namespace
}  // namespace rapl::exporting
