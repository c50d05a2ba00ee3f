// RAPL training on a synthetic problem where the preference lives in one feature direction
// hidden among distractors: the trained embedding must separate held-out triplets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>
#include <utility>

#include "shared/random/rng.h"
#include "tests/support/temp_dir.h"
#include "trainer/learn/rapl_model.h"
#include "trainer/learn/rlhf.h"

namespace rapl::learn {
namespace {
using testing_support::TempDir;

// Episodes of 12 frames, 16-d features: quality q (the GT return) along one direction, plus a
// slow drift over the episode; three strong distractor directions that carry no preference;
// noise.
DatasetFeatures synthetic(int episodes, std::uint64_t seed) {
  DatasetFeatures f;
  f.topology = "synthetic";
  f.digest = 42;
  f.dim = 16;
  Rng rng(seed);
  torch::manual_seed(static_cast<long>(seed));
  for (int e = 0; e < episodes; ++e) {
    data::EpisodeEntry entry;
    entry.id = "ep-" + std::to_string(1000 + e);
    const double q = rng.uniform();
    entry.gt_return = q;
    entry.split = e % 4 == 3 ? "heldout" : "train";
    entry.length = 12;
    f.manifest.episodes.push_back(entry);
    torch::Tensor x = 0.05 * torch::randn({12, 16});
    for (int t = 0; t < 12; ++t) {
      x[t][0] += 2.0 * q + 0.3 * t / 12.0;
      x[t][1] += 3.0 * rng.normal();
      x[t][2] += 3.0 * rng.normal();
      x[t][3] += 3.0 * std::sin(0.5 * t + rng.uniform(0, 6));
      x[t][4] += 1.0;
    }
    f.episodes.push_back({entry.id, x});
  }
  return f;
}

std::vector<prefs::Triplet> triplets(const DatasetFeatures& f, int n, bool heldout, std::uint64_t seed) {
  prefs::SimulatedHumanOptions o;
  o.triplets = n;
  o.seed = seed;
  o.include_heldout = heldout;
  if (heldout)
    for (const auto& e : f.manifest.episodes)
      if (e.split == "train") o.exclude.insert(e.id);
  return prefs::simulate_human(f.manifest, o);
}

TEST(RaplTrain, SeparatesHeldOutTriplets) {
  const DatasetFeatures f = synthetic(80, 1);
  RaplTrainOptions o;
  o.demo_weight = 0;  // the paper's loss alone
  o.embedding_dim = 4;
  o.epochs = 40;
  o.epsilon = 0.1;
  o.seed = 2;
  o.progress = false;
  RaplTrainHistory h;
  const RaplModel m = train_rapl(f, triplets(f, 150, false, 3), o, &h);
  const auto held = triplets(f, 200, true, 4);
  const double before = triplet_accuracy(pretrained_ot_model(f, m.ot), f, held);
  const double after = triplet_accuracy(m, f, held);
  EXPECT_GT(after, 0.9) << "pretrained-OT on the same features: " << before;
  EXPECT_GT(after, before);
  EXPECT_EQ(h.train_triplets + h.val_triplets, 150u);
  EXPECT_EQ(h.val_triplets, 30u);
  EXPECT_LT(h.val_loss[h.best_epoch], h.val_loss[0]);
}

// Three epochs of a 4-d head, seed 7, the paper's loss alone (these problems have no demos):
// enough to tell two trainings apart.
RaplTrainOptions short_run() {
  RaplTrainOptions o;
  o.demo_weight = 0;
  o.embedding_dim = 4;
  o.epochs = 3;
  o.seed = 7;
  o.progress = false;
  return o;
}

TEST(RaplTrain, DeterministicPerSeed) {
  const DatasetFeatures f = synthetic(30, 5);
  const auto ts = triplets(f, 40, false, 6);
  RaplTrainOptions o = short_run();
  const RaplModel a = train_rapl(f, ts, o, nullptr), b = train_rapl(f, ts, o, nullptr);
  EXPECT_TRUE(torch::equal(a.weight, b.weight));
  o.seed = 8;
  EXPECT_FALSE(torch::equal(a.weight, train_rapl(f, ts, o, nullptr).weight));
}

TEST(RaplTrain, LossEpsilonTrainsSharperAndKeepsTheRewardEpsilon) {
  const DatasetFeatures f = synthetic(30, 5);
  const auto ts = triplets(f, 40, false, 6);
  RaplTrainOptions o = short_run();
  const RaplModel same = train_rapl(f, ts, o, nullptr);
  o.loss_epsilon = o.epsilon;  // explicit and equal: the same training
  EXPECT_TRUE(torch::equal(same.weight, train_rapl(f, ts, o, nullptr).weight));
  o.loss_epsilon = 0.1;
  const RaplModel sharp = train_rapl(f, ts, o, nullptr);
  EXPECT_EQ(sharp.ot.epsilon, o.epsilon);  // the reward's
  EXPECT_FALSE(torch::equal(same.weight, sharp.weight));
  o.loss_epsilon = -1;
  EXPECT_THROW(train_rapl(f, ts, o, nullptr), std::invalid_argument);
}

// The 15-epoch run (lr 1e-2) without an extra term, with the term at weight 0 (which must be
// the paper's loss bit for bit), with it at weight 1, and the untrained PCA start.
struct TermRuns {
  RaplModel plain, with_term, start;
};
TermRuns train_with_term(const DatasetFeatures& f, const std::vector<prefs::Triplet>& ts,
                         double RaplTrainOptions::*weight) {
  RaplTrainOptions o = short_run();
  o.epochs = 15;
  o.learning_rate = 1e-2;
  TermRuns r;
  r.plain = train_rapl(f, ts, o, nullptr);
  o.*weight = 0;
  EXPECT_TRUE(torch::equal(r.plain.weight, train_rapl(f, ts, o, nullptr).weight));
  o.*weight = 1;
  r.with_term = train_rapl(f, ts, o, nullptr);
  o = short_run();
  o.learning_rate = 0;
  r.start = train_rapl(f, ts, o, nullptr);
  o.*weight = -1;
  EXPECT_THROW(train_rapl(f, ts, o, nullptr), std::invalid_argument);
  return r;
}

TEST(RaplTrain, FrameTermKeepsEachVideosOwnGeometry) {
  // The frame term pulls every training video's frame-to-frame cost matrix towards its value
  // under the PCA start: with it the matrices move less than without, and held-out triplets are
  // still separated; weight 0 is the paper's loss bit for bit.
  const DatasetFeatures f = synthetic(60, 21);
  const auto ts = triplets(f, 80, false, 22);
  const auto [plain, kept, start] = train_with_term(f, ts, &RaplTrainOptions::frame_weight);
  const auto drift = [&](const RaplModel& m) {
    torch::NoGradGuard no_grad;
    double sum = 0;
    for (const auto& e : f.episodes) {
      const torch::Tensor a = m.embed(e.features), b = start.embed(e.features);
      sum += (cosine_cost(a, a) - cosine_cost(b, b)).pow(2).mean().item<double>();
    }
    return sum / static_cast<double>(f.episodes.size());
  };
  EXPECT_LT(drift(kept), 0.5 * drift(plain)) << "without the term: " << drift(plain);
  const auto held = triplets(f, 200, true, 23);
  EXPECT_GT(triplet_accuracy(kept, f, held), triplet_accuracy(start, f, held) + 0.05)
      << "plain: " << triplet_accuracy(plain, f, held);
}

TEST(RaplTrain, FarAnchorTermReadsTheRankingFromItsOtherEnd) {
  // The term asks d(farther, closer) < d(farther, anchor) of every training triplet. On this
  // problem the paper's loss alone leaves held-out triplets read that way (the worst video as
  // anchor) near chance: measured 0.525 (start 0.575), against 0.885 with the term, while the
  // paper's reading stays separated (0.955 without, 0.935 with). Weight 0 is the paper's loss
  // bit for bit.
  const DatasetFeatures f = synthetic(60, 43);
  const auto ts = triplets(f, 80, false, 44);
  const auto [plain, far, start] = train_with_term(f, ts, &RaplTrainOptions::far_anchor_weight);
  const auto held = triplets(f, 200, true, 45);
  const std::vector<prefs::Triplet> mirrored = read_from_farther(held);
  EXPECT_GT(triplet_accuracy(far, f, mirrored), triplet_accuracy(plain, f, mirrored) + 0.2)
      << "start: " << triplet_accuracy(start, f, mirrored);
  EXPECT_GT(triplet_accuracy(far, f, held), 0.9);
}

TEST(RaplTrain, TimeContrastiveLossByHand) {
  // Frames at 0, 90 and 180 degrees, window 1, temperature 1: frame 0's one positive (frame 1,
  // similarity 0) against frames 1 and 2 (similarity -1) gives log(1 + e^-1), frame 1's
  // neighbours are all its frames (0), frame 2 mirrors frame 0.
  const torch::Tensor e = torch::tensor({1.0, 0.0, 0.0, 1.0, -1.0, 0.0}, torch::kDouble).view({3, 2});
  EXPECT_NEAR(time_contrastive_loss(e, 1, 1.0).item<double>(), 2.0 / 3.0 * std::log1p(std::exp(-1.0)), 1e-12);
  // The scale of the embedding does not matter (cosine), a sharper temperature does.
  EXPECT_NEAR(time_contrastive_loss(3.0 * e, 1, 1.0).item<double>(), 2.0 / 3.0 * std::log1p(std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(time_contrastive_loss(e, 1, 0.5).item<double>(), 2.0 / 3.0 * std::log1p(std::exp(-2.0)), 1e-12);
  // No negatives: nothing to contrast.
  EXPECT_EQ(time_contrastive_loss(e.narrow(0, 0, 2), 1, 1.0).item<double>(), 0.0);
  EXPECT_EQ(time_contrastive_loss(e, 2, 1.0).item<double>(), 0.0);
  EXPECT_THROW(time_contrastive_loss(e, 0, 1.0), std::invalid_argument);
  EXPECT_THROW(time_contrastive_loss(e, 1, 0.0), std::invalid_argument);
}

TEST(RaplTrain, TimeContrastiveTermOrdersFramesByTime) {
  // A time ramp the preference does not depend on, under large distractors: the term picks it
  // up, so the held-out videos' time-contrastive loss falls well below the paper's loss alone
  // (measured 0.31 vs 1.20, start 2.25), held-out triplets are still separated, and weight 0 is
  // the paper's loss bit for bit.
  DatasetFeatures f = synthetic(60, 31);
  for (auto& e : f.episodes)  // a time ramp the preference does not depend on
    e.features.select(1, 5) += torch::linspace(-1.0, 1.0, e.features.size(0), e.features.options());
  const auto ts = triplets(f, 80, false, 32);
  const auto [plain, timed, start] = train_with_term(f, ts, &RaplTrainOptions::time_weight);
  const RaplTrainOptions o;
  const auto held_tc = [&](const RaplModel& m) {
    torch::NoGradGuard no_grad;
    double sum = 0;
    int n = 0;
    for (const auto& e : f.episodes)
      if (f.manifest.find(e.id)->split == "heldout")
        sum += time_contrastive_loss(m.embed(e.features), o.time_window, o.time_temperature).item<double>(), ++n;
    return sum / n;
  };
  EXPECT_LT(held_tc(timed), held_tc(plain) - 0.3) << "start: " << held_tc(start);
  const auto held = triplets(f, 200, true, 33);
  EXPECT_GT(triplet_accuracy(timed, f, held), triplet_accuracy(start, f, held) + 0.05)
      << "plain: " << triplet_accuracy(plain, f, held);
  RaplTrainOptions bad = short_run();
  bad.time_weight = 1;
  bad.time_window = 0;
  EXPECT_THROW(train_rapl(f, ts, bad, nullptr), std::invalid_argument);
}

// Three 2-frame episodes of 2-d features: anchor "a" with frames at 0 and 90 degrees, closer "c"
// at 0 and 45, farther "x" at 180 and 270.
DatasetFeatures three_episodes() {
  DatasetFeatures f;
  f.topology = "synthetic";
  f.dim = 2;
  for (const char* id : {"a", "c", "x"}) {
    data::EpisodeEntry e;
    e.id = id;
    e.gt_return = 0;
    f.manifest.episodes.push_back(e);
  }
  f.episodes.push_back({"a", torch::tensor({{1.0, 0.0}, {0.0, 1.0}})});
  f.episodes.push_back({"c", torch::tensor({{1.0, 0.0}, {1.0, 1.0}})});
  f.episodes.push_back({"x", torch::tensor({{-1.0, 0.0}, {0.0, -1.0}})});
  return f;
}

// Identity head, no standardisation, eps small enough that OT distances are exact assignments.
RaplModel identity_model() {
  RaplModel m;
  m.mean = torch::zeros({2});
  m.inv_std = torch::ones({2});
  m.weight = torch::eye(2);
  m.bias = torch::zeros({2});
  m.ot = {1e-3, 5000, 1e-12};
  return m;
}

TEST(RaplTrain, LossOfAHandComputedTriplet) {
  // One triplet, identity head: loss = softplus(d_c - d_f) is known in closed form.
  const DatasetFeatures f = three_episodes();
  const RaplModel m = identity_model();
  // d(a, c): assignment 0->0, 90->45: (0 + (1 - cos 45deg)) / 2.
  // d(a, x): assignment 0->270, 90->180: (1 + 1) / 2 = 1 (the identity pairing would cost 2).
  const double dc = (1 - std::sqrt(0.5)) / 2, dx = 1.0;
  EXPECT_NEAR(triplet_accuracy(m, f, {{"a", "c", "x", "", "", ""}}), 1.0, 0);
  EXPECT_NEAR(triplet_accuracy(m, f, {{"a", "x", "c", "", "", ""}}), 0.0, 0);
  // The training loss is -log(e^-dc / (e^-dc + e^-dx)) = log(1 + e^(dc - dx)), and the mean
  // over a batch: with the triplet reversed as well, (log(1 + e^(dc - dx)) + log(1 + e^(dx - dc))) / 2.
  const double right = std::log1p(std::exp(dc - dx)), wrong = std::log1p(std::exp(dx - dc));
  EXPECT_NEAR(preference_loss(m, f, {{"a", "c", "x", "", "", ""}}).item<double>(), right, 1e-3);
  EXPECT_NEAR(preference_loss(m, f, {{"a", "x", "c", "", "", ""}}).item<double>(), wrong, 1e-3);
  EXPECT_NEAR(preference_loss(m, f, {{"a", "c", "x", "", "", ""}, {"a", "x", "c", "", "", ""}}).item<double>(),
              (right + wrong) / 2, 1e-3);
  EXPECT_THROW(preference_loss(m, f, {{"a", "c", "nope", "", "", ""}}), std::runtime_error);
}

TEST(RaplTrain, DemoAnchoredLossOfHandComputedTriplet) {
  // Same geometry as above, plus two demos: e1 = the anchor's frames, e2 = two frames at 225
  // degrees. With eps small every distance is an exact assignment:
  //   D(a) = d(e1, a) = 0; D(c) = d(e1, c) = (1 - cos 45) / 2 (d(e2, c) = (1.707 + 2) / 2);
  //   D(x) = d(e2, x) = 1 - cos 45 (d(e1, x) = 1): the minimum over demos picks e2.
  const DatasetFeatures f = three_episodes();
  const std::vector<torch::Tensor> demos = {torch::tensor({{1.0, 0.0}, {0.0, 1.0}}),
                                            torch::tensor({{-1.0, -1.0}, {-1.0, -1.0}})};
  const RaplModel m = identity_model();
  const double c45 = std::sqrt(0.5), da = 0, dc = (1 - c45) / 2, dx = 1 - c45;
  const auto sp = [](double z) { return std::log1p(std::exp(z)); };
  // The default form is Bradley-Terry on the returns R(v) = -n D(v), n = 2 frames per video:
  // softplus(R(worse) - R(better)) = softplus(2 (D(better) - D(worse))).
  const double expected = (sp(2 * (da - dc)) + sp(2 * (da - dx)) + sp(2 * (dc - dx))) / 3;
  EXPECT_NEAR(demo_anchored_loss(m, f, demos, {{"a", "c", "x", "", "", ""}}).item<double>(), expected, 1e-3);
  // The order of the triplet matters: ranking x above c flips the last pair.
  const double flipped = (sp(2 * (da - dx)) + sp(2 * (da - dc)) + sp(2 * (dx - dc))) / 3;
  EXPECT_NEAR(demo_anchored_loss(m, f, demos, {{"a", "x", "c", "", "", ""}}).item<double>(), flipped, 1e-3);
  // The distance form (--demo-distance): softplus(D(better) - D(worse)).
  const double on_distance = (sp(da - dc) + sp(da - dx) + sp(dc - dx)) / 3;
  EXPECT_NEAR(demo_anchored_loss(m, f, demos, {{"a", "c", "x", "", "", ""}}, true).item<double>(), on_distance, 1e-3);
  EXPECT_THROW(demo_anchored_loss(m, f, {}, {{"a", "c", "x", "", "", ""}}), std::invalid_argument);
  // The reward's ranking of a triplet: R(c) = -2 dc > R(x) = -2 dx.
  EXPECT_EQ(return_triplet_accuracy(m, f, demos, {{"a", "c", "x", "", "", ""}}), 1.0);
  EXPECT_EQ(return_triplet_accuracy(m, f, demos, {{"a", "x", "c", "", "", ""}, {"a", "c", "x", "", "", ""}}), 0.5);
  EXPECT_THROW(return_triplet_accuracy(m, f, {}, {{"a", "c", "x", "", "", ""}}), std::invalid_argument);
  EXPECT_THROW(return_triplet_accuracy(m, f, demos, {{"a", "c", "nope", "", "", ""}}), std::runtime_error);
}

TEST(RaplTrain, DemoAnchoredTermOrdersVideosByTheirClosestDemo) {
  // Demos are top-quality episodes. Training with the demo-anchored term must make the distance
  // to the closest demo rank held-out episodes by return better than the PCA start does; with
  // weight 0 the demos change nothing (the paper's loss, bit for bit).
  const DatasetFeatures f = synthetic(80, 11);
  std::vector<torch::Tensor> demos;
  {
    DatasetFeatures top = synthetic(40, 12);
    for (std::size_t i = 0; i < top.episodes.size(); ++i)
      if (top.manifest.episodes[i].gt_return > 0.9) demos.push_back(top.episodes[i].features);
  }
  ASSERT_GE(demos.size(), 2u);
  // The default loss has the term, so it needs the demos.
  EXPECT_THROW(train_rapl(f, triplets(f, 20, false, 4), RaplTrainOptions{}, nullptr), std::invalid_argument);
  RaplTrainOptions o;
  o.demo_weight = 0;  // the paper's loss alone first
  o.embedding_dim = 2;
  o.epochs = 20;
  o.seed = 3;
  o.progress = false;
  const auto ts = triplets(f, 60, false, 4);
  RaplTrainHistory plain_history;
  const RaplModel plain = train_rapl(f, ts, o, &plain_history);
  EXPECT_TRUE(plain_history.val_return_accuracy.empty());
  EXPECT_TRUE(torch::equal(plain.weight, train_rapl(f, ts, o, nullptr, demos).weight));
  o.learning_rate = 0;  // the PCA start, unchanged
  const RaplModel start = train_rapl(f, ts, o, nullptr);
  o.learning_rate = RaplTrainOptions{}.learning_rate;
  o.demo_weight = 1.0;
  RaplTrainHistory h;
  const RaplModel anchored = train_rapl(f, ts, o, &h, demos);
  // With demos, every epoch also records the reward's ranking of the validation triplets.
  ASSERT_EQ(h.val_return_accuracy.size(), static_cast<std::size_t>(o.epochs));
  for (double a : h.val_return_accuracy) EXPECT_TRUE(a >= 0 && a <= 1) << a;
  const auto none = std::vector<prefs::Triplet>{};
  EXPECT_TRUE(std::isnan(return_triplet_accuracy(anchored, f, demos, none)));
  // Training takes the epoch's return accuracy from the scores its validation loss computed;
  // scoring the validation triplets afresh with the epoch's model gives the same.
  {
    RaplTrainOptions one = o;
    one.epochs = 1;
    RaplTrainHistory h1;
    const RaplModel m1 = train_rapl(f, ts, one, &h1, demos);
    ASSERT_EQ(h1.validation.size(), h1.val_triplets);
    const double fresh = return_triplet_accuracy(m1, f, demos, h1.validation);
    EXPECT_DOUBLE_EQ(h1.val_return_accuracy.at(0), fresh);
    EXPECT_NE(fresh, 0.5) << "an accuracy that tells closer and farther apart";
  }
  // Kendall-style pair agreement of -D(x) with the return over held-out episodes.
  const auto agreement = [&](const RaplModel& m) {
    std::vector<std::pair<double, double>> v;  // (return, -D)
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < f.episodes.size(); ++i) {
      if (f.manifest.episodes[i].split != "heldout") continue;
      double best = 1e300;
      for (const auto& d : demos) {
        const auto r = entropic_ot(m.embed(f.episodes[i].features).unsqueeze(0), m.embed(d).unsqueeze(0), m.ot);
        best = std::min(best, r.total_cost.item<double>());
      }
      v.push_back({f.manifest.episodes[i].gt_return, -best});
    }
    int agree = 0, pairs = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      for (std::size_t j = i + 1; j < v.size(); ++j, ++pairs)
        agree += (v[i].first - v[j].first) * (v[i].second - v[j].second) > 0;
    return static_cast<double>(agree) / pairs;
  };
  const double before = agreement(start), after = agreement(anchored);
  EXPECT_GT(after, before + 0.05) << "PCA start: " << before << ", after: " << after;
  // The term is what moved it: on held-out triplets the anchored model's demo-anchored loss is
  // below the paper's loss alone.
  {
    const auto held = triplets(f, 100, true, 5);
    torch::NoGradGuard no_grad;
    const double with_term = demo_anchored_loss(anchored, f, demos, held).item<double>();
    const double without = demo_anchored_loss(plain, f, demos, held).item<double>();
    EXPECT_LT(with_term, without) << "held-out demo-anchored loss, plain training: " << without;
  }
  // Bad input: a weight without demos, demos of another width, a demo without frames, NaN in a demo.
  EXPECT_THROW(train_rapl(f, ts, o, nullptr), std::invalid_argument);
  EXPECT_THROW(train_rapl(f, ts, o, nullptr, {torch::zeros({12, 3})}), std::invalid_argument);
  EXPECT_THROW(train_rapl(f, ts, o, nullptr, {demos[0], torch::zeros({0, f.dim})}), std::invalid_argument);
  torch::Tensor nan_demo = demos[0].clone();
  nan_demo[2][1] = std::nan("");
  EXPECT_THROW(train_rapl(f, ts, o, nullptr, {nan_demo}), std::invalid_argument);
  o.demo_weight = -1;
  EXPECT_THROW(train_rapl(f, ts, o, nullptr, demos), std::invalid_argument);
}

// The term solves only each video's closest demo with autograd (the others in a no-grad pass
// that picks it). Its value and gradient must be those of the minimum over all demos, computed
// here the long way, one OT problem at a time.
TEST(RaplTrain, DemoTermGradientIsTheGradientOfTheMinimumOverDemos) {
  const DatasetFeatures f = synthetic(24, 21);
  const std::vector<torch::Tensor> demos = {f.episodes[0].features, f.episodes[1].features.slice(0, 0, 9),
                                            f.episodes[2].features, f.episodes[3].features.slice(0, 2, 12)};
  const auto ts = triplets(f, 6, false, 22);
  RaplTrainOptions o = short_run();
  o.learning_rate = 0;  // the PCA start
  RaplModel m = train_rapl(f, ts, o, nullptr);
  m.ot.tolerance = 0;  // both computations run the same fixed number of iterations
  m.ot.max_iterations = 300;
  m.weight = (m.weight + 0.1 * torch::sin(torch::arange(m.weight.numel()).view_as(m.weight).to(m.weight.dtype())))
                 .detach()
                 .set_requires_grad(true);
  const torch::Tensor fast = demo_anchored_loss(m, f, demos, ts);
  fast.backward();
  const torch::Tensor fast_grad = m.weight.grad().clone();
  m.weight.mutable_grad().zero_();

  const auto neg_return = [&](const std::string& id) {  // -R(x) = n_x min_e d(e, x)
    const torch::Tensor x = m.embed(f.at(id).features);
    std::vector<torch::Tensor> d;
    for (const auto& e : demos) d.push_back(entropic_ot(x.unsqueeze(0), m.embed(e).unsqueeze(0), m.ot).total_cost.squeeze(0));
    return static_cast<double>(x.size(0)) * torch::stack(d).min();
  };
  std::vector<torch::Tensor> terms;
  for (const auto& t : ts) {
    const torch::Tensor a = neg_return(t.anchor), c = neg_return(t.closer), w = neg_return(t.farther);
    for (const auto& [better, worse] : {std::pair{a, c}, std::pair{a, w}, std::pair{c, w}})
      terms.push_back(torch::nn::functional::softplus(better - worse));
  }
  const torch::Tensor slow = torch::stack(terms).mean();
  slow.backward();
  EXPECT_NEAR(fast.item<double>(), slow.item<double>(), 1e-5 * std::abs(slow.item<double>()));
  EXPECT_GT(fast_grad.abs().max().item<double>(), 1e-4) << "a gradient to compare";
  EXPECT_TRUE(torch::allclose(fast_grad, m.weight.grad(), 1e-4, 1e-7))
      << "max difference " << (fast_grad - m.weight.grad()).abs().max().item<double>();
}

// Every frame twice (x0, x0, x1, x1, ...): a training step with frame stride 2 then sees each
// video and demo once per frame whatever its offsets, and entropic OT between such videos
// equals OT between the once-per-frame videos (the plan splits evenly over the copies), so the
// strided training optimises the full videos' loss: it must train the same model, up to the
// Sinkhorn tolerance. Validation runs on all frames in both.
DatasetFeatures doubled(const DatasetFeatures& f) {
  DatasetFeatures d = f;
  for (auto& e : d.episodes) e.features = e.features.repeat_interleave(2, 0);
  for (auto& e : d.manifest.episodes) e.length *= 2;
  return d;
}

TEST(RaplTrain, FrameStrideOnDoubledFramesTrainsTheFullVideosModel) {
  const DatasetFeatures f = doubled(synthetic(30, 31));
  const std::vector<torch::Tensor> demos = {f.episodes[0].features, f.episodes[1].features};
  const auto ts = triplets(f, 40, false, 32);
  RaplTrainOptions o = short_run();
  o.demo_weight = 1;  // the default loss: the strided demos are used too
  o.learning_rate = 1e-2;
  RaplTrainHistory full_h, strided_h;
  const RaplModel full = train_rapl(f, ts, o, &full_h, demos);
  o.frame_stride = 2;
  const RaplModel strided = train_rapl(f, ts, o, &strided_h, demos);
  RaplTrainOptions start = short_run();
  start.learning_rate = 0;  // the PCA start
  EXPECT_GT((full.weight - train_rapl(f, ts, start, nullptr).weight).abs().max().item<double>(), 1e-3)
      << "the runs must train something for the comparison to mean anything";
  EXPECT_TRUE(torch::allclose(full.weight, strided.weight, 1e-4, 1e-5))
      << "max difference " << (full.weight - strided.weight).abs().max().item<double>();
  EXPECT_TRUE(torch::allclose(full.bias, strided.bias, 1e-4, 1e-5));
  ASSERT_EQ(full_h.val_loss.size(), strided_h.val_loss.size());
  for (std::size_t i = 0; i < full_h.val_loss.size(); ++i) {
    EXPECT_NEAR(full_h.train_loss[i], strided_h.train_loss[i], 1e-5) << "epoch " << i;
    EXPECT_NEAR(full_h.val_loss[i], strided_h.val_loss[i], 1e-5) << "epoch " << i;
  }
  // With the frame term too: a strided step compares its frames' costs with the start costs of
  // the same frames (a target of the full video's size would not even fit the kept frames).
  o.frame_weight = 1;
  o.frame_stride = 1;
  const RaplModel full_framed = train_rapl(f, ts, o, &full_h, demos);
  o.frame_stride = 2;
  const RaplModel strided_framed = train_rapl(f, ts, o, &strided_h, demos);
  EXPECT_FALSE(torch::allclose(full.weight, full_framed.weight, 1e-4, 1e-5)) << "the frame term must change the model";
  EXPECT_TRUE(torch::allclose(full_framed.weight, strided_framed.weight, 1e-4, 1e-5))
      << "max difference " << (full_framed.weight - strided_framed.weight).abs().max().item<double>();
  for (std::size_t i = 0; i < full_h.val_loss.size(); ++i) {
    EXPECT_NEAR(full_h.train_loss[i], strided_h.train_loss[i], 1e-5) << "epoch " << i << ", frame term";
    EXPECT_NEAR(full_h.val_loss[i], strided_h.val_loss[i], 1e-5) << "epoch " << i << ", frame term";
  }
  o.frame_weight = 0;
  // On videos whose frames all differ, the stride changes what a step sees, and with it the model;
  // a stride longer than a video leaves one frame of it per step and still trains.
  const DatasetFeatures g = synthetic(30, 31);
  o.frame_stride = 1;
  const RaplModel every = train_rapl(g, ts, o, nullptr, {g.episodes[0].features});
  o.frame_stride = 2;
  EXPECT_FALSE(torch::allclose(every.weight, train_rapl(g, ts, o, nullptr, {g.episodes[0].features}).weight, 1e-4, 1e-5));
  o.frame_stride = 1000;
  EXPECT_TRUE(torch::isfinite(train_rapl(g, ts, o, nullptr, {g.episodes[0].features}).weight).all().item<bool>());
  // The offsets are seeded: the same seed trains the same model, another seed another one.
  o.frame_stride = 2;
  const RaplModel a = train_rapl(g, ts, o, nullptr, {g.episodes[0].features});
  EXPECT_TRUE(torch::equal(a.weight, train_rapl(g, ts, o, nullptr, {g.episodes[0].features}).weight));
  o.seed += 1;
  EXPECT_FALSE(torch::equal(a.weight, train_rapl(g, ts, o, nullptr, {g.episodes[0].features}).weight));
}

TEST(RaplTrain, PatienceStopsAfterEpochsWithoutABetterValidationLoss) {
  const DatasetFeatures f = synthetic(30, 5);
  const auto ts = triplets(f, 40, false, 6);
  RaplTrainOptions o = short_run();
  o.epochs = 40;
  o.learning_rate = 3e-2;  // fast enough to overfit 32 training triplets within the run
  RaplTrainHistory all_h, early_h;
  const RaplModel all = train_rapl(f, ts, o, &all_h);
  EXPECT_EQ(all_h.epochs_run, 40);
  o.patience = 3;
  const RaplModel early = train_rapl(f, ts, o, &early_h);
  // Where it must stop: the first epoch 3 epochs past the best so far.
  int best = 0, stop = o.epochs - 1;
  for (int e = 1; e < o.epochs; ++e) {
    if (all_h.val_loss[static_cast<std::size_t>(e)] < all_h.val_loss[static_cast<std::size_t>(best)]) best = e;
    if (e - best >= o.patience) {
      stop = e;
      break;
    }
  }
  ASSERT_LT(stop, o.epochs - 1) << "the problem must give patience something to stop";
  EXPECT_EQ(early_h.epochs_run, stop + 1);
  ASSERT_EQ(early_h.val_loss.size(), static_cast<std::size_t>(stop + 1));
  for (int e = 0; e <= stop; ++e) EXPECT_EQ(early_h.val_loss[static_cast<std::size_t>(e)], all_h.val_loss[static_cast<std::size_t>(e)]);
  EXPECT_EQ(early_h.best_epoch, best);
  EXPECT_EQ(early_h.train_loss.size(), early_h.val_loss.size());
  EXPECT_EQ(early_h.val_accuracy.size(), early_h.val_loss.size());
  // The same epochs ran, so its model is the one a run of just those epochs keeps.
  RaplTrainOptions cut = o;
  cut.patience = 0;
  cut.epochs = stop + 1;
  EXPECT_TRUE(torch::equal(early.weight, train_rapl(f, ts, cut, nullptr).weight));
  if (all_h.best_epoch == best) {
    EXPECT_TRUE(torch::equal(early.weight, all.weight));
  }
}

TEST(RaplTrain, DefaultScheduleIsEveryFrameForTheHeadAndStridedForTheLastStage) {
  const RaplTrainOptions head = resolved(RaplTrainOptions{}, false), stage = resolved(RaplTrainOptions{}, true);
  EXPECT_EQ(head.frame_stride, 1);
  EXPECT_EQ(head.patience, 0);
  EXPECT_EQ(stage.frame_stride, kLastStageFrameStride);
  EXPECT_EQ(stage.patience, kLastStagePatience);
  RaplTrainOptions o;
  o.frame_weight = 1;  // the frame term compares a strided step's frames with their own start costs
  EXPECT_EQ(resolved(o, true).frame_stride, kLastStageFrameStride);
  EXPECT_EQ(resolved(o, false).frame_stride, 1);
  o.frame_weight = 0;
  o.time_weight = 1;  // the time-contrastive window counts frames: every frame, also for the variant
  EXPECT_EQ(resolved(o, true).frame_stride, 1);
  o.frame_stride = 2;  // refused with the time-contrastive term, whose window counts frames
  EXPECT_THROW(resolved(o, false), std::invalid_argument);
  o.time_weight = 0;
  o.frame_weight = 1;  // the frame term compares the kept frames with their own start costs
  EXPECT_EQ(resolved(o, true).frame_stride, 2);
  o.frame_weight = 0;  // explicit values are kept
  o.patience = 0;
  EXPECT_EQ(resolved(o, true).frame_stride, 2);
  EXPECT_EQ(resolved(o, true).patience, 0);
  // The head alone with the defaults is the explicit every-frame, every-epoch training.
  const DatasetFeatures f = synthetic(30, 5);
  const auto ts = triplets(f, 40, false, 6);
  RaplTrainOptions every = short_run();
  every.frame_stride = 1;
  every.patience = 0;
  EXPECT_TRUE(torch::equal(train_rapl(f, ts, short_run(), nullptr).weight, train_rapl(f, ts, every, nullptr).weight));
}

TEST(RaplTrain, BadInputIsRefused) {
  const DatasetFeatures f = synthetic(10, 9);
  RaplTrainOptions o;
  o.demo_weight = 0;  // no demos here: each refusal below is for its own reason
  o.progress = false;
  o.embedding_dim = 4;
  EXPECT_THROW(train_rapl(f, {{"ep-1000", "ep-1001", "ep-404", "", "", ""}, {"ep-1000", "ep-1001", "ep-1002", "", "", ""}}, o, nullptr),
               std::runtime_error);
  // Triplets built in memory that name a video twice (the file reader refuses them by line).
  try {
    train_rapl(f, {{"ep-1000", "ep-1001", "ep-1002", "", "", ""}, {"ep-1000", "ep-1001", "ep-1001", "", "", ""}}, o, nullptr);
    FAIL() << "expected a self-referencing triplet to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("triplet 2 (ep-1000, ep-1001, ep-1001) names an episode twice"), std::string::npos)
        << e.what();
  }
  o.embedding_dim = 99;
  EXPECT_THROW(train_rapl(f, triplets(f, 5, false, 1), o, nullptr), std::invalid_argument);
  // Each of these alone is refused: a frame stride below 0 (0 is the default), a stride with the
  // time-contrastive term (its window counts frames), patience below -1 (-1 is the default).
  const auto refused = [&](void (*change)(RaplTrainOptions&)) {
    RaplTrainOptions bad_options = o;
    bad_options.embedding_dim = 4;
    change(bad_options);
    EXPECT_THROW(train_rapl(f, triplets(f, 5, false, 1), bad_options, nullptr), std::invalid_argument);
  };
  refused([](RaplTrainOptions& x) { x.frame_stride = -1; });
  refused([](RaplTrainOptions& x) { x.frame_stride = 2, x.time_weight = 1; });
  refused([](RaplTrainOptions& x) { x.patience = -2; });
  refused([](RaplTrainOptions& x) { x.epochs = 0; });
  refused([](RaplTrainOptions& x) { x.batch = 0; });
  // A validation fraction outside [0, 1) would leave no triplet to train on (or read past the end).
  refused([](RaplTrainOptions& x) { x.validation_fraction = 1; });
  refused([](RaplTrainOptions& x) { x.validation_fraction = 1.5; });
  refused([](RaplTrainOptions& x) { x.validation_fraction = -0.1; });
  refused([](RaplTrainOptions& x) { x.validation_fraction = std::nan(""); });
  // NaN in features is refused up front, naming episode and frame.
  DatasetFeatures bad = synthetic(10, 9);
  bad.episodes[2].features[5][3] = std::nan("");
  o.embedding_dim = 4;
  try {
    train_rapl(bad, triplets(bad, 20, false, 2), o, nullptr);
    FAIL() << "expected NaN features to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("episode ep-1002 frame 5 are not finite"), std::string::npos)
        << e.what();
  }
  // A learning rate that blows the weights up makes the loss non-finite: training stops and
  // names the epoch and step.
  o.learning_rate = 1e30;
  o.anchor_weight = 1e30;
  try {  // 48 training triplets: 5 steps in the first epoch
    const DatasetFeatures g = synthetic(20, 9);
    train_rapl(g, triplets(g, 60, false, 2), o, nullptr);
    FAIL() << "expected divergence to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(std::regex_search(std::string(e.what()),
                                  std::regex("^training diverged: loss is (-?nan|-?inf) at epoch 1, step [2-5] \\(counted from 1\\)")))
        << e.what();
  }
  try {  // 16 training triplets, 2 steps: the second step's update makes the validation loss diverge
    train_rapl(synthetic(10, 9), triplets(f, 20, false, 2), o, nullptr);
    FAIL() << "expected divergence to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(std::regex_search(
        std::string(e.what()),
        std::regex("^training diverged: validation loss is (-?nan|-?inf) at epoch 1 \\(counted from 1\\), after its last step")))
        << e.what();
  }
}

