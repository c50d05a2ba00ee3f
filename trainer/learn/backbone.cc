#include "trainer/learn/backbone.h"

#include <cstring>
#include <stdexcept>

#include "trainer/io/atomic_file.h"

namespace rapl::learn {
namespace nn = torch::nn;

namespace {

nn::Conv2d conv(int in, int out, int k, int stride, int pad) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(false));
}

// torchvision's BasicBlock with its parameter names (conv1, bn1, conv2, bn2, downsample.0/1).
struct BasicBlockImpl : nn::Module {
  BasicBlockImpl(int in, int out, int stride)
      : conv1(register_module("conv1", conv(in, out, 3, stride, 1))),
        bn1(register_module("bn1", nn::BatchNorm2d(out))),
        conv2(register_module("conv2", conv(out, out, 3, 1, 1))),
        bn2(register_module("bn2", nn::BatchNorm2d(out))) {
    if (stride != 1 || in != out) {
      downsample = register_module(
          "downsample", nn::Sequential(conv(in, out, 1, stride, 0), nn::BatchNorm2d(out)));
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    torch::Tensor y = torch::relu(bn1(conv1(x)));
    y = bn2(conv2(y));
    return torch::relu(y + (downsample ? downsample->forward(x) : x));
  }
  nn::Conv2d conv1;
  nn::BatchNorm2d bn1;
  nn::Conv2d conv2;
  nn::BatchNorm2d bn2;
  nn::Sequential downsample{nullptr};
};
TORCH_MODULE(BasicBlock);

nn::Sequential make_layer(int in, int out, int blocks, int stride) {
  nn::Sequential layer;
  layer->push_back(BasicBlock(in, out, stride));
  for (int i = 1; i < blocks; ++i) layer->push_back(BasicBlock(out, out, 1));
  return layer;
}

// ResNet of torchvision's layout: conv1/bn1/maxpool stem, layer1..layer4, global average pool
// (grid 1) or a grid x grid readout.
class ResNet : public Backbone {
 public:
  ResNet(std::string topology, int stem_kernel, int stem_width, std::vector<int> widths,
         std::vector<int> blocks, int grid = 1)
      : topology_(std::move(topology)), feature_dim_(widths.back() * grid * grid), grid_(grid) {
    conv1_ = register_module("conv1", conv(3, stem_width, stem_kernel, 2, stem_kernel / 2));
    bn1_ = register_module("bn1", nn::BatchNorm2d(stem_width));
    int in = stem_width;
    for (std::size_t i = 0; i < widths.size(); ++i) {
      layers_.push_back(register_module("layer" + std::to_string(i + 1),
                                        make_layer(in, widths[i], blocks[i], i == 0 ? 1 : 2)));
      in = widths[i];
    }
  }
  torch::Tensor forward(torch::Tensor x) override { return forward_last_stage(forward_to_last_stage(x)); }
  torch::Tensor forward_to_last_stage(torch::Tensor x) override {
    x = torch::relu(bn1_(conv1_(x)));
    x = torch::max_pool2d(x, 3, 2, 1);
    for (std::size_t i = 0; i + 1 < layers_.size(); ++i) x = layers_[i]->forward(x);
    return x;
  }
  torch::Tensor forward_last_stage(torch::Tensor x) override {
    x = layers_.back()->forward(x);
    if (grid_ == 1) return torch::adaptive_avg_pool2d(x, {1, 1}).flatten(1);
    // The grid readout, cell-major (row, column, channel): the order of the int8 runtime's
    // NHWC tensors, so the exported head reads the same features (trainer/graph/from_backbone.cc).
    return torch::adaptive_avg_pool2d(x, {grid_, grid_}).permute({0, 2, 3, 1}).flatten(1);
  }
  std::string last_stage_prefix() const override { return "layer" + std::to_string(layers_.size()) + "."; }
  std::string topology() const override { return topology_; }
  int feature_dim() const override { return feature_dim_; }
  int readout_grid() const override { return static_cast<int>(grid_); }

