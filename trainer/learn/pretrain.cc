#include "trainer/learn/pretrain.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <stdexcept>
#include <string>

#include "shared/random/rng.h"
#include "trainer/cli/progress.h"
#include "trainer/data/dataset.h"
#include "trainer/learn/backbone.h"

namespace rapl::learn {
namespace fs = std::filesystem;

namespace {

struct Video {
  torch::Tensor frames;  // T x 3 x H x W float [0, 1]
};

// Symmetric InfoNCE over 2B embeddings: row i's positive is row i +- B. Given the B pairs'
// videos, the frames of a row's own video other than its positive are left out of its negatives.
torch::Tensor info_nce(const torch::Tensor& z, double temperature,
                       const std::vector<PairIndex>* mask_videos = nullptr) {
  const long two_b = z.size(0), b = two_b / 2;
  const torch::Tensor zn = torch::nn::functional::normalize(
      z, torch::nn::functional::NormalizeFuncOptions().dim(1));
  torch::Tensor logits = zn.matmul(zn.t()) / temperature;
  logits = logits - 1e9 * torch::eye(two_b);
  const torch::Tensor idx = torch::arange(two_b, torch::kLong);
  const torch::Tensor target = torch::where(idx < b, idx + b, idx - b);
  if (mask_videos != nullptr) {
    std::vector<long> video;
    for (long i = 0; i < two_b; ++i) video.push_back(static_cast<long>((*mask_videos)[i % b].video));
    const torch::Tensor v = torch::tensor(video, torch::kLong);
    const torch::Tensor same_video = v.unsqueeze(1).eq(v.unsqueeze(0));
    const torch::Tensor own_or_positive =
        idx.unsqueeze(1).eq(idx.unsqueeze(0)) | idx.unsqueeze(1).eq(target.unsqueeze(0));
    logits = logits - 1e9 * (same_video & ~own_or_positive).to(logits.dtype());
  }
  return torch::nn::functional::cross_entropy(logits, target);
}

// The sum of sampling weights, each finite and >= 0, not all 0; `what` names one in messages.
double checked_weight_total(const std::vector<double>& weights, const std::string& what) {
  double total = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      throw std::invalid_argument("pretrain: " + what + " " + std::to_string(i + 1) + " must be finite and >= 0");
    total += weights[i];
  }
  if (!(total > 0)) throw std::invalid_argument("pretrain: the " + what + "s are all 0");
  return total;
}

// A frame at most max_offset from t (clamped to the video), not t itself.
long positive_of(long t, long length, int max_offset, Rng& rng) {
  long u = t;
  while (u == t) {
    const long delta = static_cast<long>(rng.below(2 * max_offset + 1)) - max_offset;
    u = std::clamp(t + delta, 0L, length - 1);
  }
  return u;
}

// A frame at least `gap` from every anchor drawn so far (after 64 tries: any frame).
long anchor_apart(const std::vector<PairIndex>& group, long length, long gap, Rng& rng) {
  long t = 0;
  for (int attempt = 0; attempt < 64; ++attempt) {
    t = static_cast<long>(rng.below(static_cast<std::uint64_t>(length)));
    bool apart = true;
    for (const PairIndex& p : group) apart = apart && std::abs(p.anchor - t) >= gap;
    if (apart) break;
  }
  return t;
}

}  // namespace

std::vector<PairIndex> sample_pairs(const std::vector<long>& lengths, int batch, int max_offset,
                                    int same_video, Rng& rng, const std::vector<double>& video_weights,
                                    int grouped_anchors) {
  if (lengths.empty() || same_video < 1 || max_offset < 1 || grouped_anchors < 0)
    throw std::invalid_argument("pretrain: need videos, same_video >= 1, max_offset >= 1 and grouped_anchors >= 0");
  const int grouped = grouped_anchors == 0 ? batch : std::min(grouped_anchors, batch);
  std::vector<double> cumulative;
  if (!video_weights.empty()) {
    if (video_weights.size() != lengths.size())
      throw std::invalid_argument("pretrain: one sampling weight per video");
    checked_weight_total(video_weights, "video sampling weight");
    std::partial_sum(video_weights.begin(), video_weights.end(), std::back_inserter(cumulative));
  }
  const auto draw_video = [&]() -> std::size_t {
    if (cumulative.empty()) return rng.below(lengths.size());
    const double u = rng.uniform() * cumulative.back();
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    return std::min(static_cast<std::size_t>(it - cumulative.begin()), lengths.size() - 1);
  };
  std::vector<PairIndex> pairs;
  while (static_cast<int>(pairs.size()) < batch) {
    const std::size_t v = draw_video();
    std::vector<PairIndex> group;
    const int drawn = static_cast<int>(pairs.size());
    const int size = drawn < grouped ? std::min(same_video, grouped - drawn) : 1;  // the last group is cut
    for (int k = 0; k < size; ++k) {
      const long t = anchor_apart(group, lengths[v], 2L * max_offset + 1, rng);
      group.push_back({v, t, positive_of(t, lengths[v], max_offset, rng)});
    }
    pairs.insert(pairs.end(), group.begin(), group.end());
  }
  return pairs;
}