// The split both trainers use: round(fraction * n) held back, at least one and never all.
TEST(RaplTrain, ValidationSplitHoldsBackAtLeastOneAndTrainsOnAtLeastOne) {
  std::vector<prefs::Triplet> ts(10);
  for (int i = 0; i < 10; ++i) ts[static_cast<std::size_t>(i)].anchor = "ep-" + std::to_string(i);
  const auto sizes = [&](std::size_t n, double fraction) {
    const ValidationSplit s = split_validation({ts.begin(), ts.begin() + static_cast<long>(n)}, fraction);
    return std::pair{s.validation.size(), s.train.size()};
  };
  EXPECT_EQ(sizes(10, 0.2), (std::pair<std::size_t, std::size_t>{2, 8}));
  EXPECT_EQ(sizes(10, 0.25), (std::pair<std::size_t, std::size_t>{3, 7}));  // 2.5 rounds up
  EXPECT_EQ(sizes(10, 0), (std::pair<std::size_t, std::size_t>{1, 9}));
  EXPECT_EQ(sizes(10, 0.99), (std::pair<std::size_t, std::size_t>{9, 1}));
  EXPECT_EQ(sizes(2, 0.9), (std::pair<std::size_t, std::size_t>{1, 1}));
  const ValidationSplit s = split_validation(ts, 0.3);  // the first ones are held back, in order
  EXPECT_EQ(s.validation.front().anchor, "ep-0");
  EXPECT_EQ(s.validation.back().anchor, "ep-2");
  EXPECT_EQ(s.train.front().anchor, "ep-3");
  EXPECT_THROW(split_validation({ts.front()}, 0.2), std::invalid_argument);
  try {
    split_validation(ts, 1);
    FAIL() << "expected a fraction of 1 to be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "validation fraction must be in [0, 1), not 1");
  }
}

