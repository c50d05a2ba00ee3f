#include "trainer/learn/rapl_model.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "shared/random/rng.h"
#include "trainer/cli/progress.h"
#include "trainer/io/atomic_file.h"
#include "trainer/learn/evaluate.h"
#include "trainer/learn/standardise.h"

namespace rapl::learn {
namespace {

// Episodes' features stacked as one padded batch B x T x F with lengths.
struct Batch {
  torch::Tensor x, len;
};

Batch stack(const std::vector<const torch::Tensor*>& seqs) {
  long t_max = 0;
  for (const auto* s : seqs) t_max = std::max(t_max, s->size(0));
  const long f = seqs[0]->size(1);
  Batch b{torch::zeros({static_cast<long>(seqs.size()), t_max, f}), torch::empty({static_cast<long>(seqs.size())}, torch::kLong)};
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    b.x[static_cast<long>(i)].narrow(0, 0, seqs[i]->size(0)).copy_(*seqs[i]);
    b.len[static_cast<long>(i)] = seqs[i]->size(0);
  }
  return b;
}

Batch stack(const std::vector<torch::Tensor>& seqs) {
  std::vector<const torch::Tensor*> p;
  for (const auto& x : seqs) p.push_back(&x);
  return stack(p);
}

// An episode's frames as a loss term sees them (`of`): every frame (all_frames), or what a
// training step with a frame stride kept of them. `length` is the episode's full length, the
// frames its return counts (R(x) = sum_t r_t over all of them), whatever a step kept.
struct Frames {
  std::function<const torch::Tensor&(const std::string&)> of;
  const DatasetFeatures* full;
  /// The indices (into the full video) of the frames of(id) holds; null: every frame.
  std::function<const torch::Tensor*(const std::string&)> index = [](const std::string&) { return nullptr; };
  long length(const std::string& id) const { return full->at(id).features.size(0); }
};

Frames all_frames(const DatasetFeatures& f) {
  return {[&f](const std::string& id) -> const torch::Tensor& { return f.at(id).features; }, &f};
}

// The indices of every k-th of t frames, from an offset drawn in [0, min(k, t)): at least one.
torch::Tensor strided_index(long t, int k, Rng& rng) {
  const long offset = static_cast<long>(rng.below(static_cast<std::uint64_t>(std::min<long>(k, t))));
  return torch::arange(offset, t, k, torch::kLong);
}

// Every k-th frame (T x F), from an offset drawn as strided_index does.
torch::Tensor strided(const torch::Tensor& x, int k, Rng& rng) {
  if (k <= 1) return x;
  return x.index_select(0, strided_index(x.size(0), k, rng));
}

// The distinct episodes of a batch of triplets, embedded once: U x T x D (zero-padded), lengths
// and each episode's row. For the last-stage variant this is the step's one pass through the
// last stage, forward and backward, shared by every term of the loss (the demo-anchored term
// used to run the same videos through it a second time).
struct Embedded {
  torch::Tensor e, len;
  std::map<std::string, long> row;
  torch::Tensor rows(const std::vector<const std::string*>& ids) const {
    std::vector<long> r;
    for (const auto* id : ids) r.push_back(row.at(*id));
    return torch::tensor(r);
  }
};

Embedded embed_episodes(const RaplModel& m, const Frames& f, const std::vector<prefs::Triplet>& ts) {
  Embedded out;
  std::vector<const torch::Tensor*> seqs;
  for (const auto& id : prefs::distinct_episodes(ts)) {
    out.row.emplace(id, static_cast<long>(seqs.size()));
    seqs.push_back(&f.of(id));
  }
  const Batch b = stack(seqs);
  out.e = m.embed(b.x);
  out.len = b.len;
  return out;
}

// Distances d(anchor, closer) and d(anchor, farther) for a batch of triplets, from the batch's
// embedded episodes when given (the last-stage variant), else embedding them here. The head
// alone embeds per term as it always has: embedding is cheap there.
std::pair<torch::Tensor, torch::Tensor> distances(const RaplModel& m, const Frames& f,
                                                  const std::vector<prefs::Triplet>& ts,
                                                  const Embedded* embedded = nullptr) {
  std::vector<const std::string*> anchor_ids, other_ids;
  for (const auto& t : ts) anchor_ids.push_back(&t.anchor), other_ids.push_back(&t.closer);
  for (const auto& t : ts) anchor_ids.push_back(&t.anchor), other_ids.push_back(&t.farther);
  const long n = static_cast<long>(ts.size());
  if (embedded) {
    const torch::Tensor a = embedded->rows(anchor_ids), o = embedded->rows(other_ids);
    const TorchOtResult r = entropic_ot(embedded->e.index_select(0, a), embedded->e.index_select(0, o), m.ot,
                                        embedded->len.index_select(0, a), embedded->len.index_select(0, o));
    return {r.total_cost.narrow(0, 0, n), r.total_cost.narrow(0, n, n)};
  }
  if (m.last_stage) {
    const Embedded e = embed_episodes(m, f, ts);
    return distances(m, f, ts, &e);
  }
  std::vector<const torch::Tensor*> anchors, others;
  for (std::size_t i = 0; i < anchor_ids.size(); ++i) {
    anchors.push_back(&f.of(*anchor_ids[i]));
    others.push_back(&f.of(*other_ids[i]));
  }
  const Batch a = stack(anchors), o = stack(others);
  const TorchOtResult r = entropic_ot(m.embed(a.x), m.embed(o.x), m.ot, a.len, o.len);
  return {r.total_cost.narrow(0, 0, n), r.total_cost.narrow(0, n, n)};
}

// Distance of each embedded video (ev: nv x T x D, lengths vlen) to its closest demo,
// min_e d(e, x) (the gradient flows through the argmin, as the reward uses that demo). Pair
// (video i, demo j) sits at i * demos + j. With `times_length`, n_x min_e d(e, x) instead: minus
// the return R(x) = sum_t r_t of x's OT reward.
torch::Tensor closest_demo_distance(const RaplModel& m, const Batch& demos, const torch::Tensor& ev,
                                    const torch::Tensor& vlen, bool times_length) {
  const long nd = demos.x.size(0), nv = ev.size(0);
  const torch::Tensor ed = m.embed(demos.x);
  torch::Tensor d, closest;
  {
    // Every (video, demo) pair without autograd, to find each video's closest demo.
    torch::NoGradGuard no_grad;
    const TorchOtResult all = entropic_ot(ev.detach().repeat_interleave(nd, 0), ed.detach().repeat({nv, 1, 1}), m.ot,
                                          vlen.repeat_interleave(nd), demos.len.repeat({nv}));
    std::tie(d, closest) = all.total_cost.view({nv, nd}).min(1);
  }
  if (ev.requires_grad() || ed.requires_grad()) {
    // The gradient of a minimum is the gradient at its argmin, so only the closest pairs are
    // solved again with autograd: nv problems instead of nv x nd (the term's cost was ~5x the
    // paper's loss before). Values agree with the no-grad pass to the Sinkhorn tolerance.
    d = entropic_ot(ev, ed.index_select(0, closest), m.ot, vlen, demos.len.index_select(0, closest)).total_cost;
  }
  return times_length ? vlen.to(d.scalar_type()) * d : d;
}

torch::Tensor closest_demo_distance(const RaplModel& m, const Batch& demos,
                                    const std::vector<const torch::Tensor*>& videos, bool times_length = false) {
  const Batch v = stack(videos);
  return closest_demo_distance(m, demos, m.embed(v.x), v.len, times_length);
}

// Each distinct video's -R(x) = n_x min_e d(e, x) by row, as the demo-anchored term on returns
// computed it: what the return accuracy ranks.
struct DemoScores {
  torch::Tensor neg_return;
  std::map<std::string, long> row;
};

// The demo-anchored term: every ordering a triplet implies (anchor > closer > farther) with the
// closest demo as the anchor. Mean over the 3 pairs per triplet of the Bradley-Terry loss on the
// OT reward's returns, softplus(R(worse) - R(better)), or with `on_distance` of
// softplus(D(better) - D(worse)). The batch's embedded episodes are used when given. n_x is
// the full video's length: with a frame stride, n_x D over the kept frames estimates -R.
torch::Tensor demo_loss(const RaplModel& m, const Frames& f, const Batch& demos,
                        const std::vector<prefs::Triplet>& ts, bool on_distance, const Embedded* embedded = nullptr,
                        DemoScores* scores = nullptr) {
  std::map<std::string, long> own;
  std::vector<const torch::Tensor*> videos;
  if (!embedded)
    for (const auto& id : prefs::distinct_episodes(ts)) {
      own.emplace(id, static_cast<long>(videos.size()));
      videos.push_back(&f.of(id));
    }
  const std::map<std::string, long>& index = embedded ? embedded->row : own;
  std::vector<long> better, worse;
  for (const auto& t : ts) {
    const long a = index.at(t.anchor), c = index.at(t.closer), w = index.at(t.farther);
    better.insert(better.end(), {a, a, c});
    worse.insert(worse.end(), {c, w, w});
  }
  // Both forms as softplus(s(better) - s(worse)) of a score s that is lower for better videos:
  // D, or -R = n D.
  torch::Tensor d = embedded ? closest_demo_distance(m, demos, embedded->e, embedded->len, false)
                             : closest_demo_distance(m, demos, videos, false);
  if (!on_distance) {
    std::vector<long> n(index.size());
    for (const auto& [id, row] : index) n[static_cast<std::size_t>(row)] = f.length(id);
    d = torch::tensor(n).to(d.scalar_type()) * d;
  }
  if (scores && !on_distance) *scores = {d.detach(), index};
  const torch::Tensor b = torch::tensor(better), k = torch::tensor(worse);
  return torch::nn::functional::softplus(d.index_select(0, b) - d.index_select(0, k)).mean();
}

// The same fraction from the scores the demo-anchored term already computed for these triplets.
double return_accuracy(const DemoScores& s, const std::vector<prefs::Triplet>& ts) {
  if (ts.empty()) return std::nan("");
  std::size_t right = 0;
  const auto score = [&s](const std::string& id) { return s.neg_return[s.row.at(id)].item<double>(); };
  for (const auto& t : ts) right += score(t.closer) < score(t.farther);
  return static_cast<double>(right) / static_cast<double>(ts.size());
}

// Fraction of triplets whose closer video has the higher OT reward return (the held-out
// triplet accuracy `rapl eval` reports), against the closest of `demos`.
double return_accuracy(const RaplModel& m, const DatasetFeatures& f, const Batch& demos,
                       const std::vector<prefs::Triplet>& ts) {
  std::vector<const torch::Tensor*> closer, farther;
  for (const auto& t : ts) {
    closer.push_back(&f.at(t.closer).features);
    farther.push_back(&f.at(t.farther).features);
  }
  if (ts.empty()) return std::nan("");
  // R(closer) > R(farther), with -R = n D.
  const torch::Tensor cc = closest_demo_distance(m, demos, closer, true);
  const torch::Tensor cf = closest_demo_distance(m, demos, farther, true);
  return (cc < cf).to(torch::kDouble).mean().item<double>();
}

// -log P(closer > farther | anchor) with P = e^{-d_c} / (e^{-d_c} + e^{-d_f}).
torch::Tensor bt_loss(const torch::Tensor& d_closer, const torch::Tensor& d_farther) {
  return torch::nn::functional::softplus(d_closer - d_farther).mean();
}

// Standardisation statistics over every frame of the training episodes (of what the head sees).
// Returns those frames standardised, in `ids` order (the rows the PCA start is fitted on).
torch::Tensor standardise_on(RaplModel& m, const DatasetFeatures& f, const std::vector<std::string>& ids) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> rows;
  for (const auto& id : ids) rows.push_back(m.pooled(f.at(id).features));
  const torch::Tensor all = torch::cat(rows, 0);
  const Standardisation s = fit_standardisation(all);
  m.mean = s.mean;
  m.inv_std = s.inv_std;
  return s.apply(all);
}