 private:
  std::string topology_;
  int feature_dim_;
  long grid_;
  nn::Conv2d conv1_{nullptr};
  nn::BatchNorm2d bn1_{nullptr};
  std::vector<nn::Sequential> layers_;
};

// torchvision's default initialisation: Kaiming-normal convolutions, BN weight 1 / bias 0.
void init_weights(Backbone& b) {
  torch::NoGradGuard no_grad;
  for (auto& p : b.named_parameters()) {
    const std::string& name = p.key();
    if (p.value().dim() == 4) {
      nn::init::kaiming_normal_(p.value(), 0.0, torch::kFanOut, torch::kReLU);
    } else if (name.find("bn") != std::string::npos || name.find("downsample.1") != std::string::npos) {
      if (name.size() >= 6 && name.compare(name.size() - 6, 6, "weight") == 0) p.value().fill_(1.0);
      else p.value().zero_();
    }
  }
}

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001B3ULL;
  }
  return h;
}

}  // namespace

namespace {
[[noreturn]] void no_last_stage(const Backbone& b) {
  throw std::invalid_argument("backbone " + b.topology() +
                              " has no last stage to train (the last-stage variant needs a small-resnet or resnet18)");
}
}  // namespace

torch::Tensor Backbone::forward_to_last_stage(torch::Tensor) { no_last_stage(*this); }
torch::Tensor Backbone::forward_last_stage(torch::Tensor) { no_last_stage(*this); }
std::string Backbone::last_stage_prefix() const { no_last_stage(*this); }

std::vector<std::string> backbone_topologies() {
  return {"small-resnet", "small-resnet-grid2", "small-resnet-wide", "resnet18"};
}

std::string backbone_topology_list() {
  std::string list;
  for (const auto& t : backbone_topologies()) list += (list.empty() ? "" : ", ") + t;
  return list;
}

std::shared_ptr<Backbone> make_backbone(const std::string& topology, std::uint64_t seed) {
  torch::manual_seed(static_cast<std::int64_t>(seed & 0x7FFFFFFFFFFFFFFFULL));
  std::shared_ptr<Backbone> b;
  if (topology == "small-resnet" || topology == "small-resnet-grid2") {
    b = std::make_shared<ResNet>(topology, 3, 16, std::vector<int>{16, 32, 64, 128},
                                 std::vector<int>{1, 1, 1, 1}, topology == "small-resnet-grid2" ? 2 : 1);
  } else if (topology == "small-resnet-wide") {
    b = std::make_shared<ResNet>(topology, 3, 16, std::vector<int>{16, 32, 96, 192}, std::vector<int>{1, 1, 1, 1});
  } else if (topology == "resnet18") {
    b = std::make_shared<ResNet>(topology, 7, 64, std::vector<int>{64, 128, 256, 512},
                                 std::vector<int>{2, 2, 2, 2});
  } else {
    throw std::invalid_argument("unknown backbone '" + topology + "' (valid: " + backbone_topology_list() + ")");
  }
  init_weights(*b);
  return b;
}

std::map<std::string, torch::Tensor> named_tensors(Backbone& backbone) {
  std::map<std::string, torch::Tensor> out;
  for (auto& p : backbone.named_parameters()) out[p.key()] = p.value();
  for (auto& p : backbone.named_buffers()) out[p.key()] = p.value();
  return out;
}

void set_named_tensors(Backbone& backbone, const std::map<std::string, torch::Tensor>& tensors) {
  auto mine = named_tensors(backbone);
  torch::NoGradGuard no_grad;
  for (const auto& [name, value] : tensors) {
    auto it = mine.find(name);
    if (it == mine.end())
      throw std::runtime_error("backbone " + backbone.topology() + " has no tensor '" + name + "'");
    if (it->second.sizes() != value.sizes())
      throw std::runtime_error("tensor '" + name + "' has shape " + c10::str(value.sizes()) +
                               ", backbone " + backbone.topology() + " expects " +
                               c10::str(it->second.sizes()));
    it->second.copy_(value);
  }
  for (const auto& [name, value] : mine)
    if (!tensors.count(name)) throw std::runtime_error("weights lack tensor '" + name + "'");
}

std::shared_ptr<Backbone> with_topology(Backbone& backbone, const std::string& topology) {
  auto out = make_backbone(topology, 0);
  try {
    set_named_tensors(*out, named_tensors(backbone));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(backbone.topology() + " weights do not fit " + topology + ": " + e.what());
  }
  out->eval();
  return out;
}