// The RLHF baseline on the same synthetic problem: its summed per-frame rewards order held-out
// episodes by their quality; bad input is refused as RAPL's is.
TEST(Rlhf, OrdersHeldOutEpisodesAndIsDeterministicPerSeed) {
  const DatasetFeatures f = synthetic(80, 1);
  RlhfTrainOptions o;
  o.epochs = 60;
  o.progress = false;
  o.seed = 4;
  const RlhfModel m = train_rlhf(f, triplets(f, 150, false, 2), o);
  std::vector<std::pair<double, double>> returns;  // (GT return, summed reward) of held-out episodes
  for (const auto& e : f.manifest.episodes)
    if (e.split == "heldout") returns.push_back({e.gt_return, m.reward(f.at(e.id).features).sum().item<double>()});
  int right = 0, pairs = 0;
  for (std::size_t i = 0; i < returns.size(); ++i)
    for (std::size_t j = i + 1; j < returns.size(); ++j, ++pairs)
      right += (returns[i].first - returns[j].first) * (returns[i].second - returns[j].second) > 0;
  EXPECT_GT(static_cast<double>(right) / pairs, 0.9) << right << " of " << pairs;
  const torch::Tensor r = m.reward(f.at("ep-1003").features);
  EXPECT_TRUE((r > 0).all().item<bool>() && (r < 1).all().item<bool>());  // a sigmoid readout
  EXPECT_TRUE(torch::equal(train_rlhf(f, triplets(f, 150, false, 2), o).weight, m.weight));
}