void check_time_contrastive(int window, double temperature) {
  if (window < 1 || !(temperature > 0) || !std::isfinite(temperature))
    throw std::invalid_argument("time-contrastive term: need window >= 1 and a finite temperature > 0");
}

}  // namespace

torch::Tensor time_contrastive_loss(const torch::Tensor& e, int window, double temperature) {
  check_time_contrastive(window, temperature);
  const long n = e.size(0);
  if (n <= window + 1) return torch::zeros({}, e.options());
  const torch::Tensor z = torch::nn::functional::normalize(e, torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor idx = torch::arange(n, torch::kLong);
  const torch::Tensor gap = (idx.unsqueeze(1) - idx.unsqueeze(0)).abs();
  const double neg_inf = -std::numeric_limits<double>::infinity();
  const torch::Tensor logits = (z.matmul(z.t()) / temperature).masked_fill(gap == 0, neg_inf);
  const torch::Tensor positives = logits.masked_fill(gap > window, neg_inf);
  return (torch::logsumexp(logits, 1) - torch::logsumexp(positives, 1)).mean();
}

void check_finite(const DatasetFeatures& f) {
  for (const auto& e : f.episodes) {
    const torch::Tensor bad = (~torch::isfinite(e.features)).any(1).nonzero();
    if (bad.numel() > 0)
      throw std::runtime_error("features of episode " + e.id + " frame " +
                               std::to_string(bad[0][0].item<long>()) + " are not finite (NaN or inf)");
  }
}

void check_triplets(const DatasetFeatures& f, const std::vector<prefs::Triplet>& ts) {
  if (const auto missing = prefs::first_missing_episode(ts, f.manifest))
    throw std::runtime_error("triplet " + std::to_string(missing->first + 1) + ": episode '" + missing->second +
                             "' is not in the dataset");
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const prefs::Triplet& t = ts[i];
    // The file reader refuses these; triplets built in memory are checked here.
    if (!t.names_three_episodes())
      throw std::runtime_error("triplet " + std::to_string(i + 1) + " (" + t.anchor + ", " + t.closer + ", " +
                               t.farther + ") names an episode twice; a triplet needs three different videos");
  }
  check_finite(f);
}