std::uint64_t weights_digest(Backbone& backbone) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  const std::string topo = backbone.topology();
  h = fnv1a(topo.data(), topo.size(), h);
  for (const auto& [name, t] : named_tensors(backbone)) {
    h = fnv1a(name.data(), name.size(), h);
    const torch::Tensor c = t.contiguous().to(torch::kFloat64);
    h = fnv1a(c.data_ptr(), static_cast<std::size_t>(c.numel()) * sizeof(double), h);
  }
  return h;
}

void save_backbone(Backbone& backbone, const std::filesystem::path& file) {
  torch::serialize::OutputArchive archive;
  archive.write("rapl.backbone.topology", c10::IValue(backbone.topology()));
  for (const auto& [name, t] : named_tensors(backbone)) archive.write(name, t);
  std::ostringstream bytes;
  archive.save_to(bytes);
  io::write_file_atomic(file, bytes.str());
}

std::shared_ptr<Backbone> load_backbone(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw std::runtime_error(file.string() + ": no such file");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(file.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a backbone file (" + e.what_without_backtrace() + ")");
  }
  c10::IValue topo;
  if (!archive.try_read("rapl.backbone.topology", topo) || !topo.isString())
    throw std::runtime_error(file.string() + ": not a RAPL backbone file (no topology)");
  auto b = make_backbone(topo.toStringRef(), 0);
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& [name, t] : named_tensors(*b)) {
    torch::Tensor v;
    if (!archive.try_read(name, v))
      throw std::runtime_error(file.string() + ": missing tensor '" + name + "'");
    tensors[name] = v;
  }
  try {
    set_named_tensors(*b, tensors);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  b->eval();
  return b;
}

torch::Tensor frames_to_tensor(const std::vector<cv::Mat>& bgr_frames) {
  if (bgr_frames.empty()) throw std::invalid_argument("no frames");
  const int h = bgr_frames[0].rows, w = bgr_frames[0].cols;
  torch::Tensor out = torch::empty({static_cast<long>(bgr_frames.size()), h, w, 3}, torch::kUInt8);
  for (std::size_t i = 0; i < bgr_frames.size(); ++i) {
    const cv::Mat& f = bgr_frames[i];
    if (f.rows != h || f.cols != w || f.type() != CV_8UC3)
      throw std::invalid_argument("frame " + std::to_string(i) + " differs in size or type");
    const cv::Mat c = f.isContinuous() ? f : f.clone();
    std::memcpy(out[static_cast<long>(i)].data_ptr(), c.data, static_cast<std::size_t>(h) * w * 3);
  }
  // BGR -> RGB, NHWC -> NCHW, [0, 255] -> [0, 1].
  return out.flip({3}).permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0).contiguous();
}

torch::Tensor extract_features(Backbone& backbone, const std::vector<cv::Mat>& bgr_frames, int batch,
                               bool last_stage_input) {
  torch::NoGradGuard no_grad;
  const bool was_training = backbone.is_training();
  backbone.eval();
  std::vector<torch::Tensor> parts;
  for (std::size_t i = 0; i < bgr_frames.size(); i += static_cast<std::size_t>(batch)) {
    const std::size_t end = std::min(bgr_frames.size(), i + static_cast<std::size_t>(batch));
    std::vector<cv::Mat> chunk(bgr_frames.begin() + static_cast<long>(i),
                               bgr_frames.begin() + static_cast<long>(end));
    const torch::Tensor images = frames_to_tensor(chunk);
    parts.push_back(last_stage_input ? backbone.forward_to_last_stage(images).flatten(1) : backbone.forward(images));
  }
  backbone.train(was_training);
  return torch::cat(parts, 0);
}

std::map<std::string, torch::Tensor> last_stage_tensors(Backbone& backbone) {
  std::map<std::string, torch::Tensor> out;
  const std::string prefix = backbone.last_stage_prefix();
  for (auto& [name, t] : named_tensors(backbone))
    if (name.rfind(prefix, 0) == 0) out.emplace(name, t);
  return out;
}

std::shared_ptr<Backbone> copy_last_stage(Backbone& backbone) {
  backbone.last_stage_prefix();  // throws for a backbone without one
  auto copy = make_backbone(backbone.topology(), 0);
  {
    torch::NoGradGuard no_grad;
    auto mine = last_stage_tensors(*copy);
    for (const auto& [name, t] : last_stage_tensors(backbone)) mine.at(name).copy_(t);
  }
  copy->eval();
  return copy;
}

}  // namespace rapl::learn
