#pragma once
/// @file
/// Frozen image encoders ("backbones") behind one interface. RAPL trains only a small head on
/// top of a backbone, so a backbone's features of a dataset are computed once and cached
/// (features.h).
///
/// Topologies:
///  - "small-resnet": the default, shipped with the repo (models/small-resnet.pt), a ResNet-style
///    network of 4 stages x 1 BasicBlock (widths 16-32-64-128, 128-d features), pre-trained
///    self-supervised on unlabeled frames by `rapl pretrain` (pretrain.h).
///  - "small-resnet-grid2": the same network (same tensors, so small-resnet weights load into it)
///    read out by a 2 x 2 grid of average pools instead of one global pool: 4 x 128 = 512-d
///    features, cell-major (row, column, channel), so they keep where things are in the frame.
///  - "small-resnet-wide": small-resnet with its last two stages wider (widths 16-32-96-192,
///    192-d features, about 1.5x the multiply-accumulates; still within the firmware's per-frame
///    budget). An option: pre-trained as the default, it raises the labelled probe but not RAPL
///    (docs/reward-learning.md, "A wider backbone").
///  - "resnet18": torchvision's ResNet-18 (BasicBlock, [2,2,2,2], widths 64-512, 512-d), with
///    torchvision's parameter names, so ImageNet weights can be dropped in (set_named_tensors).
///
/// Input: N x 3 x H x W float RGB in [0, 1] (pixels / 255, no mean/std normalisation, as the
/// paper's research code). Output: N x feature_dim.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rapl::learn {

class Backbone : public torch::nn::Module {
 public:
  /// forward(images) == forward_last_stage(forward_to_last_stage(images)).
  virtual torch::Tensor forward(torch::Tensor images) = 0;
  /// The network up to the input of its last stage: N x C x H x W maps (small-resnet at 112 x
  /// 112: 64 x 7 x 7). RAPL's last-stage variant caches these and trains the last stage.
  /// The three last-stage members exist for the small-resnets and resnet18; other backbones (an
  /// imported ONNX graph) throw std::invalid_argument.
  virtual torch::Tensor forward_to_last_stage(torch::Tensor images);
  /// The last stage and the readout pool: N x C x H x W maps -> N x feature_dim.
  virtual torch::Tensor forward_last_stage(torch::Tensor maps);
  /// The name prefix of the last stage's tensors in named_tensors ("layer4.").
  virtual std::string last_stage_prefix() const;
  virtual std::string topology() const = 0;
  virtual int feature_dim() const = 0;
  /// The readout: 1 for a global average pool; G for a G x G grid of average pools (adaptive,
  /// as torch's adaptive_avg_pool2d), features ordered cell-major (row, column, channel).
  virtual int readout_grid() const { return 1; }
};

/// A fresh backbone with seeded random weights. @throws std::invalid_argument listing the
/// valid topology names.
std::shared_ptr<Backbone> make_backbone(const std::string& topology, std::uint64_t seed);
std::vector<std::string> backbone_topologies();
/// The same names as one string, "a, b, c", for messages that list the valid ones.
std::string backbone_topology_list();

/// Saves topology and weights (parameters and BatchNorm buffers) to a file (atomically).
void save_backbone(Backbone& backbone, const std::filesystem::path& file);
/// Loads a file written by save_backbone. @throws std::runtime_error naming the file.
std::shared_ptr<Backbone> load_backbone(const std::filesystem::path& file);

/// Every parameter and buffer by its (torchvision-style) name.
std::map<std::string, torch::Tensor> named_tensors(Backbone& backbone);
/// Replaces weights by name; every name must exist and every shape match.
/// @throws std::runtime_error naming the first mismatch.
void set_named_tensors(Backbone& backbone, const std::map<std::string, torch::Tensor>& tensors);

/// The same weights under another topology with the same tensors (small-resnet <->
/// small-resnet-grid2: another readout of the same network). @throws std::invalid_argument for
/// an unknown topology, std::runtime_error naming the first tensor that does not fit.
std::shared_ptr<Backbone> with_topology(Backbone& backbone, const std::string& topology);

/// A 64-bit digest of topology and weights: the feature cache key.
std::uint64_t weights_digest(Backbone& backbone);

/// BGR uint8 frames (OpenCV) -> N x 3 x H x W float RGB in [0, 1].
torch::Tensor frames_to_tensor(const std::vector<cv::Mat>& bgr_frames);

/// Features of many frames in eval mode without gradients, in batches. Rows follow the input.
/// With last_stage_input, the last stage's input maps instead, flattened: N x (C*H*W).
torch::Tensor extract_features(Backbone& backbone, const std::vector<cv::Mat>& bgr_frames,
                               int batch = 64, bool last_stage_input = false);

/// A copy of `backbone` (same topology) with its last stage's weights; the other stages keep a
/// fixed initialisation and are not used. In eval mode (BatchNorm uses its running statistics),
/// its parameters are trainable: RAPL's last-stage variant trains this copy.
std::shared_ptr<Backbone> copy_last_stage(Backbone& backbone);
/// The last stage's parameters (trainable) and buffers, by name, of a backbone.
std::map<std::string, torch::Tensor> last_stage_tensors(Backbone& backbone);

}  // namespace rapl::learn
