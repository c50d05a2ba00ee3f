#include "trainer/export/export.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "shared/random/rng.h"
#include "shared/stats/similarity.h"
#include "trainer/data/dataset.h"
#include "trainer/export/quantize_graph.h"
#include "trainer/graph/float_executor.h"
#include "trainer/graph/from_backbone.h"
#include "trainer/graph/graph_backbone.h"
#include "trainer/learn/backbone.h"
#include "trainer/learn/features.h"
#include "trainer/learn/rapl_model.h"

namespace rapl::exporting {
namespace fs = std::filesystem;

namespace {

using stats::cosine_similarity;

// Frames for calibration: a seeded choice of episodes, evenly spaced frames in each.
std::vector<cv::Mat> calibration_frames(const fs::path& dir, int count, std::uint64_t seed) {
  const data::Manifest m = data::read_manifest(dir);
  if (m.episodes.empty()) throw std::runtime_error(dir.string() + ": no episodes to calibrate on");
  std::vector<std::size_t> order(m.episodes.size());
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  const std::size_t episodes = std::min<std::size_t>(order.size(), std::max(8, count / 8));
  const int per_episode = (count + static_cast<int>(episodes) - 1) / static_cast<int>(episodes);
  std::vector<cv::Mat> frames;
  for (std::size_t e = 0; e < episodes && static_cast<int>(frames.size()) < count; ++e) {
    const data::EpisodeEntry& ep = m.episodes[order[e]];
    const std::vector<cv::Mat> video = data::read_video(dir / ep.video, m.width, m.height);
    const int n = std::min<int>(per_episode, static_cast<int>(video.size()));
    for (int k = 0; k < n && static_cast<int>(frames.size()) < count; ++k) {
      frames.push_back(video[static_cast<std::size_t>(k) * video.size() / n]);
    }
  }
  if (frames.empty()) throw std::runtime_error(dir.string() + ": no frames to calibrate on");
  return frames;
}

std::vector<float> to_floats(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

ExportReport export_artifact(const ExportOptions& o) {
  if (o.calib_frames < 1) throw std::invalid_argument("--calib-frames must be at least 1");
  if (o.max_frames < 0) throw std::invalid_argument("--max-frames must be 0 (automatic) or positive");
  if (o.method == CalibrationMethod::kPercentile && !(o.percentile > 50.0 && o.percentile <= 100.0))
    throw std::invalid_argument("--percentile must be in (50, 100], got " + std::to_string(o.percentile));
  // The references must be embedded at the size the robot's frames are encoded at.
  const data::Manifest demo_manifest = data::read_manifest(o.demos);
  const data::Manifest calib_manifest = data::read_manifest(o.calib_data);
  if (demo_manifest.width != calib_manifest.width || demo_manifest.height != calib_manifest.height) {
    throw std::runtime_error(o.demos.string() + " has " + std::to_string(demo_manifest.width) + "x" +
                             std::to_string(demo_manifest.height) + " frames but " + o.calib_data.string() + " has " +
                             std::to_string(calib_manifest.width) + "x" + std::to_string(calib_manifest.height));
  }
  const learn::RaplModel loaded = learn::load_model(o.model);
  const fs::path backbone_file = o.backbone.empty() ? fs::path(loaded.backbone_file) : o.backbone;
  if (backbone_file.empty()) throw std::runtime_error(o.model.string() + " names no backbone file; pass --backbone");
  std::shared_ptr<learn::Backbone> backbone = graph::load_backbone_any(backbone_file);
  backbone->eval();
  if (backbone->topology() != loaded.backbone_topology || learn::weights_digest(*backbone) != loaded.backbone_digest) {
    throw std::runtime_error(o.model.string() + " was trained on backbone " + loaded.backbone_topology + " (digest " +
                             std::to_string(loaded.backbone_digest) + "), but " + backbone_file.string() + " is " +
                             backbone->topology() + " (digest " + std::to_string(learn::weights_digest(*backbone)) + ")");
  }
  // The reference demos, and the model re-centred on them (a no-op for its training demos).
  const learn::DatasetFeatures demo_features = learn::model_features(loaded, o.demos, *backbone, o.progress);
  const learn::RaplModel model = o.recentre ? learn::recentred_on(loaded, demo_features.tensors()) : loaded;

  // The last-stage variant (rapl-last-stage): the encoder is the backbone with the model's
  // trained last stage; the model takes the frozen backbone's last-stage input maps.
  const bool maps = model.last_stage != nullptr;
  std::shared_ptr<learn::Backbone> encoder = backbone;
  if (maps) {
    encoder = graph::load_backbone_any(backbone_file);
    torch::NoGradGuard no_grad;
    auto mine = learn::last_stage_tensors(*encoder);
    for (const auto& [name, t] : learn::last_stage_tensors(*model.last_stage)) mine.at(name).copy_(t);
    encoder->eval();
  }
  // Backbone + standardisation + head as one float graph.
  const graph::FloatGraph* imported = graph::graph_of(*encoder);  // an ONNX backbone is a graph already
  graph::FloatGraph g = imported ? *imported
                                 : graph::to_float_graph(*encoder, static_cast<std::uint32_t>(calib_manifest.height),
                                                         static_cast<std::uint32_t>(calib_manifest.width));
  {
    const torch::Tensor w = (model.weight * model.inv_std.unsqueeze(0)).to(torch::kFloat32);
    const torch::Tensor b = (model.bias - torch::mv(w, model.mean)).to(torch::kFloat32);
    graph::append_fully_connected(&g, "rapl-head", static_cast<std::uint32_t>(model.embedding_dim()), to_floats(w),
                                  to_floats(b));
  }

  // Calibration, and the check that the graph is the trainer's embedding.
  const std::vector<cv::Mat> frames = calibration_frames(o.calib_data, o.calib_frames, o.seed);
  const torch::Tensor torch_emb = model.embed(learn::extract_features(*backbone, frames, 64, maps)).detach();
  graph::FloatExecutor ex(g);
  RangeObserver observer(ex.graph(), o.seed ^ 0x9e3779b97f4a7c15ull);
  double graph_min_cos = 1.0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    ex.run(graph::preprocess_frame(ex.graph(), frames[f]));
    observer.observe_frame(ex);
    const std::vector<float> want = to_floats(torch_emb[static_cast<long>(f)]);
    graph_min_cos = std::min(graph_min_cos, cosine_similarity(ex.output(), want));
    if (o.progress && (f + 1) % 32 == 0) {
      std::fprintf(stderr, "\rcalibrating: %zu/%zu frames", f + 1, frames.size());
    }
  }
  if (o.progress) std::fprintf(stderr, "\rcalibrating: %zu/%zu frames\n", frames.size(), frames.size());
  if (graph_min_cos < 0.999) {
    throw std::runtime_error("export: the folded float graph disagrees with the trainer's embedding (min cosine " +
                             std::to_string(graph_min_cos) + " on calibration frames)");
  }
  const std::vector<Range> ranges = observer.ranges(o.method, o.percentile);

  ExportReport report;
  artifact::Artifact& a = report.artifact;
  a.producer = {"rapl export", {0, 5, 0}};
  a.input = input_spec(ex.graph());
  a.graph = quantize_graph(ex.graph(), ranges, observer.fc_input_mean_squares());

  // Reference set: the trainer's float embedding of every demo.
  std::vector<std::vector<float>> demos;
  int longest = 0;
  for (const learn::EpisodeFeatures& e : demo_features.episodes) {
    demos.push_back(to_floats(model.embed(e.features)));
    longest = std::max(longest, static_cast<int>(e.features.size(0)));
  }
  a.references = quantize_references(demos, static_cast<std::uint32_t>(model.embedding_dim()));
  double ref_min_cos = 1.0;
  {
    std::size_t row = 0;
    const std::uint32_t dim = a.references.dim;
    std::vector<float> deq(dim);
    for (const std::vector<float>& d : demos) {
      for (std::size_t t = 0; t < d.size() / dim; ++t, ++row) {
        for (std::uint32_t i = 0; i < dim; ++i) deq[i] = a.references.scales[row] * a.references.values[row * dim + i];
        ref_min_cos = std::min(ref_min_cos, cosine_similarity(deq, std::span<const float>(d.data() + t * dim, dim)));
      }
    }
  }

  a.ot.epsilon = model.ot.epsilon;
  a.ot.tolerance = model.ot.tolerance;
  a.ot.max_iterations = static_cast<std::uint32_t>(model.ot.max_iterations);
  a.ot.cost = static_cast<std::uint32_t>(artifact::OtCost::kCosine);
  a.ot.max_frames = static_cast<std::uint32_t>(o.max_frames > 0 ? o.max_frames : 2 * longest);
  a.reward = {1.0, 0.0};

  std::string error;
  if (!artifact::write_artifact_file(a, o.out.string(), &error)) {
    throw std::runtime_error(o.out.string() + ": " + error);
  }
  report.artifact_bytes = static_cast<std::size_t>(fs::file_size(o.out));
  report.calib_frames = static_cast<int>(frames.size());
  report.graph_min_cosine = graph_min_cos;
  report.reference_quantization_min_cosine = ref_min_cos;
  for (std::size_t id = 0; id < ex.graph().tensors.size(); ++id) {
    report.tensors.push_back({ex.graph().tensors[id].name, ranges[id], a.graph.tensors[id].scale,
                              a.graph.tensors[id].zero_point});
  }
  return report;
}

}  // namespace rapl::exporting