void check_validation_fraction(double fraction) {
  if (!std::isfinite(fraction) || fraction < 0 || fraction >= 1) {
    std::ostringstream m;
    m << "validation fraction must be in [0, 1), not " << fraction;
    throw std::invalid_argument(m.str());
  }
}

ValidationSplit split_validation(const std::vector<prefs::Triplet>& shuffled, double fraction) {
  check_validation_fraction(fraction);
  if (shuffled.size() < 2) throw std::invalid_argument("need at least 2 triplets to train");
  const auto n = static_cast<long>(shuffled.size());
  const long n_val = std::clamp(std::lround(fraction * static_cast<double>(n)), 1L, n - 1);
  return {{shuffled.begin(), shuffled.begin() + n_val}, {shuffled.begin() + n_val, shuffled.end()}};
}

torch::Tensor RaplModel::pooled(const torch::Tensor& x) const {
  if (!last_stage) return x;
  std::vector<long> shape(x.sizes().begin(), x.sizes().end());
  const torch::Tensor y = last_stage->forward_last_stage(x.reshape({-1, map_shape.at(0), map_shape.at(1), map_shape.at(2)}));
  shape.back() = y.size(1);
  return y.reshape(shape);
}

torch::Tensor RaplModel::embed(const torch::Tensor& features) const {
  return torch::nn::functional::linear((pooled(features) - mean) * inv_std, weight, bias);
}

