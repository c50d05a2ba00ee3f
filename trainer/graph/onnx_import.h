#pragma once
/// @file
/// Imports a ResNet-family image backbone from an ONNX file (as `torch.onnx.export` writes it)
/// into a FloatGraph, folding BatchNormalization into the preceding Conv and fusing Relu.
///
///   rapl::graph::FloatGraph g = rapl::graph::import_onnx("resnet18-features.onnx");
///   rapl::graph::FloatExecutor ex(g);
///   ex.run(rapl::graph::preprocess_frame(g, bgr_frame));
///
/// Supported (default domain "ai.onnx", opsets kOnnxMinOpset..kOnnxMaxOpset):
///   Conv (group 1, dilations 1, any pads/strides, auto_pad NOTSET/VALID/SAME_*), with or without
///   a following BatchNormalization (inference mode; folded), Relu (fused into the Conv, Add or
///   Gemm before it), MaxPool (ceil_mode 0, dilations 1), Add (of two activations, or of a
///   per-channel constant folded into the preceding Conv/Gemm bias), GlobalAveragePool, Flatten
///   (axis 1) and Reshape to [N, -1], Gemm (transA 0, any transB/alpha/beta, constant B and C),
///   Identity (over initializers or activations), Constant. Initializers are FLOAT (raw_data or
///   float_data; DOUBLE converted), INT64/INT32 for shapes. One float input N x 3 x H x W (N may
///   be symbolic; H and W fixed in the file or given in the options) and one vector output.
/// Anything else is refused with a std::runtime_error naming the file and the node (name and
/// op_type); truncated or corrupt files are refused with the byte offset of the problem.
///
/// ONNX files carry no input normalisation: the graph's Preprocess defaults to torchvision's
/// ImageNet convention (RGB, pixel / 255, mean 0.485/0.456/0.406, stddev 0.229/0.224/0.225);
/// pass OnnxImportOptions::preprocess for a model trained otherwise.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "trainer/graph/float_graph.h"

namespace rapl::graph {

inline constexpr int kOnnxMinOpset = 7;
inline constexpr int kOnnxMaxOpset = 22;

/// torchvision's ImageNet normalisation: RGB, 1/255, mean (0.485, 0.456, 0.406), stddev
/// (0.229, 0.224, 0.225).
Preprocess imagenet_preprocess();

struct OnnxImportOptions {
  /// Input normalisation of the graph (default: imagenet_preprocess()).
  std::optional<Preprocess> preprocess;
  /// Input height and width in pixels; 0 takes them from the file's graph input (required when
  /// the file leaves them symbolic). Fully convolutional graphs may be imported at another size.
  std::uint32_t input_h = 0, input_w = 0;
};

/// @throws std::runtime_error naming the file (and node, where one is at fault).
FloatGraph import_onnx(const std::filesystem::path& file, const OnnxImportOptions& options = {});

/// The same from bytes in memory; `source` names them in messages.
FloatGraph import_onnx_bytes(std::string_view bytes, const std::string& source,
                             const OnnxImportOptions& options = {});

}  // namespace rapl::graph