TEST(Rlhf, BadInputIsRefused) {
  const DatasetFeatures f = synthetic(10, 9);
  RlhfTrainOptions o;
  o.progress = false;
  o.epochs = 3;
  // The same checks as RAPL's, naming the triplet (counted from 1).
  const auto refused = [&](const std::vector<prefs::Triplet>& ts, const std::string& message) {
    try {
      train_rlhf(f, ts, o);
      ADD_FAILURE() << "expected '" << message << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  refused({{"ep-1000", "ep-1001", "ep-1002", "", "", ""}, {"ep-1000", "ep-1001", "ep-404", "", "", ""}},
          "triplet 2: episode 'ep-404' is not in the dataset");
  refused({{"ep-1000", "ep-1001", "ep-1002", "", "", ""}, {"ep-1003", "ep-1004", "ep-1003", "", "", ""}},
          "triplet 2 (ep-1003, ep-1004, ep-1003) names an episode twice");
  EXPECT_THROW(train_rlhf(f, triplets(f, 1, false, 1), o), std::runtime_error);
  for (double fraction : {1.0, -0.5, std::nan("")}) {
    RlhfTrainOptions bad_fraction = o;
    bad_fraction.validation_fraction = fraction;
    EXPECT_THROW(train_rlhf(f, triplets(f, 5, false, 1), bad_fraction), std::invalid_argument) << fraction;
  }
  DatasetFeatures bad = synthetic(10, 9);
  bad.episodes[2].features[5][3] = std::nan("");
  EXPECT_THROW(train_rlhf(bad, triplets(bad, 20, false, 2), o), std::runtime_error);
  // An infinite learning rate makes the weights infinite after the first step, so the second
  // step's loss is not finite: training stops and names the epoch and step.
  o.learning_rate = std::numeric_limits<double>::infinity();
  try {
    train_rlhf(f, triplets(f, 20, false, 2), o);
    FAIL() << "expected divergence to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("RLHF training diverged"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at epoch 1, step 2 (counted from 1)"), std::string::npos) << e.what();
  }
}