void save_model(const RaplModel& m, const std::filesystem::path& file) {
  torch::serialize::OutputArchive a;
  a.write("rapl.model.method", c10::IValue(m.method));
  a.write("rapl.model.backbone_topology", c10::IValue(m.backbone_topology));
  a.write("rapl.model.backbone_digest", c10::IValue(static_cast<std::int64_t>(m.backbone_digest)));
  a.write("rapl.model.backbone_file", c10::IValue(m.backbone_file));
  a.write("rapl.model.epsilon", c10::IValue(m.ot.epsilon));
  a.write("rapl.model.ot_iterations", c10::IValue(static_cast<std::int64_t>(m.ot.max_iterations)));
  a.write("rapl.model.ot_tolerance", c10::IValue(m.ot.tolerance));
  a.write("mean", m.mean);
  a.write("inv_std", m.inv_std);
  a.write("weight", m.weight.detach());
  a.write("bias", m.bias.detach());
  if (m.demo_mean.defined()) a.write("demo_mean", m.demo_mean);
  if (m.frame_width > 0) a.write("rapl.model.frame_size", torch::tensor({m.frame_width, m.frame_height}));
  if (m.last_stage) {
    a.write("rapl.model.map_shape", torch::tensor(m.map_shape));
    for (const auto& [name, t] : last_stage_tensors(*m.last_stage)) a.write("last_stage." + name, t.detach());
  }
  std::ostringstream bytes;
  a.save_to(bytes);
  io::write_file_atomic(file, bytes.str());
}

RaplModel load_model(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw std::runtime_error(file.string() + ": no such file");
  torch::serialize::InputArchive a;
  try {
    a.load_from(file.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a model file (" + e.what_without_backtrace() + ")");
  }
  RaplModel m;
  c10::IValue v;
  auto need = [&](const char* key) {
    if (!a.try_read(key, v)) throw std::runtime_error(file.string() + ": not a RAPL model (no " + key + ")");
    return v;
  };
  m.method = need("rapl.model.method").toStringRef();
  m.backbone_topology = need("rapl.model.backbone_topology").toStringRef();
  m.backbone_digest = static_cast<std::uint64_t>(need("rapl.model.backbone_digest").toInt());
  m.backbone_file = need("rapl.model.backbone_file").toStringRef();
  m.ot.epsilon = need("rapl.model.epsilon").toDouble();
  m.ot.max_iterations = static_cast<int>(need("rapl.model.ot_iterations").toInt());
  m.ot.tolerance = need("rapl.model.ot_tolerance").toDouble();
  for (auto [key, t] : {std::pair{"mean", &m.mean}, {"inv_std", &m.inv_std}, {"weight", &m.weight}, {"bias", &m.bias}})
    if (!a.try_read(key, *t)) throw std::runtime_error(file.string() + ": missing tensor '" + key + "'");
  if (m.weight.dim() != 2 || m.weight.size(1) != m.mean.size(0) || m.bias.size(0) != m.weight.size(0))
    throw std::runtime_error(file.string() + ": inconsistent head shapes");
  if (a.try_read("demo_mean", m.demo_mean) &&  // optional: models trained without demos have none
      (m.demo_mean.dim() != 1 || m.demo_mean.size(0) != m.mean.size(0) || !torch::isfinite(m.demo_mean).all().item<bool>()))
    throw std::runtime_error(file.string() + ": tensor 'demo_mean' must hold " + std::to_string(m.mean.size(0)) +
                             " finite values");
  torch::Tensor frame_size;
  if (a.try_read("rapl.model.frame_size", frame_size)) {  // optional: older files have none
    if (frame_size.numel() != 2 || (frame_size < 1).any().item<bool>())
      throw std::runtime_error(file.string() + ": bad frame size (two positive pixel counts expected)");
    m.frame_width = static_cast<int>(frame_size[0].item<long>());
    m.frame_height = static_cast<int>(frame_size[1].item<long>());
  }
  torch::Tensor map_shape;
  if (a.try_read("rapl.model.map_shape", map_shape)) {  // the last-stage variant
    if (map_shape.numel() != 3 || (map_shape < 1).any().item<bool>())
      throw std::runtime_error(file.string() + ": bad last-stage input shape");
    for (long i = 0; i < 3; ++i) m.map_shape.push_back(map_shape[i].item<long>());
    try {
      m.last_stage = make_backbone(m.backbone_topology, 0);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file.string() + ": " + e.what());
    }
    torch::NoGradGuard no_grad;
    for (auto& [name, t] : last_stage_tensors(*m.last_stage)) {
      torch::Tensor v;
      if (!a.try_read("last_stage." + name, v)) throw std::runtime_error(file.string() + ": missing tensor 'last_stage." + name + "'");
      if (v.sizes() != t.sizes())
        throw std::runtime_error(file.string() + ": tensor 'last_stage." + name + "' has shape " + c10::str(v.sizes()) +
                                 ", expected " + c10::str(t.sizes()));
      t.copy_(v);
    }
    for (auto& p : m.last_stage->parameters()) p.set_requires_grad(false);
    m.last_stage->eval();
    if (m.mean.size(0) != m.last_stage->feature_dim())
      throw std::runtime_error(file.string() + ": inconsistent head shapes");
  }
  return m;
}