StepDraws draw_step(const std::vector<long>& lengths, const PretrainOptions& o, Rng& rng, Rng& order_rng,
                    const std::vector<double>& video_weights) {
  StepDraws d;
  d.pairs = sample_pairs(lengths, o.batch, o.max_offset, o.same_video, rng, video_weights, o.grouped_anchors);
  if (o.order_frames > 0)
    d.ordered = sample_pairs(lengths, o.order_frames, o.max_offset, o.order_group, order_rng, video_weights);
  return d;
}

void check_dataset_weights(const std::vector<double>& dataset_weights, std::size_t datasets) {
  if (dataset_weights.size() != datasets)
    throw std::invalid_argument("pretrain: " + std::to_string(dataset_weights.size()) + " dataset weights for " +
                                std::to_string(datasets) + " datasets (give one --data-weight per --data)");
  checked_weight_total(dataset_weights, "dataset weight");
}

std::vector<double> video_weights_for(const std::vector<double>& dataset_weights,
                                      const std::vector<std::size_t>& videos) {
  check_dataset_weights(dataset_weights, videos.size());
  std::vector<double> out;
  for (std::size_t d = 0; d < videos.size(); ++d) {
    const double w = dataset_weights[d];
    if (w > 0 && videos[d] == 0)
      throw std::invalid_argument("pretrain: dataset " + std::to_string(d + 1) + " has weight " + std::to_string(w) +
                                  " but no usable training video");
    for (std::size_t i = 0; i < videos[d]; ++i) out.push_back(w / static_cast<double>(videos[d]));
  }
  return out;
}

torch::Tensor temporal_order_loss(const torch::Tensor& features, const std::vector<PairIndex>& pairs,
                                  double temperature) {
  if (features.dim() != 2 || features.size(0) != static_cast<long>(pairs.size()))
    throw std::invalid_argument("pretrain: temporal_order_loss needs one feature row per pair");
  if (!(temperature > 0)) throw std::invalid_argument("pretrain: the order temperature must be > 0");
  // (i, nearer j, farther k) of one video.
  std::vector<long> anchor, nearer, farther;
  for (std::size_t i = 0; i < pairs.size(); ++i)
    for (std::size_t j = 0; j < pairs.size(); ++j)
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (i == j || i == k || j == k || pairs[j].video != pairs[i].video || pairs[k].video != pairs[i].video)
          continue;
        if (std::abs(pairs[j].anchor - pairs[i].anchor) < std::abs(pairs[k].anchor - pairs[i].anchor)) {
          anchor.push_back(static_cast<long>(i));
          nearer.push_back(static_cast<long>(j));
          farther.push_back(static_cast<long>(k));
        }
      }
  if (anchor.empty()) return {};
  const torch::Tensor mean = features.mean(0, true);
  const torch::Tensor sd = features.std(0, /*unbiased=*/false, true) + 1e-6;
  const torch::Tensor z = torch::nn::functional::normalize(
      (features - mean) / sd, torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor similarity = z.matmul(z.t());
  const auto index = [](const std::vector<long>& v) { return torch::tensor(v, torch::kLong); };
  const torch::Tensor flat = similarity.reshape({-1});
  const long n = features.size(0);
  const torch::Tensor near_sim = flat.index_select(0, index(anchor) * n + index(nearer));
  const torch::Tensor far_sim = flat.index_select(0, index(anchor) * n + index(farther));
  return torch::nn::functional::softplus((far_sim - near_sim) / temperature).mean();
}

double learning_rate_at(double base, int step, int steps, bool cosine) {
  if (!cosine || steps <= 0) return base;
  return base * 0.5 * (1.0 + std::cos(M_PI * static_cast<double>(step) / steps));
}

