// Backbones, the feature cache and self-supervised pre-training.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <opencv2/imgproc.hpp>

#include "tests/support/temp_dir.h"
#include "trainer/data/dataset.h"
#include "trainer/learn/backbone.h"
#include "trainer/learn/features.h"
#include "trainer/learn/pretrain.h"
#include "trainer/learn/rapl_model.h"

namespace rapl::learn {
namespace {
namespace fs = std::filesystem;
using testing_support::TempDir;

// A small dataset of moving coloured squares, 8 frames each (6 to 8 with `varied_lengths`).
fs::path tiny_dataset(const TempDir& tmp, const std::string& name = "ds", int episodes = 3,
                      bool varied_lengths = false) {
  data::Manifest h;
  h.world = "2d";
  h.task = "avoid";
  h.embodiment = "short-stick";
  h.kind = "mixed";
  h.generator = "test";
  h.state_names = {"x"};
  data::DatasetWriter w(tmp / name, h, false);
  for (int e = 0; e < episodes; ++e) {
    std::vector<cv::Mat> frames;
    std::vector<std::vector<double>> states;
    std::vector<double> rewards;
    const int length = varied_lengths ? 8 - e % 3 : 8;
    double gt_return = 0;
    for (int t = 0; t < length; ++t) {
      cv::Mat f(112, 112, CV_8UC3, cv::Scalar(240, 240, 240));
      cv::rectangle(f, cv::Rect(10 + 8 * t, 20 + 10 * e, 20, 20), cv::Scalar(40, 40, 200 - 50 * e), cv::FILLED);
      frames.push_back(f);
      states.push_back({static_cast<double>(t)});
      rewards.push_back(e - t);
      gt_return += e - t;
    }
    data::EpisodeEntry entry;
    entry.id = "ep-000" + std::to_string(e);
    entry.gt_return = gt_return;
    w.add_episode(entry, frames, states, rewards);
  }
  w.commit();
  return tmp / name;
}

// Options for a few steps of pre-training on `data`, one thread, no progress line.
PretrainOptions short_run(const fs::path& data, int steps, int batch) {
  PretrainOptions o;
  o.datasets = {data};
  o.steps = steps;
  o.batch = batch;
  o.threads = 1;
  o.progress = false;
  return o;
}

TEST(Backbone, TopologiesAndFeatureSizes) {
  torch::NoGradGuard no_grad;
  auto small = make_backbone("small-resnet", 1);
  small->eval();
  EXPECT_EQ(small->feature_dim(), 128);
  EXPECT_EQ(small->forward(torch::rand({2, 3, 112, 112})).sizes(), (std::vector<long>{2, 128}));
  auto r18 = make_backbone("resnet18", 1);
  r18->eval();
  EXPECT_EQ(r18->feature_dim(), 512);
  EXPECT_EQ(r18->forward(torch::rand({1, 3, 112, 112})).sizes(), (std::vector<long>{1, 512}));
  auto grid = make_backbone("small-resnet-grid2", 1);
  grid->eval();
  EXPECT_EQ(grid->feature_dim(), 512);
  EXPECT_EQ(grid->readout_grid(), 2);
  EXPECT_EQ(small->readout_grid(), 1);
  EXPECT_EQ(grid->forward(torch::rand({2, 3, 112, 112})).sizes(), (std::vector<long>{2, 512}));
  EXPECT_THROW(make_backbone("vit", 0), std::invalid_argument);
}

TEST(Backbone, GridReadoutIsCellMajorAveragePoolsOfTheSameNetwork) {
  torch::NoGradGuard no_grad;
  auto small = make_backbone("small-resnet", 5);
  auto grid = with_topology(*small, "small-resnet-grid2");  // the same tensors: small-resnet weights load
  EXPECT_EQ(grid->topology(), "small-resnet-grid2");
  EXPECT_EQ(named_tensors(*grid).size(), named_tensors(*small).size());
  EXPECT_NE(weights_digest(*grid), weights_digest(*small));  // the readout is part of the cache key
  small->eval();
  const torch::Tensor x = torch::rand({3, 3, 112, 112});
  const torch::Tensor pooled = small->forward(x), cells = grid->forward(x);
  // Each feature is one cell's average of the last stage's output, at (row, column, channel).
  torch::nn::Module* layer4 = nullptr;
  for (const auto& c : small->named_children())
    if (c.key() == "layer4") layer4 = c.value().get();
  ASSERT_NE(layer4, nullptr);
  const torch::Tensor last = dynamic_cast<torch::nn::SequentialImpl&>(*layer4).forward(small->forward_to_last_stage(x));
  ASSERT_EQ(last.sizes(), (std::vector<long>{3, 128, 4, 4}));
  const torch::Tensor by_cell = cells.view({3, 2, 2, 128});
  for (long r = 0; r < 2; ++r)
    for (long c = 0; c < 2; ++c) {
      const torch::Tensor want = last.slice(2, 2 * r, 2 * r + 2).slice(3, 2 * c, 2 * c + 2).mean({2, 3});
      EXPECT_TRUE(torch::allclose(by_cell.select(1, r).select(1, c), want, 1e-5, 1e-6)) << "cell " << r << "," << c;
    }
  // At 112 x 112 the mean of the four cells is the global pool.
  EXPECT_TRUE(torch::allclose(cells.view({3, 4, 128}).mean(1), pooled, 1e-5, 1e-6));
  // And back: the original file, digest and all.
  auto back = with_topology(*grid, "small-resnet");
  EXPECT_EQ(weights_digest(*back), weights_digest(*small));
  EXPECT_THROW(with_topology(*small, "resnet18"), std::runtime_error);
  EXPECT_THROW(with_topology(*small, "vit"), std::invalid_argument);
}

TEST(Backbone, ResNet18UsesTorchvisionNamesAndShapes) {
  auto r18 = make_backbone("resnet18", 1);
  const auto t = named_tensors(*r18);
  // 11.18 M parameters in torchvision's resnet18 without the classifier.
  long params = 0;
  for (auto& p : r18->parameters()) params += p.numel();
  EXPECT_EQ(params, 11176512);
  EXPECT_EQ(t.at("conv1.weight").sizes(), (std::vector<long>{64, 3, 7, 7}));
  EXPECT_EQ(t.at("layer2.0.downsample.0.weight").sizes(), (std::vector<long>{128, 64, 1, 1}));
  EXPECT_EQ(t.at("layer4.1.bn2.running_var").sizes(), (std::vector<long>{512}));
  EXPECT_TRUE(t.count("layer3.1.conv2.weight"));
  EXPECT_FALSE(t.count("layer1.0.downsample.0.weight")) << "first stage keeps its width";
}

TEST(Backbone, SetNamedTensorsChecksNamesAndShapes) {
  auto b = make_backbone("small-resnet", 1);
  auto t = named_tensors(*b);
  auto wrong = t;
  wrong["conv1.weight"] = torch::zeros({3, 3});
  EXPECT_THROW(set_named_tensors(*b, wrong), std::runtime_error);
  auto extra = t;
  extra["fc.weight"] = torch::zeros({1});
  EXPECT_THROW(set_named_tensors(*b, extra), std::runtime_error);
  auto missing = t;
  missing.erase("bn1.weight");
  EXPECT_THROW(set_named_tensors(*b, missing), std::runtime_error);
}

TEST(Backbone, SaveLoadRoundTripKeepsFeaturesAndDigest) {
  TempDir tmp;
  auto b = make_backbone("small-resnet", 7);
  b->eval();
  save_backbone(*b, tmp / "b.pt");
  auto c = load_backbone(tmp / "b.pt");
  EXPECT_EQ(c->topology(), "small-resnet");
  EXPECT_EQ(weights_digest(*b), weights_digest(*c));
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({2, 3, 112, 112});
  EXPECT_TRUE(torch::equal(b->forward(x), c->forward(x)));
  EXPECT_NE(weights_digest(*b), weights_digest(*make_backbone("small-resnet", 8)));
  std::ofstream(tmp / "junk.pt") << "not a model";
  EXPECT_THROW(load_backbone(tmp / "junk.pt"), std::runtime_error);
  EXPECT_THROW(load_backbone(tmp / "none.pt"), std::runtime_error);
}

TEST(Backbone, FramesToTensorIsRgbInUnitRange) {
  cv::Mat f(4, 5, CV_8UC3, cv::Scalar(255, 0, 51));  // BGR: blue 255, red 51
  const torch::Tensor t = frames_to_tensor({f, f});
  EXPECT_EQ(t.sizes(), (std::vector<long>{2, 3, 4, 5}));
  EXPECT_FLOAT_EQ(t[0][0][0][0].item<float>(), 0.2f);  // R
  EXPECT_FLOAT_EQ(t[0][1][0][0].item<float>(), 0.0f);  // G
  EXPECT_FLOAT_EQ(t[0][2][0][0].item<float>(), 1.0f);  // B
  EXPECT_THROW(frames_to_tensor({f, cv::Mat(4, 4, CV_8UC3)}), std::invalid_argument);
}

TEST(Features, CachedOnDiskAndRecomputedWhenFramesChange) {
  TempDir tmp;
  const fs::path ds = tiny_dataset(tmp);
  auto b = make_backbone("small-resnet", 3);
  const DatasetFeatures first = dataset_features(ds, *b, false);
  EXPECT_EQ(first.computed_frames, 24u);
  ASSERT_EQ(first.episodes.size(), 3u);
  EXPECT_EQ(first.at("ep-0001").features.sizes(), (std::vector<long>{8, 128}));
  const DatasetFeatures second = dataset_features(ds, *b, false);
  EXPECT_EQ(second.computed_frames, 0u) << "served from the cache";
  for (int e = 0; e < 3; ++e)
    EXPECT_TRUE(torch::equal(first.episodes[e].features, second.episodes[e].features));
  // A different backbone has its own cache file.
  auto other = make_backbone("small-resnet", 4);
  EXPECT_EQ(dataset_features(ds, *other, false).computed_frames, 24u);
  // Replace one episode's video: only it is recomputed.
  const fs::path replacement = tiny_dataset(tmp, "other", 3);
  fs::copy_file(replacement / "episodes/ep-0002.avi", ds / "episodes/ep-0000.avi",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(dataset_features(ds, *b, false).computed_frames, 8u);
  // A damaged cache file is ignored and rewritten.
  for (const auto& f : fs::directory_iterator(ds / "features")) std::ofstream(f.path()) << "x";
  EXPECT_EQ(dataset_features(ds, *b, false).computed_frames, 24u);
}

TEST(Pretrain, DeterministicPerSeedAndLearns) {
  TempDir tmp;
  const fs::path ds = tiny_dataset(tmp);
  PretrainOptions o;
  o.datasets = {ds};
  o.steps = 60;
  o.batch = 8;
  o.learning_rate = 3e-3;
  o.threads = 1;
  o.seed = 5;
  o.progress = false;
  o.out = tmp / "a.pt";
  const PretrainResult a = pretrain(o);
  o.out = tmp / "b.pt";
  const PretrainResult b = pretrain(o);
  EXPECT_EQ(a.frames, 24u);
  ASSERT_EQ(a.loss.size(), 60u);
  EXPECT_EQ(a.loss, b.loss);
  EXPECT_EQ(weights_digest(*load_backbone(tmp / "a.pt")), weights_digest(*load_backbone(tmp / "b.pt")));
  double head = 0, tail = 0;
  for (int i = 0; i < 10; ++i) head += a.loss[i] / 10, tail += a.loss[50 + i] / 10;
  EXPECT_LT(tail, head - 0.1) << "the contrastive loss goes down";
  EXPECT_THROW(pretrain(o), std::runtime_error) << "refuses to overwrite";
}

// The colour terms come after the original augmentation's draws: on a mid-grey batch (never
// clamped) an image with them is the image without them, times one gain per channel, or its grey.
TEST(Pretrain, ColourAugmentationFollowsTheOriginalDraws) {
  const torch::Tensor images = torch::full({40, 3, 16, 16}, 0.35);
  const auto run = [&](const Augmentation& a) {
    auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
    return augment(images, a, gen);
  };
  const torch::Tensor plain = run({4, 0, 0});
  EXPECT_TRUE(torch::equal(plain, run({4, 0, 0}))) << "deterministic per seed";
  ASSERT_GT(plain.min().item<double>(), 0.0);
  ASSERT_LT(plain.max().item<double>(), 1.0 / 1.5) << "the test needs values no gain clamps";

  const torch::Tensor tinted = run({4, 0.5, 0});
  const torch::Tensor ratio = tinted / plain;  // one gain per image and channel
  const torch::Tensor gain = ratio.amax({2, 3});
  EXPECT_LT((ratio.amin({2, 3}) - gain).abs().max().item<double>(), 1e-5) << "one gain over an image's channel";
  EXPECT_GE(gain.min().item<double>(), 0.5 - 1e-6);
  EXPECT_LE(gain.max().item<double>(), 1.5 + 1e-6);
  EXPECT_GT((gain.select(1, 0) - gain.select(1, 2)).abs().max().item<double>(), 0.2) << "channels differ";

  const torch::Tensor grey = run({4, 0, 1});
  const torch::Tensor luma =
      0.299 * plain.select(1, 0) + 0.587 * plain.select(1, 1) + 0.114 * plain.select(1, 2);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT((grey.select(1, c) - luma).abs().max().item<double>(), 1e-5) << "channel " << c << " is the luma";

  const torch::Tensor some = run({4, 0, 0.5});
  int greyed = 0;
  for (long i = 0; i < some.size(0); ++i) {
    const bool is_grey = torch::equal(some[i][0], some[i][1]) && torch::equal(some[i][1], some[i][2]);
    EXPECT_TRUE(is_grey || torch::equal(some[i], plain[i])) << "image " << i << " is grey or unchanged";
    greyed += is_grey;
  }
  EXPECT_GT(greyed, 8);
  EXPECT_LT(greyed, 32);
}

TEST(Pretrain, RefusesColourAugmentationOutOfRange) {
  TempDir tmp;
  PretrainOptions o;
  o.datasets = {tiny_dataset(tmp)};
  o.steps = 1;
  o.batch = 4;
  o.threads = 1;
  o.progress = false;
  o.out = tmp / "x.pt";
  o.augmentation.colour_gain = 1.0;
  EXPECT_THROW(pretrain(o), std::invalid_argument) << "a gain of 0 would blank a channel";
  o.augmentation.colour_gain = std::nan("");
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.augmentation.colour_gain = 0.3;
  o.augmentation.grayscale = 1.5;
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.augmentation.grayscale = 0.2;
  EXPECT_NO_THROW(pretrain(o));
  EXPECT_TRUE(fs::exists(o.out));
}

TEST(Pretrain, OneAnchorPerVideoKeepsTheOriginalDraws) {
  const std::vector<long> lengths = {50, 45, 9};
  Rng a(11), b(11);
  const std::vector<PairIndex> pairs = sample_pairs(lengths, 64, 3, 1, a);
  ASSERT_EQ(pairs.size(), 64u);
  for (const PairIndex& p : pairs) {  // the loop of the original recipe
    const std::size_t v = b.below(lengths.size());
    const long t = static_cast<long>(b.below(static_cast<std::uint64_t>(lengths[v])));
    long u = t;
    while (u == t) u = std::clamp(t + static_cast<long>(b.below(7)) - 3, 0L, lengths[v] - 1);
    EXPECT_EQ(p.video, v);
    EXPECT_EQ(p.anchor, t);
    EXPECT_EQ(p.positive, u);
  }
}

TEST(Pretrain, SameVideoAnchorsAreHardNegativesFarApart) {
  const std::vector<long> lengths = {50, 45, 40};
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<PairIndex> pairs = sample_pairs(lengths, 30, 3, 4, rng);
    ASSERT_EQ(pairs.size(), 30u) << "the last group is cut to the batch";
    for (std::size_t g = 0; g < pairs.size(); g += 4) {
      for (std::size_t i = g; i < std::min<std::size_t>(g + 4, pairs.size()); ++i) {
        EXPECT_EQ(pairs[i].video, pairs[g].video) << "a group shares its video";
        EXPECT_NE(pairs[i].positive, pairs[i].anchor);
        EXPECT_LE(std::abs(pairs[i].positive - pairs[i].anchor), 3);
        for (std::size_t j = g; j < i; ++j)
          EXPECT_GE(std::abs(pairs[i].anchor - pairs[j].anchor), 7) << "anchors 2*max_offset+1 apart";
      }
    }
  }
  EXPECT_THROW(sample_pairs(lengths, 8, 3, 0, rng), std::invalid_argument);
}

TEST(Pretrain, GroupedAnchorsGroupOnlyTheFirstOfTheBatch) {
  const std::vector<long> lengths(500, 60);
  Rng a(5), b(5);
  EXPECT_EQ(sample_pairs(lengths, 30, 3, 4, a, {}, 0).front().anchor,
            sample_pairs(lengths, 30, 3, 4, b, {}, 30).front().anchor);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<PairIndex> x = sample_pairs(lengths, 30, 3, 4, a, {}, 0);
    const std::vector<PairIndex> y = sample_pairs(lengths, 30, 3, 4, b, {}, 30);
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].video, y[i].video) << "grouping the whole batch is the default";
      EXPECT_EQ(x[i].anchor, y[i].anchor);
    }
  }
  Rng rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<PairIndex> pairs = sample_pairs(lengths, 30, 3, 4, rng, {}, 10);
    ASSERT_EQ(pairs.size(), 30u);
    // Groups of 4, 4 and (cut to 10) 2 anchors, then 20 from one draw each.
    for (std::size_t i : {1, 2, 3}) EXPECT_EQ(pairs[i].video, pairs[0].video);
    for (std::size_t i : {5, 6, 7}) EXPECT_EQ(pairs[i].video, pairs[4].video);
    EXPECT_EQ(pairs[9].video, pairs[8].video);
    std::set<std::size_t> singles;
    for (std::size_t i = 10; i < pairs.size(); ++i) singles.insert(pairs[i].video);
    // Grouped in fours, the 20 would show at most 5 videos.
    EXPECT_GE(singles.size(), 15u) << "500 videos: the singles' draws rarely repeat";
  }
  EXPECT_THROW(sample_pairs(lengths, 8, 3, 4, rng, {}, -1), std::invalid_argument);
}