namespace {
std::string frame_size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

void check_backbone(const RaplModel& m, const DatasetFeatures& f) {
  if (m.frame_width > 0 && (m.frame_width != f.manifest.width || m.frame_height != f.manifest.height))
    throw std::runtime_error("the model was trained on " + frame_size_text(m.frame_width, m.frame_height) +
                             " frames but these videos are " + frame_size_text(f.manifest.width, f.manifest.height) +
                             "; record them at " + frame_size_text(m.frame_width, m.frame_height));
  if (static_cast<bool>(m.last_stage) != f.last_stage_input)
    throw std::runtime_error(m.last_stage ? "the model trains the backbone's last stage (rapl-last-stage) and needs the "
                                            "last stage's input maps, not pooled features"
                                          : "the model takes pooled backbone features, not the last stage's input maps");
  if (m.last_stage && std::vector<long>(m.map_shape) != f.map_shape)
    throw std::runtime_error("the model's last stage takes maps of another shape than these features (another resolution?)");
  if (m.backbone_topology != f.topology || m.backbone_digest != f.digest)
    throw std::runtime_error("the model was trained on backbone " + m.backbone_topology +
                             " (weights " + std::to_string(m.backbone_digest) + ") but the features come from " +
                             f.topology + " (weights " + std::to_string(f.digest) +
                             "); use the backbone the model was trained with");
}

DatasetFeatures model_features(const RaplModel& m, const std::filesystem::path& dataset, Backbone& backbone,
                               bool progress) {
  DatasetFeatures f = dataset_features(dataset, backbone, progress, m.last_stage != nullptr);
  try {
    check_backbone(m, f);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(dataset.string() + ": " + e.what());
  }
  return f;
}

void check_frame_size(const data::Manifest& m, const std::filesystem::path& dataset, const data::Manifest& reference,
                      const std::string& reference_name) {
  if (m.width != reference.width || m.height != reference.height)
    throw std::runtime_error(dataset.string() + ": its videos are " + frame_size_text(m.width, m.height) + " but " +
                             reference_name + "'s are " + frame_size_text(reference.width, reference.height) +
                             "; every dataset a model sees needs one frame size");
}

RaplModel pretrained_ot_model(const DatasetFeatures& f, const TorchOtParams& ot) {
  if (f.last_stage_input) throw std::invalid_argument("pretrained-ot takes pooled backbone features");
  RaplModel m;
  m.method = "pretrained-ot";
  m.backbone_topology = f.topology;
  m.backbone_digest = f.digest;
  m.frame_width = f.manifest.width;
  m.frame_height = f.manifest.height;
  m.ot = ot;
  std::vector<std::string> ids;
  for (const auto& e : f.manifest.episodes)
    if (e.split == "train") ids.push_back(e.id);
  standardise_on(m, f, ids);
  m.weight = torch::eye(f.dim);
  m.bias = torch::zeros({f.dim});
  return m;
}

RaplTrainOptions resolved(const RaplTrainOptions& options, bool last_stage) {
  if (options.frame_stride < 0) throw std::invalid_argument("frame stride must be >= 1, or 0 for the default");
  if (options.patience < -1) throw std::invalid_argument("patience must be >= 0, or -1 for the default");
  RaplTrainOptions o = options;
  // The time-contrastive term's window counts frames, so it keeps every frame; the frame term
  // compares a strided step's frames with their own start costs.
  if (o.frame_stride == 0) o.frame_stride = last_stage && o.time_weight == 0 ? kLastStageFrameStride : 1;
  if (o.patience == -1) o.patience = last_stage ? kLastStagePatience : 0;
  if (o.frame_stride > 1 && o.time_weight > 0)
    throw std::invalid_argument("a frame stride above 1 cannot be combined with the time-contrastive term");
  return o;
}

RaplModel train_rapl(const DatasetFeatures& f, const std::vector<prefs::Triplet>& triplets,
                     const RaplTrainOptions& options, RaplTrainHistory* history,
                     const std::vector<torch::Tensor>& demo_features, Backbone* backbone) {
  const RaplTrainOptions o = resolved(options, f.last_stage_input);
  if (o.epochs < 1 || o.batch < 1) throw std::invalid_argument("need epochs >= 1 and a batch of >= 1 triplets");
  check_triplets(f, triplets);
  if (f.last_stage_input && !backbone)
    throw std::invalid_argument("training the last stage needs the backbone the features came from");
  if (f.last_stage_input && (backbone->topology() != f.topology || weights_digest(*backbone) != f.digest))
    throw std::invalid_argument("the backbone is not the one these last-stage input features came from");
  if (o.last_stage_learning_rate < 0 || !std::isfinite(o.last_stage_learning_rate))
    throw std::invalid_argument("last-stage learning rate must be finite and >= 0");
  if (o.demo_weight < 0 || !std::isfinite(o.demo_weight))
    throw std::invalid_argument("demo weight must be finite and >= 0");
  if (o.frame_weight < 0 || !std::isfinite(o.frame_weight))
    throw std::invalid_argument("frame weight must be finite and >= 0");
  if (o.far_anchor_weight < 0 || !std::isfinite(o.far_anchor_weight))
    throw std::invalid_argument("far-anchor weight must be finite and >= 0");
  if (o.time_weight < 0 || !std::isfinite(o.time_weight))
    throw std::invalid_argument("time-contrastive weight must be finite and >= 0");
  if (o.time_weight > 0) check_time_contrastive(o.time_window, o.time_temperature);
  if (o.loss_epsilon < 0 || !std::isfinite(o.loss_epsilon))
    throw std::invalid_argument("loss epsilon must be finite and >= 0 (0: the reward epsilon)");
  if (o.demo_weight > 0 && demo_features.empty())
    throw std::invalid_argument(
        "the demo-anchored term (demo weight > 0, the default) needs the expert demos; demo weight 0 trains on the paper's loss alone");
  for (std::size_t i = 0; i < demo_features.size(); ++i)
    if (demo_features[i].dim() != 2 || demo_features[i].size(0) < 1 || demo_features[i].size(1) != f.dim ||
        !torch::isfinite(demo_features[i]).all().item<bool>())
      throw std::invalid_argument("expert demo " + std::to_string(i + 1) + ": features must be finite, T x " +
                                  std::to_string(f.dim) + " with T >= 1");
  if (triplets.size() < 2) throw std::runtime_error("need at least 2 triplets to train");
  const int head_input = f.last_stage_input ? backbone->feature_dim() : f.dim;  // what the head sees
  if (o.embedding_dim < 1 || o.embedding_dim > head_input)
    throw std::invalid_argument("embedding dim must be in [1, feature dim " + std::to_string(head_input) + "]");
  RaplModel m;
  if (f.last_stage_input) {  // before seeding: copy_last_stage builds a backbone from its own seed
    m.method = "rapl-last-stage";
    m.last_stage = copy_last_stage(*backbone);
    m.map_shape = f.map_shape;
  }
  torch::manual_seed(static_cast<std::int64_t>(o.seed & 0x7FFFFFFFFFFFFFFFULL));
  Rng rng(o.seed);

  // Split triplets into training and validation (seeded shuffle).
  std::vector<prefs::Triplet> shuffled = triplets;
  for (std::size_t i = shuffled.size(); i > 1; --i) std::swap(shuffled[i - 1], shuffled[rng.below(i)]);
  ValidationSplit split = split_validation(shuffled, o.validation_fraction);
  const std::vector<prefs::Triplet> val = std::move(split.validation);
  std::vector<prefs::Triplet> train = std::move(split.train);

  m.backbone_topology = f.topology;
  m.backbone_digest = f.digest;
  m.frame_width = f.manifest.width;
  m.frame_height = f.manifest.height;
  // The loss's OT may be sharper than the reward's (loss_epsilon); the model keeps the reward's.
  m.ot = {o.loss_epsilon > 0 ? o.loss_epsilon : o.epsilon, o.ot_iterations, 1e-6};
  // Standardise with the frames of the episodes the training triplets show.
  std::set<std::string> seen;
  for (const auto& t : train) seen.insert({t.anchor, t.closer, t.farther});
  const torch::Tensor standardised = standardise_on(m, f, {seen.begin(), seen.end()});

  // Initialise the head at the PCA projection of the standardised training frames, so it starts
  // from the backbone's own geometry, and keep it near it.
  {
    torch::NoGradGuard no_grad;
    const LinearMap pca = pca_projection(standardised, o.embedding_dim);
    m.weight = pca.weight;
    m.bias = pca.bias;
  }
  const torch::Tensor w0 = m.weight.clone(), b0 = m.bias.clone();
  const Batch demos = demo_features.empty() ? Batch{} : stack(demo_features);
  // The frame term's targets, the start head's frame-to-frame costs, fixed for the whole run.
  std::map<std::string, torch::Tensor> start_costs;
  if (o.frame_weight > 0) {
    torch::NoGradGuard no_grad;
    const auto add = [&](const std::vector<prefs::Triplet>& ts) {
      for (const auto& id : prefs::distinct_episodes(ts))
        if (!start_costs.count(id)) {
          const torch::Tensor e0 = m.embed(f.at(id).features);  // the start head
          start_costs.emplace(id, cosine_cost(e0, e0));
        }
    };
    add(train);
    add(val);
  }
  // The objective: the paper's Bradley-Terry term, plus the demo-anchored, frame and
  // time-contrastive terms when weighted.
  const Frames every_frame = all_frames(f);
  const auto objective = [&](const std::vector<prefs::Triplet>& ts, const Frames& frames, const Batch& demo_frames,
                             torch::Tensor* d_closer, torch::Tensor* d_farther, DemoScores* scores = nullptr) {
    // The last-stage variant embeds the batch's episodes once for every term.
    std::optional<Embedded> shared;
    if (m.last_stage) shared = embed_episodes(m, frames, ts);
    const Embedded* embedded = shared ? &*shared : nullptr;
    auto [dc, df] = distances(m, frames, ts, embedded);
    torch::Tensor loss = bt_loss(dc, df);
    if (o.far_anchor_weight > 0) {
      // The same ranking read from its other end: the worst video is nearer the middle one
      // than the best one, d(farther, closer) < d(farther, anchor).
      const auto [mc, mf] = distances(m, frames, read_from_farther(ts), embedded);
      loss = loss + o.far_anchor_weight * bt_loss(mc, mf);
    }
    if (o.demo_weight > 0)
      loss = loss + o.demo_weight * demo_loss(m, frames, demo_frames, ts, o.demo_on_distance, embedded, scores);
    if (o.frame_weight > 0 || o.time_weight > 0) {
      std::set<std::string> ids;
      for (const auto& t : ts) ids.insert({t.anchor, t.closer, t.farther});
      torch::Tensor frame = torch::zeros({}), time_term = torch::zeros({});
      for (const auto& id : ids) {
        const torch::Tensor e = embedded ? embedded->e[embedded->row.at(id)].narrow(0, 0, frames.of(id).size(0))
                                         : m.embed(frames.of(id));
        if (o.frame_weight > 0) {
          // A strided step's frames are compared with the start costs of the same frames.
          const torch::Tensor* kept = frames.index(id);
          const torch::Tensor& start = start_costs.at(id);
          const torch::Tensor target = kept ? start.index_select(0, *kept).index_select(1, *kept) : start;
          frame = frame + (cosine_cost(e, e) - target).pow(2).mean();
        }
        if (o.time_weight > 0) time_term = time_term + time_contrastive_loss(e, o.time_window, o.time_temperature);
      }
      const double n = static_cast<double>(ids.size());
      if (o.frame_weight > 0) loss = loss + o.frame_weight * frame / n;
      if (o.time_weight > 0) loss = loss + o.time_weight * time_term / n;
    }
    if (d_closer) *d_closer = dc, *d_farther = df;
    return loss;
  };
  m.weight.set_requires_grad(true);
  m.bias.set_requires_grad(true);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(std::vector<torch::Tensor>{m.weight, m.bias},
                      std::make_unique<torch::optim::AdamOptions>(o.learning_rate));
  // The last stage's parameters (BatchNorm running statistics stay as pre-trained) and their
  // pre-trained values, which the anchor term pulls them towards.
  std::vector<torch::Tensor> stage, stage0;
  if (m.last_stage) {
    for (auto& p : m.last_stage->named_parameters())
      if (p.key().rfind(m.last_stage->last_stage_prefix(), 0) == 0) {
        stage.push_back(p.value());
        stage0.push_back(p.value().detach().clone());
      } else {
        p.value().set_requires_grad(false);
      }
    groups.emplace_back(stage, std::make_unique<torch::optim::AdamOptions>(o.last_stage_learning_rate));
  }
  torch::optim::Adam opt(groups, torch::optim::AdamOptions(o.learning_rate));
  const auto anchor_term = [&] {
    torch::Tensor a = (m.weight - w0).pow(2).sum() + (m.bias - b0).pow(2).sum();
    for (std::size_t i = 0; i < stage.size(); ++i) a = a + (stage[i] - stage0[i]).pow(2).sum();
    return a;
  };
  const auto snapshot = [&] {
    std::vector<torch::Tensor> out;
    for (const auto& p : stage) out.push_back(p.detach().clone());
    return out;
  };
  std::vector<torch::Tensor> best_stage = snapshot();

  RaplTrainHistory h;
  h.train_triplets = train.size();
  h.val_triplets = val.size();
  h.validation = val;
  double best = std::numeric_limits<double>::infinity();
  torch::Tensor best_w = m.weight.detach().clone(), best_b = m.bias.detach().clone();
  // The frame stride's offsets come from their own generator, so the triplets' split and
  // shuffles are those of stride 1. (Seeded by a constant mix of the seed rather than
  // rng.fork(): the variant's measured figures of 2026-12-21 came from this stream.)
  Rng frame_rng(o.seed ^ 0x5DEECE66DULL);
  std::map<std::string, torch::Tensor> kept, kept_index;  // a strided step's frames of each episode, and their indices
  const Frames kept_frames{[&kept](const std::string& id) -> const torch::Tensor& { return kept.at(id); }, &f,
                           [&kept_index](const std::string& id) { return &kept_index.at(id); }};
  cli::Progress bar("train rapl", static_cast<std::size_t>(o.epochs), "epochs");
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (std::size_t i = train.size(); i > 1; --i) std::swap(train[i - 1], train[rng.below(i)]);
    double sum = 0;
    std::size_t steps = 0;
    for (std::size_t s = 0; s < train.size(); s += static_cast<std::size_t>(o.batch), ++steps) {
      const std::vector<prefs::Triplet> batch(train.begin() + static_cast<long>(s),
                                              train.begin() + static_cast<long>(std::min(train.size(), s + o.batch)));
      torch::Tensor loss;
      if (o.frame_stride > 1) {
        kept.clear();
        kept_index.clear();
        for (const auto& id : prefs::distinct_episodes(batch)) {
          const torch::Tensor& x = f.at(id).features;
          const torch::Tensor index = strided_index(x.size(0), o.frame_stride, frame_rng);
          kept.emplace(id, x.index_select(0, index));
          kept_index.emplace(id, index);
        }
        std::vector<torch::Tensor> demo_kept;
        if (o.demo_weight > 0)
          for (const auto& d : demo_features) demo_kept.push_back(strided(d, o.frame_stride, frame_rng));
        loss = objective(batch, kept_frames, demo_kept.empty() ? Batch{} : stack(demo_kept), nullptr, nullptr);
      } else {
        loss = objective(batch, every_frame, demos, nullptr, nullptr);
      }
      const double value = loss.item<double>();
      if (!std::isfinite(value))
        throw std::runtime_error("training diverged: loss is " + std::to_string(value) + " at epoch " +
                                 std::to_string(epoch + 1) + ", step " + std::to_string(steps + 1) +
                                 " (counted from 1); try a lower learning rate");
      loss = loss + o.anchor_weight * anchor_term();
      opt.zero_grad();
      loss.backward();
      opt.step();
      sum += value;
    }
    torch::NoGradGuard no_grad;
    torch::Tensor vc, vf;
    DemoScores val_scores;
    const double val_loss = objective(val, every_frame, demos, &vc, &vf, &val_scores).item<double>();
    if (!std::isfinite(val_loss))
      throw std::runtime_error("training diverged: validation loss is " + std::to_string(val_loss) + " at epoch " +
                               std::to_string(epoch + 1) + " (counted from 1), after its last step; try a lower learning rate");
    h.train_loss.push_back(sum / static_cast<double>(steps));
    h.val_loss.push_back(val_loss);
    h.val_accuracy.push_back((vc < vf).to(torch::kDouble).mean().item<double>());
    // The validation loss's demo-anchored term on returns has just scored every validation
    // video; otherwise the videos are scored here.
    if (history && !demo_features.empty())
      h.val_return_accuracy.push_back(val_scores.neg_return.defined() ? return_accuracy(val_scores, val)
                                                                      : return_accuracy(m, f, demos, val));
    if (val_loss < best) {
      best = val_loss;
      h.best_epoch = epoch;
      best_w = m.weight.detach().clone();
      best_b = m.bias.detach().clone();
      best_stage = snapshot();
    }
    h.epochs_run = epoch + 1;
    if (o.progress) bar.update(static_cast<std::size_t>(epoch + 1));
    if (o.patience > 0 && epoch - h.best_epoch >= o.patience) break;
  }
  if (o.progress) bar.finish();
  m.weight = best_w;
  m.bias = best_b;
  {
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < stage.size(); ++i) {
      stage[i].copy_(best_stage[i]);
      stage[i].set_requires_grad(false);
    }
  }
  m.ot.epsilon = o.epsilon;
  if (!demo_features.empty()) m.demo_mean = demo_feature_mean(m, demo_features);
  if (history) *history = h;
  return m;
}