torch::Tensor augment(const torch::Tensor& images, const Augmentation& a, torch::Generator& gen) {
  const long n = images.size(0), h = images.size(2), w = images.size(3);
  const int shift = a.shift_pixels;
  torch::Tensor padded =
      torch::nn::functional::pad(images, torch::nn::functional::PadFuncOptions({shift, shift, shift, shift})
                                             .mode(torch::kReplicate));
  torch::Tensor out = torch::empty_like(images);
  const torch::Tensor offsets = torch::randint(0, 2 * shift + 1, {n, 2}, gen, torch::kLong);
  auto acc = offsets.accessor<long, 2>();
  for (long i = 0; i < n; ++i)
    out[i] = padded[i].narrow(1, acc[i][0], h).narrow(2, acc[i][1], w);
  const torch::Tensor brightness = torch::empty({n, 1, 1, 1}).uniform_(-0.15, 0.15, gen);
  const torch::Tensor contrast = torch::empty({n, 1, 1, 1}).uniform_(0.75, 1.25, gen);
  const torch::Tensor mean = out.mean({1, 2, 3}, true);
  out = (out - mean) * contrast + mean + brightness;
  out = out + 0.02 * torch::randn(out.sizes(), gen);
  // The colour terms draw from the generator only when on, so the default stream is the original.
  if (a.colour_gain > 0) {
    const torch::Tensor gains =
        torch::empty({n, out.size(1), 1, 1}).uniform_(1.0 - a.colour_gain, 1.0 + a.colour_gain, gen);
    out = out * gains;
  }
  if (a.grayscale > 0) {
    const torch::Tensor grey_images = torch::empty({n, 1, 1, 1}).uniform_(0.0, 1.0, gen).lt(a.grayscale);
    const torch::Tensor luma = torch::tensor({0.299f, 0.587f, 0.114f}).view({1, 3, 1, 1});
    const torch::Tensor grey = (out * luma).sum(1, true).expand_as(out);
    out = torch::where(grey_images, grey, out);
  }
  return out.clamp(0.0, 1.0);
}