TEST(Pretrain, DatasetWeightsSetEachDatasetsShare) {
  // Dataset 1 has 2 videos, dataset 2 has 4: with weights 1 and 3 each of the first gets 1/2 and
  // each of the second 3/4 (unnormalised), so the datasets get 1/4 and 3/4 of the pairs.
  const std::vector<double> w = video_weights_for({1.0, 3.0}, {2, 4});
  EXPECT_EQ(w, (std::vector<double>{0.5, 0.5, 0.75, 0.75, 0.75, 0.75}));
  const std::vector<long> lengths(6, 40);
  Rng rng(4);
  std::vector<int> count(6, 0);
  for (int step = 0; step < 100; ++step)
    for (const PairIndex& p : sample_pairs(lengths, 64, 3, 1, rng, w)) ++count[p.video];
  const double first = (count[0] + count[1]) / 6400.0;
  EXPECT_NEAR(first, 0.25, 0.02);
  for (int v = 2; v < 6; ++v) EXPECT_NEAR(count[v] / 6400.0, 0.1875, 0.02) << "video " << v;
  // A weight of 0 leaves a dataset out, even an empty one.
  rng = Rng(5);
  for (const PairIndex& p : sample_pairs(lengths, 64, 3, 1, rng, video_weights_for({0.0, 0.0, 2.0}, {2, 0, 4})))
    EXPECT_GE(p.video, 2u);
  // Bad weights.
  EXPECT_THROW(video_weights_for({1.0}, {2, 4}), std::invalid_argument);
  EXPECT_THROW(video_weights_for({1.0, -1.0}, {2, 4}), std::invalid_argument);
  EXPECT_THROW(video_weights_for({0.0, 0.0}, {2, 4}), std::invalid_argument);
  EXPECT_THROW(video_weights_for({1.0, 1.0}, {2, 0}), std::invalid_argument);
  EXPECT_THROW(video_weights_for({1.0, std::nan("")}, {2, 4}), std::invalid_argument);
  EXPECT_THROW(sample_pairs(lengths, 8, 3, 1, rng, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(sample_pairs(lengths, 8, 3, 1, rng, std::vector<double>(6, 0.0)), std::invalid_argument);
}

TEST(Pretrain, DatasetWeightsNeedOnePerDatasetAndWriteNothingOtherwise) {
  TempDir tmp;
  PretrainOptions o = short_run(tiny_dataset(tmp), 2, 4);
  o.dataset_weights = {1.0, 2.0};
  o.out = tmp / "w.pt";
  try {
    pretrain(o);
    ADD_FAILURE() << "two weights for one dataset were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "pretrain: 2 dataset weights for 1 datasets (give one --data-weight per --data)");
  }
  EXPECT_FALSE(fs::exists(o.out));
  o.dataset_weights = {2.0};  // one dataset, any positive weight: every video as before
  EXPECT_NO_THROW(pretrain(o));
  EXPECT_TRUE(fs::exists(o.out));
}

TEST(Pretrain, TemporalOrderTermHandComputed) {
  // One video, anchors at t = 0, 10, 30, and an anchor of another video that is never compared.
  const std::vector<PairIndex> pairs = {{0, 0, 1}, {0, 10, 11}, {0, 30, 29}, {1, 5, 6}};
  const torch::Tensor f = torch::tensor({1.0, 0.0, 2.0, 1.0, 0.0, 3.0, 1.0, 1.0}, torch::kDouble).reshape({4, 2});
  const double tau = 0.5;
  // Standardised per column over the 4 rows (population std), then unit rows.
  const torch::Tensor mean = f.mean(0, true), sd = f.std(0, false, true) + 1e-6;
  const torch::Tensor z = torch::nn::functional::normalize((f - mean) / sd,
                                                           torch::nn::functional::NormalizeFuncOptions().dim(1));
  const auto cos = [&](int a, int b) { return (z[a] * z[b]).sum().item<double>(); };
  const auto sp = [](double x) { return std::log1p(std::exp(x)); };
  // (i, nearer, farther): 0: (1, 2); 1: (0, 2) [|0-10| = 10 < 20]; 2: (1, 0) [20 < 30].
  const double expected =
      (sp((cos(0, 2) - cos(0, 1)) / tau) + sp((cos(1, 2) - cos(1, 0)) / tau) + sp((cos(2, 0) - cos(2, 1)) / tau)) / 3;
  EXPECT_NEAR(temporal_order_loss(f, pairs, tau).item<double>(), expected, 1e-9);
  // Rows ordered along the video's time make the term small; reversed, large.
  const auto rows = [](std::vector<double> v) { return torch::tensor(v, torch::kDouble).reshape({4, 2}); };
  const torch::Tensor along = rows({0.0, 1.0, 1.0, 0.8, 3.0, -0.5, -2.0, 0.0});
  const torch::Tensor against = rows({3.0, -0.5, 1.0, 0.8, 0.0, 1.0, -2.0, 0.0});
  EXPECT_LT(temporal_order_loss(along, pairs, tau).item<double>(),
            temporal_order_loss(against, pairs, tau).item<double>());
  // Ties in time distance and groups of two give nothing to compare.
  EXPECT_FALSE(temporal_order_loss(f, {{0, 5, 6}, {0, 5, 4}, {0, 5, 6}, {1, 5, 6}}, tau).defined());
  EXPECT_FALSE(temporal_order_loss(f.narrow(0, 0, 2), {{0, 0, 1}, {0, 10, 11}}, tau).defined());
  EXPECT_THROW(temporal_order_loss(f, {{0, 0, 1}}, tau), std::invalid_argument);
  EXPECT_THROW(temporal_order_loss(f, pairs, 0.0), std::invalid_argument);
}

TEST(Pretrain, TemporalOrderTermIsOffByDefaultAndNeedsGroups) {
  TempDir tmp;
  PretrainOptions o = short_run(tiny_dataset(tmp), 4, 6);
  o.same_video = 3;
  o.max_offset = 1;  // anchors 3 frames apart fit three to a video of 8
  o.out = tmp / "off.pt";
  const PretrainResult off = pretrain(o);
  EXPECT_TRUE(off.order_loss.empty()) << "no term, nothing recorded";
  o.order_weight = 0.0;  // explicit 0 is the same run
  o.out = tmp / "zero.pt";
  EXPECT_EQ(pretrain(o).loss, off.loss);
  o.order_weight = 1.0;
  o.out = tmp / "on.pt";
  const PretrainResult on = pretrain(o);
  ASSERT_EQ(on.loss.size(), off.loss.size());
  EXPECT_GT(on.loss[0], off.loss[0]) << "the first step's loss adds the (positive) order term";
  // On the projection: the same first batch and InfoNCE, the order term read from other rows.
  o.order_on_projection = true;
  o.out = tmp / "projected.pt";
  const PretrainResult projected = pretrain(o);
  EXPECT_GT(projected.loss[0], off.loss[0]);
  EXPECT_NE(projected.loss[0], on.loss[0]);
  o.order_weight = 0.0;  // moving a term that is off is refused
  o.out = tmp / "nothing.pt";
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(o.out));
  o.order_on_projection = false;
  o.order_weight = 1.0;
  o.same_video = 2;
  o.out = tmp / "bad.pt";
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.same_video = 3;
  o.order_weight = -1;
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_weight = 1.0;
  o.grouped_anchors = 7;  // more than the batch
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_weight = 0.0;
  o.same_video = 1;
  o.grouped_anchors = 3;  // grouping without groups
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(Pretrain, OrderFramesGiveTheOrderTermFramesOfItsOwn) {
  // --order-frames: the term needs no --same-video groups; its frames are drawn apart from the pairs.
  TempDir tmp;
  PretrainOptions o = short_run(tiny_dataset(tmp), 3, 4);
  o.max_offset = 1;
  o.order_weight = 1.0;
  o.order_frames = 6;
  o.order_group = 3;  // two videos of three frames, 3 apart in a video of 8
  o.out = tmp / "own.pt";
  const PretrainResult own = pretrain(o);
  o.out = tmp / "again.pt";
  EXPECT_EQ(pretrain(o).loss, own.loss) << "deterministic per seed";
  // The same first forward with the term weighed ~0: the first losses differ by the (positive) term.
  o.order_weight = 1e-12;
  o.out = tmp / "light.pt";
  const PretrainResult light = pretrain(o);
  EXPECT_GT(own.loss[0], light.loss[0] + 1e-3);
  // The term's recorded value is that difference (weight 1 against ~0), and is kept every step.
  ASSERT_EQ(own.order_loss.size(), own.loss.size());
  EXPECT_NEAR(own.loss[0] - light.loss[0], own.order_loss[0], 1e-5);
  EXPECT_NEAR(light.order_loss[0], own.order_loss[0], 1e-9) << "the same first forward";
  // On the projection the first forward is the same too; the term reads other rows.
  o.order_weight = 1.0;
  o.order_on_projection = true;
  o.out = tmp / "projected.pt";
  const PretrainResult projected = pretrain(o);
  EXPECT_GT(projected.loss[0], light.loss[0] + 1e-3);
  EXPECT_NE(projected.loss[0], own.loss[0]);
  o.order_on_projection = false;
  // Refused, nothing written: no weight, groups under 3 or not dividing the set, a negative count.
  o.out = tmp / "nothing.pt";
  o.order_weight = 0.0;
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_weight = 1.0;
  o.order_group = 2;
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_group = 4;  // 6 frames do not split into groups of 4
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_group = 3;
  o.order_frames = -1;
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  o.order_frames = 0;  // and without them the term still needs --same-video groups
  EXPECT_THROW(pretrain(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(Pretrain, OrderFramesAreDrawnApartFromThePairs) {
  const std::vector<long> lengths = {40, 30, 50, 45, 60};
  PretrainOptions o;
  o.batch = 12;
  o.max_offset = 2;
  const auto draws = [&](const PretrainOptions& options) {
    Rng rng(5), order_rng = rng.fork(1);
    return draw_step(lengths, options, rng, order_rng);
  };
  const StepDraws none = draws(o);
  EXPECT_TRUE(none.ordered.empty());
  o.order_frames = 8;
  o.order_group = 4;
  const StepDraws with = draws(o);
  ASSERT_EQ(with.pairs.size(), none.pairs.size());
  for (std::size_t i = 0; i < with.pairs.size(); ++i) {
    EXPECT_EQ(with.pairs[i].video, none.pairs[i].video);
    EXPECT_EQ(with.pairs[i].anchor, none.pairs[i].anchor);
    EXPECT_EQ(with.pairs[i].positive, none.pairs[i].positive);
  }
  // The order frames: two groups of four anchors, each of one video, 2 * max_offset + 1 apart,
  // drawn from the fork alone.
  ASSERT_EQ(with.ordered.size(), 8u);
  Rng fork = Rng(5).fork(1);
  const std::vector<PairIndex> expected = sample_pairs(lengths, 8, 2, 4, fork);
  for (std::size_t g = 0; g < 2; ++g)
    for (std::size_t k = 0; k < 4; ++k) {
      const PairIndex& p = with.ordered[4 * g + k];
      EXPECT_EQ(p.video, with.ordered[4 * g].video);
      EXPECT_EQ(p.video, expected[4 * g + k].video);
      EXPECT_EQ(p.anchor, expected[4 * g + k].anchor);
      for (std::size_t j = 0; j < k; ++j) EXPECT_GE(std::abs(p.anchor - with.ordered[4 * g + j].anchor), 5);
    }
}

TEST(Pretrain, MaskSameVideoLeavesAnAnchorsOwnVideoOutOfItsNegatives) {
  // One video: with the mask every negative is of the anchor's own video, so InfoNCE has only the
  // positive left and its loss is 0; without it the loss is positive. Also what shows that InfoNCE
  // does not read the --order-frames rows.
  TempDir tmp;
  PretrainOptions o = short_run(tiny_dataset(tmp, "one", 1), 3, 4);
  o.max_offset = 1;
  o.out = tmp / "plain.pt";
  for (double l : pretrain(o).loss) EXPECT_GT(l, 0.1);
  o.mask_same_video = true;
  o.out = tmp / "masked.pt";
  for (double l : pretrain(o).loss) EXPECT_LT(l, 1e-6);
  // So with order frames of their own the loss is the order term alone: were they among
  // InfoNCE's rows (rows without a positive, or negatives of the pairs), it would differ.
  o.order_weight = 1.0;
  o.order_frames = 3;
  o.order_group = 3;
  o.out = tmp / "ordered.pt";
  const PretrainResult r = pretrain(o);
  ASSERT_EQ(r.order_loss.size(), r.loss.size());
  for (std::size_t i = 0; i < r.loss.size(); ++i) {
    EXPECT_GT(r.order_loss[i], 0.0);
    EXPECT_NEAR(r.loss[i], r.order_loss[i], 1e-6) << "step " << i;
  }
}

TEST(Pretrain, CosineLearningRate) {
  EXPECT_DOUBLE_EQ(learning_rate_at(1e-3, 700, 1000, false), 1e-3);
  EXPECT_DOUBLE_EQ(learning_rate_at(1e-3, 0, 1000, true), 1e-3);
  EXPECT_NEAR(learning_rate_at(1e-3, 500, 1000, true), 5e-4, 1e-12);
  EXPECT_NEAR(learning_rate_at(1e-3, 999, 1000, true), 0.0, 1e-8);
}

// The last-stage variant: the split forward, its cache, and training the stage with the head.
TEST(Backbone, LastStageSplitsTheForward) {
  torch::NoGradGuard no_grad;
  for (const auto& [topology, channels] :
       {std::pair{"small-resnet", 64L}, std::pair{"small-resnet-grid2", 64L}, std::pair{"small-resnet-wide", 96L},
        std::pair{"resnet18", 256L}}) {
    SCOPED_TRACE(topology);
    auto b = make_backbone(topology, 1);
    b->eval();
    const torch::Tensor x = torch::rand({2, 3, 112, 112});
    const torch::Tensor maps = b->forward_to_last_stage(x);
    EXPECT_EQ(maps.sizes(), (std::vector<long>{2, channels, 7, 7}));
    const torch::Tensor features = b->forward(x);
    EXPECT_TRUE(torch::equal(features, b->forward_last_stage(maps)));
    EXPECT_EQ(b->last_stage_prefix(), "layer4.");
    EXPECT_FALSE(last_stage_tensors(*b).empty());
    for (const auto& [name, t] : last_stage_tensors(*b)) EXPECT_EQ(name.rfind("layer4.", 0), 0u) << name;
    auto copy = copy_last_stage(*b);
    EXPECT_TRUE(torch::equal(copy->forward_last_stage(maps), features));
    last_stage_tensors(*copy).at("layer4.0.conv1.weight").add_(0.1);  // the copy is its own
    EXPECT_FALSE(torch::equal(copy->forward_last_stage(maps), features));
    EXPECT_TRUE(torch::equal(b->forward(x), features));
  }
}

TEST(Features, LastStageInputMapsHaveTheirOwnCache) {
  TempDir tmp;
  const fs::path ds = tiny_dataset(tmp);
  auto b = make_backbone("small-resnet", 3);
  const DatasetFeatures pooled = dataset_features(ds, *b, false);
  const DatasetFeatures maps = dataset_features(ds, *b, false, true);
  EXPECT_TRUE(maps.last_stage_input);
  EXPECT_FALSE(pooled.last_stage_input);
  EXPECT_EQ(maps.dim, 64 * 7 * 7);
  EXPECT_EQ(maps.map_shape, (std::vector<long>{64, 7, 7}));
  EXPECT_EQ(maps.computed_frames, 24u) << "not served from the pooled features' cache";
  EXPECT_EQ(dataset_features(ds, *b, false, true).computed_frames, 0u);
  EXPECT_EQ(dataset_features(ds, *b, false).computed_frames, 0u);
  torch::NoGradGuard no_grad;
  b->eval();
  for (int e = 0; e < 3; ++e)
    EXPECT_TRUE(torch::allclose(b->forward_last_stage(maps.episodes[e].features.view({-1, 64, 7, 7})),
                                pooled.episodes[e].features, 1e-4, 1e-5));
}

// Eight videos of a square moving at its own height; the GT return grows with the height.
struct LastStageProblem {
  explicit LastStageProblem(bool varied_lengths = false) : ds(tiny_dataset(tmp, "ds", 8, varied_lengths)) {}
  TempDir tmp;
  fs::path ds;
  std::shared_ptr<Backbone> b = make_backbone("small-resnet", 3);
  DatasetFeatures pooled = dataset_features(ds, *b, false), maps = dataset_features(ds, *b, false, true);
  std::vector<prefs::Triplet> triplets = [this] {
    prefs::SimulatedHumanOptions h;
    h.triplets = 30;
    h.seed = 4;
    return prefs::simulate_human(pooled.manifest, h);
  }();
  RaplTrainOptions options = [] {
    RaplTrainOptions o;
    o.demo_weight = 0;  // the paper's loss alone: the problem has no demos
    o.embedding_dim = 8;
    o.epochs = 3;
    o.batch = 8;
    o.seed = 5;
    o.progress = false;
    return o;
  }();
};

TEST(RaplLastStage, WithAFrozenStageItIsTheHeadOnlyModel) {
  LastStageProblem p;
  p.options.last_stage_learning_rate = 0;
  p.options.frame_stride = 1;  // every frame, as the head alone trains by default
  p.options.patience = 0;
  RaplTrainHistory head_h, stage_h;
  const RaplModel head = train_rapl(p.pooled, p.triplets, p.options, &head_h);
  const RaplModel stage = train_rapl(p.maps, p.triplets, p.options, &stage_h, {}, p.b.get());
  EXPECT_EQ(head.method, "rapl");
  EXPECT_EQ(stage.method, "rapl-last-stage");
  ASSERT_EQ(head_h.val_loss.size(), stage_h.val_loss.size());
  for (std::size_t i = 0; i < head_h.val_loss.size(); ++i) EXPECT_NEAR(head_h.val_loss[i], stage_h.val_loss[i], 1e-4);
  torch::NoGradGuard no_grad;
  for (const auto& e : p.pooled.episodes)
    EXPECT_TRUE(torch::allclose(stage.embed(p.maps.at(e.id).features), head.embed(e.features), 1e-3, 1e-3)) << e.id;
}

TEST(RaplLastStage, WithDemosAndAFrozenStageItIsStillTheHeadOnlyModel) {
  // The variant embeds a step's episodes once and shares them between the paper's term, the
  // demo-anchored term and the frame term; the head alone embeds them per term. With the stage
  // frozen the two must train the same model. Videos of 6 to 8 frames, so padding is exercised.
  LastStageProblem p(true);
  p.options.last_stage_learning_rate = 0;
  p.options.demo_weight = 1;
  p.options.frame_weight = 0.5;
  p.options.frame_stride = 1;  // every frame, as the head alone trains, so the two compare
  p.options.patience = 0;
  std::vector<torch::Tensor> demos_pooled, demos_maps;
  for (const char* id : {"ep-0006", "ep-0007"}) {
    demos_pooled.push_back(p.pooled.at(id).features);
    demos_maps.push_back(p.maps.at(id).features);
  }
  RaplTrainHistory head_h, stage_h;
  const RaplModel head = train_rapl(p.pooled, p.triplets, p.options, &head_h, demos_pooled);
  const RaplModel stage = train_rapl(p.maps, p.triplets, p.options, &stage_h, demos_maps, p.b.get());
  ASSERT_EQ(head_h.val_loss.size(), stage_h.val_loss.size());
  for (std::size_t i = 0; i < head_h.val_loss.size(); ++i) {
    EXPECT_NEAR(head_h.train_loss[i], stage_h.train_loss[i], 1e-4) << "epoch " << i;
    EXPECT_NEAR(head_h.val_loss[i], stage_h.val_loss[i], 1e-4) << "epoch " << i;
    EXPECT_EQ(head_h.val_return_accuracy[i], stage_h.val_return_accuracy[i]) << "epoch " << i;
  }
  torch::NoGradGuard no_grad;
  for (const auto& e : p.pooled.episodes)
    EXPECT_TRUE(torch::allclose(stage.embed(p.maps.at(e.id).features), head.embed(e.features), 1e-3, 1e-3)) << e.id;
}

TEST(RaplLastStage, FrameStrideOnDoubledFramesTrainsTheFullVideosModel) {
  // As RaplTrain's test of the same name, with the stage trained too: every map twice, so a
  // stride-2 step sees each video and demo once per frame, and the strided training optimises
  // the full videos' loss (the demo-anchored term included).
  LastStageProblem p(true);
  for (auto& e : p.maps.episodes) e.features = e.features.repeat_interleave(2, 0);
  p.options.last_stage_learning_rate = 1e-3;
  p.options.demo_weight = 1;
  p.options.frame_stride = 1;
  const std::vector<torch::Tensor> demos = {p.maps.at("ep-0006").features, p.maps.at("ep-0007").features};
  RaplTrainHistory full_h, strided_h;
  const RaplModel full = train_rapl(p.maps, p.triplets, p.options, &full_h, demos, p.b.get());
  p.options.frame_stride = 2;
  const RaplModel strided = train_rapl(p.maps, p.triplets, p.options, &strided_h, demos, p.b.get());
  // In float32 the two differ by the Sinkhorn tolerance, and Adam's normalised steps make
  // near-zero gradient components of the stage differ by up to a step: the tolerances below are
  // a tenth of how far the stage moves, and the losses are compared to 1e-3 (a wrong return
  // length in the demo term, for one, moves them by 3e-2).
  ASSERT_EQ(full_h.val_loss.size(), strided_h.val_loss.size());
  for (std::size_t i = 0; i < full_h.val_loss.size(); ++i) {
    EXPECT_NEAR(full_h.train_loss[i], strided_h.train_loss[i], 1e-3) << "epoch " << i;
    EXPECT_NEAR(full_h.val_loss[i], strided_h.val_loss[i], 1e-3) << "epoch " << i;
  }
  const auto a = last_stage_tensors(*full.last_stage), b = last_stage_tensors(*strided.last_stage),
             pre = last_stage_tensors(*p.b);
  double moved = 0;
  for (const auto& [name, t] : a) moved = std::max(moved, (t - pre.at(name)).abs().max().item<double>());
  EXPECT_GT(moved, 5e-3) << "the stage moved";
  for (const auto& [name, t] : a)
    EXPECT_LT((t - b.at(name)).abs().max().item<double>(), moved / 10) << name;
  EXPECT_TRUE(torch::allclose(full.weight, strided.weight, 1e-3, 1e-4));
  std::printf("stage moved by up to %.2e; largest difference of the two runs %.2e\n", moved, [&] {
    double d = 0;
    for (const auto& [name, t] : a) d = std::max(d, (t - b.at(name)).abs().max().item<double>());
    return d;
  }());
}

TEST(RaplLastStage, TrainsTheStageDeterministicallyAndRoundTrips) {
  LastStageProblem p;
  p.options.last_stage_learning_rate = 1e-3;
  const RaplModel m = train_rapl(p.maps, p.triplets, p.options, nullptr, {}, p.b.get());
  const RaplModel again = train_rapl(p.maps, p.triplets, p.options, nullptr, {}, p.b.get());
  const auto trained = last_stage_tensors(*m.last_stage), pre = last_stage_tensors(*p.b);
  EXPECT_FALSE(torch::equal(trained.at("layer4.0.conv1.weight"), pre.at("layer4.0.conv1.weight"))) << "the stage moved";
  EXPECT_TRUE(torch::equal(trained.at("layer4.0.bn1.running_mean"), pre.at("layer4.0.bn1.running_mean")))
      << "BatchNorm statistics stay as pre-trained";
  for (const auto& [name, t] : trained) EXPECT_TRUE(torch::equal(t, last_stage_tensors(*again.last_stage).at(name))) << name;
  EXPECT_TRUE(torch::equal(m.weight, again.weight));

  const torch::Tensor video = p.maps.at("ep-0001").features;
  std::vector<torch::Tensor> demos = {p.maps.at("ep-0007").features};
  const torch::Tensor reward = ot_reward(m, video, demos, nullptr);
  EXPECT_EQ(reward.size(0), video.size(0));
  save_model(m, p.tmp / "m.pt");
  const RaplModel back = load_model(p.tmp / "m.pt");
  EXPECT_EQ(back.method, "rapl-last-stage");
  EXPECT_EQ(back.map_shape, (std::vector<long>{64, 7, 7}));
  {
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::equal(back.embed(video), m.embed(video)));
    EXPECT_TRUE(torch::equal(ot_reward(back, video, demos, nullptr), reward));
  }
  check_backbone(back, p.maps);
  try {
    check_backbone(back, p.pooled);
    ADD_FAILURE() << "pooled features accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("needs the last stage's input maps"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_backbone(train_rapl(p.pooled, p.triplets, p.options, nullptr), p.maps), std::runtime_error);
}

TEST(RaplLastStage, BadInputIsRefused) {
  LastStageProblem p;
  try {
    train_rapl(p.maps, p.triplets, p.options, nullptr);
    ADD_FAILURE() << "trained without the backbone";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs the backbone the features came from"), std::string::npos) << e.what();
  }
  auto other = make_backbone("small-resnet", 4);
  EXPECT_THROW(train_rapl(p.maps, p.triplets, p.options, nullptr, {}, other.get()), std::invalid_argument);
  p.options.embedding_dim = 129;  // more than the 128 features the head sees, fewer than 64 x 7 x 7
  EXPECT_THROW(train_rapl(p.maps, p.triplets, p.options, nullptr, {}, p.b.get()), std::invalid_argument);
  p.options.embedding_dim = 8;
  p.options.last_stage_learning_rate = -1;
  EXPECT_THROW(train_rapl(p.maps, p.triplets, p.options, nullptr, {}, p.b.get()), std::invalid_argument);
  EXPECT_THROW(pretrained_ot_model(p.maps, {}), std::invalid_argument);
}

}  // namespace
}  // namespace rapl::learn
