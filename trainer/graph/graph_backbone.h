#pragma once
/// @file
/// A frozen trainer Backbone that runs a FloatGraph with torch ops (batched, any input size for
/// fully convolutional graphs), so `rapl` extracts features of a user's ONNX backbone like those
/// of its own. Its forward takes what every Backbone takes (N x 3 x H x W RGB in [0, 1]) and
/// applies the graph's Preprocess (channel order, scale, mean, stddev) itself.
///
///   auto b = rapl::graph::load_backbone_any("resnet18-features.onnx");   // topology "onnx:resnet18-features"
///   torch::Tensor f = rapl::learn::extract_features(*b, frames);
///
/// Weights, biases, the normalisation and the graph's structure are buffers, so
/// learn::weights_digest (the feature cache key) changes with any of them. save_backbone
/// writes such a backbone, but load_backbone cannot read it back: keep the .onnx file.
#include <filesystem>
#include <memory>
#include <string>

#include "trainer/graph/float_graph.h"

namespace rapl::learn {
class Backbone;  // trainer/learn/backbone.h (libtorch); this header stays torch-free
}

namespace rapl::graph {

/// @throws std::invalid_argument if the graph is invalid (validate) or its output is not a vector.
std::shared_ptr<learn::Backbone> make_graph_backbone(FloatGraph graph, std::string topology = "graph");

/// The graph a make_graph_backbone backbone runs, nullptr for other backbones.
const FloatGraph* graph_of(const learn::Backbone& backbone);

/// A backbone from a file: `.onnx` (any case) -> import_onnx (ImageNet normalisation) and a
/// graph backbone of topology "onnx:<file stem>"; anything else -> learn::load_backbone.
/// @throws std::runtime_error naming the file.
std::shared_ptr<learn::Backbone> load_backbone_any(const std::filesystem::path& file);

}  // namespace rapl::graph