TEST(RaplRecentre, RemovesAWholeEmbodimentOffsetAndIsANoOpForTheTrainingDemos) {
  // Another embodiment's frames, modelled as every feature offset by one constant vector: the
  // model re-centred on that embodiment's demos rewards its videos exactly as the model rewards
  // the training embodiment's; without re-centring the offset changes the rewards.
  const DatasetFeatures f = synthetic(40, 21);
  std::vector<torch::Tensor> demos;
  for (std::size_t i = 0; i < f.episodes.size() && demos.size() < 3; ++i)
    if (f.manifest.episodes[i].gt_return > 0.6) demos.push_back(f.episodes[i].features);
  ASSERT_EQ(demos.size(), 3u);
  RaplTrainOptions o;
  o.embedding_dim = 4;
  o.epochs = 5;
  o.progress = false;
  const RaplModel m = train_rapl(f, triplets(f, 20, false, 5), o, nullptr, demos);
  ASSERT_TRUE(m.demo_mean.defined());
  EXPECT_TRUE(torch::allclose(m.demo_mean, torch::cat(demos, 0).mean(0), 1e-12, 1e-12));

  // The training demos give the model itself, bit for bit.
  EXPECT_TRUE(torch::equal(recentred_on(m, demos).mean, m.mean));

  const torch::Tensor offset = torch::linspace(-3.0, 5.0, f.dim).to(f.episodes[0].features.dtype());
  std::vector<torch::Tensor> shifted_demos;
  for (const auto& d : demos) shifted_demos.push_back(d + offset);
  const RaplModel r = recentred_on(m, shifted_demos);
  EXPECT_TRUE(torch::allclose(r.mean, m.mean + offset, 1e-5, 1e-5));  // float32 features
  EXPECT_TRUE(torch::equal(recentred_on(r, shifted_demos).mean, r.mean));  // once is enough
  double worst = 0, unadapted = 0;
  for (int i = 0; i < 8; ++i) {
    const torch::Tensor video = f.episodes[static_cast<std::size_t>(i)].features;
    const torch::Tensor want = ot_reward(m, video, demos, nullptr);
    worst = std::max(worst, (ot_reward(r, video + offset, shifted_demos, nullptr) - want).abs().max().item<double>());
    unadapted = std::max(unadapted, (ot_reward(m, video + offset, shifted_demos, nullptr) - want).abs().max().item<double>());
  }
  EXPECT_LT(worst, 1e-4) << "unadapted: " << unadapted;
  EXPECT_GT(unadapted, 1e-2) << "worst: " << worst;

  // A model trained without demos (the paper's loss alone) cannot be re-centred: refused.
  RaplTrainOptions paper = o;
  paper.demo_weight = 0;
  const RaplModel plain = train_rapl(f, triplets(f, 20, false, 5), paper, nullptr);
  EXPECT_FALSE(plain.demo_mean.defined());
  EXPECT_THROW(recentred_on(plain, shifted_demos), std::invalid_argument);
  EXPECT_THROW(recentred_on(m, {}), std::invalid_argument);
}