torch::Tensor demo_feature_mean(const RaplModel& m, const std::vector<torch::Tensor>& demos) {
  if (demos.empty()) throw std::invalid_argument("demo_feature_mean: no demos");
  torch::NoGradGuard no_grad;
  return m.pooled(torch::cat(demos, 0)).mean(0);
}

RaplModel recentred_on(const RaplModel& m, const std::vector<torch::Tensor>& demos) {
  if (!m.demo_mean.defined())
    throw std::invalid_argument(
        "the model records no demo mean: it was trained without demos (rapl train rapl --demo-weight 0 and no "
        "--demos), and re-centring needs the training demos' mean; train it with --demos");
  RaplModel r = m;
  r.demo_mean = demo_feature_mean(m, demos);  // these demos are now where the training demos sat
  r.mean = m.mean + (r.demo_mean - m.demo_mean);
  return r;
}

torch::Tensor demo_anchored_loss(const RaplModel& m, const DatasetFeatures& f, const std::vector<torch::Tensor>& demos,
                                 const std::vector<prefs::Triplet>& ts, bool on_distance) {
  check_triplets(f, ts);
  if (demos.empty()) throw std::invalid_argument("demo_anchored_loss: no demos");
  return demo_loss(m, all_frames(f), stack(demos), ts, on_distance);
}

