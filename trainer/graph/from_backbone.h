#pragma once
/// @file
/// A trainer backbone as a FloatGraph, so the export and the float reference executor can run
/// it: "small-resnet", "small-resnet-grid2" and "resnet18" (trainer/learn/backbone.h,
/// torchvision layout) with eval-mode BatchNorm folded into the convolutions (the grid readout
/// becomes a fixed average-pooling convolution); a graph backbone (graph_backbone.h) gives
/// back the graph it runs.
///
///   auto backbone = rapl::learn::load_backbone("models/small-resnet.pt");
///   rapl::graph::FloatGraph g = rapl::graph::to_float_graph(*backbone);   // 112 x 112 input
///
/// The graph's Preprocess is what trainer backbones expect: RGB, pixel / 255, mean 0, stddev 1.
#include <cstdint>

#include "trainer/graph/float_graph.h"

namespace rapl::learn {
class Backbone;
}

namespace rapl::graph {

/// Input size of a trainer backbone's graph when none is given (the datasets' frame size).
inline constexpr std::uint32_t kDefaultInputSize = 112;

/// `input_h`, `input_w`: the graph's input size in pixels; 0 means kDefaultInputSize for
/// trainer backbones and the graph's own size for graph backbones.
/// @throws std::invalid_argument for an unknown topology, a missing or misshapen tensor, or a
///         graph backbone asked for another input size than its graph's.
FloatGraph to_float_graph(learn::Backbone& backbone, std::uint32_t input_h = 0, std::uint32_t input_w = 0);

}  // namespace rapl::graph