TEST(RaplModelFile, DemoMeanRoundTripsAndABadOneIsRefused) {
  TempDir tmp;
  const DatasetFeatures f = synthetic(20, 3);
  RaplModel m = pretrained_ot_model(f, {0.2, 50, 1e-6});
  save_model(m, tmp / "none.pt");
  EXPECT_FALSE(load_model(tmp / "none.pt").demo_mean.defined());
  m.demo_mean = torch::linspace(0.0, 1.0, f.dim).to(m.mean.dtype());
  save_model(m, tmp / "m.pt");
  EXPECT_TRUE(torch::equal(load_model(tmp / "m.pt").demo_mean, m.demo_mean));
  m.demo_mean = torch::zeros({f.dim + 1}, m.mean.dtype());
  save_model(m, tmp / "bad.pt");
  try {
    load_model(tmp / "bad.pt");
    ADD_FAILURE() << "a demo_mean of the wrong size was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("demo_mean"), std::string::npos) << e.what();
  }
}

TEST(RaplModelFile, RoundTripAndBackboneCheck) {
  TempDir tmp;
  const DatasetFeatures f = synthetic(20, 3);
  RaplModel m = pretrained_ot_model(f, {0.2, 50, 1e-6});
  m.backbone_file = "bb.pt";
  save_model(m, tmp / "m.pt");
  const RaplModel back = load_model(tmp / "m.pt");
  EXPECT_EQ(back.method, "pretrained-ot");
  EXPECT_EQ(back.backbone_digest, 42u);
  EXPECT_DOUBLE_EQ(back.ot.epsilon, 0.2);
  EXPECT_TRUE(torch::equal(back.weight, m.weight));
  check_backbone(back, f);
  DatasetFeatures other = f;
  other.digest = 43;
  EXPECT_THROW(check_backbone(back, other), std::runtime_error);
  EXPECT_THROW(load_model(tmp / "none.pt"), std::runtime_error);
}

