#pragma once
/// @file
/// Plain C++ float reference run of a FloatGraph (one image, NHWC), independent of libtorch and
/// OpenCV: the export calibrates activation ranges with it and the fidelity checks compare the
/// int8 encoder against it.
///
///   rapl::graph::FloatExecutor ex(graph);           // validates; throws std::invalid_argument
///   ex.run(input_hwc);                              // input: real values after preprocessing
///   std::span<const float> emb = ex.output();
///   std::span<const float> t = ex.tensor(id);       // every intermediate stays readable
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "trainer/graph/float_graph.h"

namespace rapl::graph {

class FloatExecutor {
 public:
  explicit FloatExecutor(FloatGraph graph);
  const FloatGraph& graph() const { return graph_; }
  /// @throws std::invalid_argument if input.size() differs from the input tensor's elements.
  void run(std::span<const float> input_hwc);
  std::span<const float> tensor(std::uint32_t id) const;
  std::span<const float> output() const { return tensor(graph_.output); }

 private:
  FloatGraph graph_;
  std::vector<std::vector<float>> values_;
  std::vector<float> scratch_;  ///< im2col patches of the largest convolution
};

/// A BGR uint8 frame (any size) -> the graph's input (resize with INTER_AREA to the input
/// tensor's size, channel order and normalisation of graph.preprocess), HWC floats.
std::vector<float> preprocess_frame(const FloatGraph& graph, const cv::Mat& bgr);

}  // namespace rapl::graph
