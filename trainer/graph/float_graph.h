#pragma once
/// @file
/// A float image-encoder graph in the firmware's op vocabulary: the common form between the
/// trainer's backbones (libtorch modules, ONNX files) and the int8 export. BatchNorm is always
/// folded into the preceding convolution here, so a FloatGraph has exactly the ops the int8
/// encoder runs (shared/artifact/format.h OpType): Conv2D (+ fused ReLU), MaxPool2D, Add
/// (+ fused ReLU), GlobalAvgPool and FullyConnected (+ fused ReLU).
///
/// Sources:  onnx_import.h (ResNet-family ONNX files), from_backbone.h (trainer backbones).
/// Users:    float_executor.h (float reference run; calibration), trainer/export (quantization).
///
/// Layout conventions (the same as the artifact's, so quantization is a per-element map):
///  - activations are N = 1, H x W x C, row-major (NHWC);
///  - conv weights [Cout][kh][kw][Cin], FC weights [Cout][Cin] with Cin the input's element count
///    in H, W, C order (after a global average pool that is just C);
///  - the input tensor holds real values after preprocessing (see Preprocess).
#include <cstdint>
#include <string>
#include <vector>

#include "shared/artifact/graph_builder.h"  // rapl::artifact::Window

namespace rapl::graph {

using artifact::Window;

enum class OpKind { kConv2D, kMaxPool2D, kAdd, kGlobalAvgPool, kFullyConnected };
const char* to_string(OpKind kind);
struct FloatGraph;
/// A readable listing: one line per op with shapes, windows and fused ReLUs, plus preprocess.
std::string to_string(const FloatGraph& graph);

struct Tensor {
  std::string name;  ///< source name (ONNX value name or module path), for messages
  std::uint32_t h = 1, w = 1, c = 1;
  std::uint64_t elements() const { return std::uint64_t{h} * w * c; }
};

struct Op {
  OpKind kind = OpKind::kConv2D;
  std::string name;                  ///< source node name, for messages
  std::uint32_t input0 = 0;          ///< tensor ids
  std::uint32_t input1 = UINT32_MAX; ///< kAdd only
  std::uint32_t output = 0;
  Window window;                     ///< kConv2D, kMaxPool2D
  bool relu = false;                 ///< fused ReLU on the output (kConv2D, kAdd, kFullyConnected)
  std::vector<float> weights;        ///< kConv2D [Cout][kh][kw][Cin]; kFullyConnected [Cout][Cin]
  std::vector<float> bias;           ///< [Cout] (zeros if the source had none)
};

/// How an 8-bit camera frame becomes the input tensor: resize to the input's W x H, reorder to
/// `rgb` or BGR, real = (pixel * pixel_scale - mean[c]) / stddev[c]. Trainer backbones use
/// RGB, 1/255, mean 0, stddev 1; torchvision ImageNet exports use the ImageNet mean/stddev.
struct Preprocess {
  bool rgb = true;
  float pixel_scale = 1.0f / 255.0f;
  float mean[3] = {0.0f, 0.0f, 0.0f};
  float stddev[3] = {1.0f, 1.0f, 1.0f};
};

struct FloatGraph {
  std::vector<Tensor> tensors;
  std::vector<Op> ops;               ///< in execution (topological) order
  std::uint32_t input = 0;           ///< tensor id of the image
  std::uint32_t output = 0;          ///< tensor id of the embedding / features
  Preprocess preprocess;

  std::uint32_t add_tensor(std::string name, std::uint32_t h, std::uint32_t w, std::uint32_t c) {
    tensors.push_back({std::move(name), h, w, c});
    return static_cast<std::uint32_t>(tensors.size() - 1);
  }
};

/// Structural checks: ids in range, each tensor written once and read after it is written,
/// shapes consistent with each op (window arithmetic as artifact::window_output_size), weight
/// and bias sizes, finite weights. @return empty if valid, else a message naming the op.
std::string validate(const FloatGraph& graph);

/// Appends a fully connected op `y = W x + b` after the current output and makes y the output
/// (how export folds the RAPL head's standardisation + linear map into the encoder).
/// weights [out_dim][output elements]. @throws std::invalid_argument on size mismatch.
void append_fully_connected(FloatGraph* graph, const std::string& name, std::uint32_t out_dim,
                            std::vector<float> weights, std::vector<float> bias);

}  // namespace rapl::graph