TEST(RaplModelFile, VideosOfAnotherFrameSizeAreRefused) {
  // Pooled features have the same size at any resolution, so the model records the frame size
  // of its training videos and refuses features of others.
  TempDir tmp;
  const DatasetFeatures f = synthetic(20, 3);
  save_model(pretrained_ot_model(f, {0.2, 50, 1e-6}), tmp / "m.pt");
  const RaplModel back = load_model(tmp / "m.pt");
  EXPECT_EQ(back.frame_width, 112);
  EXPECT_EQ(back.frame_height, 112);
  check_backbone(back, f);
  DatasetFeatures small = f;
  small.manifest.width = small.manifest.height = 96;
  try {
    check_backbone(back, small);
    FAIL() << "expected 96x96 videos to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trained on 112x112 frames but these videos are 96x96"), std::string::npos)
        << e.what();
  }
  // A file written before the frame size was recorded loads with none and is not checked for it.
  RaplModel old = back;
  old.frame_width = old.frame_height = 0;
  save_model(old, tmp / "old.pt");
  EXPECT_EQ(load_model(tmp / "old.pt").frame_width, 0);
  check_backbone(load_model(tmp / "old.pt"), small);
  // Two datasets of one model: the message names the odd one and both sizes.
  check_frame_size(f.manifest, "data", f.manifest, "data");
  try {
    check_frame_size(small.manifest, "demos-96", f.manifest, "data-112");
    FAIL() << "expected the frame sizes to differ";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("demos-96: its videos are 96x96 but data-112's are 112x112"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rapl::learn