double return_triplet_accuracy(const RaplModel& m, const DatasetFeatures& f, const std::vector<torch::Tensor>& demos,
                               const std::vector<prefs::Triplet>& ts) {
  check_triplets(f, ts);
  if (demos.empty()) throw std::invalid_argument("return_triplet_accuracy: no demos");
  torch::NoGradGuard no_grad;
  return return_accuracy(m, f, stack(demos), ts);
}

torch::Tensor preference_loss(const RaplModel& m, const DatasetFeatures& f, const std::vector<prefs::Triplet>& ts) {
  check_triplets(f, ts);
  const auto [dc, df] = distances(m, all_frames(f), ts);
  return bt_loss(dc, df);
}

std::vector<prefs::Triplet> read_from_farther(const std::vector<prefs::Triplet>& triplets) {
  std::vector<prefs::Triplet> out = triplets;
  for (auto& t : out) std::swap(t.anchor, t.farther);
  return out;
}

double triplet_accuracy(const RaplModel& m, const DatasetFeatures& f, const std::vector<prefs::Triplet>& ts) {
  check_triplets(f, ts);
  torch::NoGradGuard no_grad;
  const auto [dc, df] = distances(m, all_frames(f), ts);
  return (dc < df).to(torch::kDouble).mean().item<double>();
}

torch::Tensor ot_reward(const RaplModel& m, const torch::Tensor& video, const std::vector<torch::Tensor>& demos,
                        int* demo_index) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> embedded;
  for (const auto& d : demos) embedded.push_back(m.embed(d));
  return ot_reward_embedded(m.embed(video), embedded, m.ot, demo_index);
}

}  // namespace rapl::learn