PretrainResult pretrain(const PretrainOptions& o) {
  if (o.datasets.empty()) throw std::invalid_argument("pretrain: give at least one --data folder");
  if (o.steps < 1 || o.batch < 2) throw std::invalid_argument("pretrain: need steps >= 1, batch >= 2");
  if (o.same_video < 1) throw std::invalid_argument("pretrain: need same_video >= 1");
  if (!(o.temperature > 0) || !std::isfinite(o.temperature))
    throw std::invalid_argument("pretrain: --temperature (InfoNCE's) must be finite and > 0");
  if (!(o.learning_rate > 0) || !std::isfinite(o.learning_rate))
    throw std::invalid_argument("pretrain: --lr must be finite and > 0");
  if (o.max_offset < 1)
    throw std::invalid_argument("pretrain: --max-offset must be >= 1 (frames apart a positive pair may be)");
  if (o.grouped_anchors < 0 || o.grouped_anchors > o.batch)
    throw std::invalid_argument("pretrain: --grouped-anchors must be between 0 (all) and --batch");
  if (o.grouped_anchors > 0 && o.same_video < 2)
    throw std::invalid_argument("pretrain: --grouped-anchors sets how many anchors --same-video groups; give "
                                "--same-video >= 2");
  if (!(o.order_weight >= 0) || !std::isfinite(o.order_weight))
    throw std::invalid_argument("pretrain: the order weight must be finite and >= 0");
  if (o.order_frames < 0) throw std::invalid_argument("pretrain: --order-frames must be >= 0");
  if (o.order_frames > 0 && !(o.order_weight > 0))
    throw std::invalid_argument("pretrain: --order-frames draws frames for the temporal-order term; give "
                                "--order-weight > 0");
  if (o.order_frames > 0 && (o.order_group < 3 || o.order_frames % o.order_group != 0))
    throw std::invalid_argument("pretrain: the order term compares three or more frames of one video; need "
                                "--order-group >= 3 and --order-frames a multiple of it");
  if (o.order_weight > 0 && o.order_frames == 0 && o.same_video < 3)
    throw std::invalid_argument("pretrain: the temporal-order term compares anchors of one video; it needs "
                                "--same-video >= 3 (or frames of its own, --order-frames)");
  if (o.order_on_projection && !(o.order_weight > 0))
    throw std::invalid_argument(
        "pretrain: --order-on-projection moves the temporal-order term; give --order-weight > 0");
  if (o.order_weight > 0 && !(o.order_temperature > 0))
    throw std::invalid_argument("pretrain: the order temperature must be > 0");
  const Augmentation& augmentation = o.augmentation;
  if (!(augmentation.colour_gain >= 0 && augmentation.colour_gain < 1))
    throw std::invalid_argument("pretrain: --colour-gain must be >= 0 and < 1 (per-channel gains 1 -+ it)");
  if (!(augmentation.grayscale >= 0 && augmentation.grayscale <= 1))
    throw std::invalid_argument("pretrain: --grayscale is a probability, between 0 and 1");
  if (augmentation.shift_pixels < 0) throw std::invalid_argument("pretrain: --shift must be >= 0");
  if (o.out.empty()) throw std::invalid_argument("pretrain: --out is required");
  if (fs::exists(o.out)) throw std::runtime_error(o.out.string() + ": already exists; nothing was written");
  torch::set_num_threads(o.threads);
  torch::manual_seed(static_cast<std::int64_t>(o.seed & 0x7FFFFFFFFFFFFFFFULL));
  auto gen = at::make_generator<at::CPUGeneratorImpl>(o.seed);

  // Unlabeled frames: only pixels are read; held-out episodes are left out.
  if (!o.dataset_weights.empty()) check_dataset_weights(o.dataset_weights, o.datasets.size());  // before decoding
  std::vector<Video> videos;
  std::vector<std::size_t> per_dataset;
  PretrainResult result;
  for (const auto& dir : o.datasets) {
    const data::Manifest m = data::read_manifest(dir);
    per_dataset.push_back(0);
    for (const auto& e : m.episodes) {
      if (e.split == "heldout") continue;
      const auto frames = data::read_video(dir / e.video, m.width, m.height);
      if (static_cast<int>(frames.size()) <= o.max_offset) continue;
      videos.push_back({frames_to_tensor(frames)});
      result.frames += frames.size();
      ++per_dataset.back();
    }
  }
  if (videos.empty()) throw std::runtime_error("pretrain: no usable training episodes in the datasets");
  const std::vector<double> weights =
      o.dataset_weights.empty() ? std::vector<double>{} : video_weights_for(o.dataset_weights, per_dataset);

  auto backbone = make_backbone(o.topology, o.seed);
  const int d = backbone->feature_dim();
  torch::nn::Sequential projection(torch::nn::Linear(d, d), torch::nn::ReLU(), torch::nn::Linear(d, 64));
  std::vector<torch::Tensor> params = backbone->parameters();
  for (auto& p : projection->parameters()) params.push_back(p);
  torch::optim::Adam optimizer(params, torch::optim::AdamOptions(o.learning_rate).weight_decay(1e-5));
  backbone->train();

  std::vector<long> lengths;
  for (const auto& v : videos) lengths.push_back(v.frames.size(0));
  Rng rng(o.seed);
  // The order set's own streams: InfoNCE's draws and augmentations stay those of the run without it.
  Rng order_rng = rng.fork(1);
  auto order_gen = at::make_generator<at::CPUGeneratorImpl>(mix_seed(o.seed, 1));
  cli::Progress bar("pretrain", static_cast<std::size_t>(o.steps), "steps");
  for (int step = 0; step < o.steps; ++step) {
    if (o.cosine)
      static_cast<torch::optim::AdamOptions&>(optimizer.param_groups()[0].options())
          .lr(learning_rate_at(o.learning_rate, step, o.steps, true));
    std::vector<torch::Tensor> first, second;
    const StepDraws draws = draw_step(lengths, o, rng, order_rng, weights);
    const std::vector<PairIndex>& pairs = draws.pairs;
    for (const PairIndex& p : pairs) {
      first.push_back(videos[p.video].frames[p.anchor]);
      second.push_back(videos[p.video].frames[p.positive]);
    }
    torch::Tensor images =
        augment(torch::cat({torch::stack(first), torch::stack(second)}, 0), augmentation, gen);
    const long paired = images.size(0);
    // The order term's frames: the InfoNCE anchors, or a set of their own after the pairs' images.
    const std::vector<PairIndex>& ordered_pairs = o.order_frames > 0 ? draws.ordered : pairs;
    const long ordered_from = o.order_frames > 0 ? paired : 0;
    if (o.order_frames > 0) {
      std::vector<torch::Tensor> own;
      for (const PairIndex& p : ordered_pairs) own.push_back(videos[p.video].frames[p.anchor]);
      images = torch::cat({images, augment(torch::stack(own), augmentation, order_gen)}, 0);
    }
    const torch::Tensor features = backbone->forward(images);
    const torch::Tensor projected = projection->forward(features);
    torch::Tensor loss =
        info_nce(projected.narrow(0, 0, paired), o.temperature, o.mask_same_video ? &pairs : nullptr);
    if (o.order_weight > 0) {
      const torch::Tensor& ordered = o.order_on_projection ? projected : features;
      const torch::Tensor order = temporal_order_loss(
          ordered.narrow(0, ordered_from, static_cast<long>(ordered_pairs.size())), ordered_pairs,
          o.order_temperature);
      if (order.defined()) loss = loss + o.order_weight * order;
      result.order_loss.push_back(order.defined() ? order.item<double>() : std::nan(""));
    }
    const double value = loss.item<double>();
    if (!std::isfinite(value))
      throw std::runtime_error("pretrain: loss is not finite at step " + std::to_string(step));
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    result.loss.push_back(value);
    if (o.progress) bar.update(static_cast<std::size_t>(step + 1));
  }
  if (o.progress) bar.finish();
  backbone->eval();
  save_backbone(*backbone, o.out);
  return result;
}

}  // namespace rapl::learn
