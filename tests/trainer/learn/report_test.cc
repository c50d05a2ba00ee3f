// The report's figures: gnuplot line plots, heat maps and bar charts (real PNGs of the asked
// size, structure where the data puts it, clear errors for bad input), the choice of the
// figures' videos, and a report folder whose report.md links only files that exist.
#include <gtest/gtest.h>

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>

#include "tests/support/temp_dir.h"
#include "trainer/learn/evaluate.h"
#include "trainer/learn/experiment.h"
#include "trainer/learn/ot_torch.h"
#include "trainer/learn/runs_report.h"
#include "trainer/report/plot.h"

namespace rapl {
namespace {
namespace fs = std::filesystem;
using testing_support::TempDir;

// The PNG signature, and the decoded image (which must have the given size).
void expect_png(const fs::path& file, int width, int height) {
  ASSERT_TRUE(fs::exists(file)) << file;
  std::ifstream in(file, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << file;
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << file;
  EXPECT_EQ(img.cols, width) << file;
  EXPECT_EQ(img.rows, height) << file;
}

// No leftover temporary files or folders beside the target.
void expect_no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Plot, LinePlotWritesPngOfTheAskedSize) {
  TempDir dir;
  report::Series a{"gt", {0, 1, 2, 3}, {0, 1, 0.5, 1}, {}, "black", 3};
  report::Series b{"with_err", {0, 1, 2, 3}, {1, 0, 0.5, 0}, {0.1, 0.1, 0.2, 0.1}};
  b.dashed = true;
  report::line_plot(dir / "l.png", {"a title\nwith a newline", "frame", "reward", 640, 400}, {a, b});
  expect_png(dir / "l.png", 640, 400);
  expect_no_temporaries(dir.path());
}

TEST(Plot, HeatmapDrawsRowZeroAtTheTop) {
  TempDir dir;
  // Rows 0-9 are 0 (dark), rows 10-19 are 1 (light): the top of the plot area must be dark.
  std::vector<std::vector<double>> z(20, std::vector<double>(30, 0.0));
  for (int r = 10; r < 20; ++r) z[r].assign(30, 1.0);
  report::heatmap(dir / "h.png", {"", "demo frame", "video frame", 600, 600}, {{"", z}});
  expect_png(dir / "h.png", 600, 600);
  const cv::Mat img = cv::imread((dir / "h.png").string(), cv::IMREAD_COLOR);
  const auto brightness = [&](double fx, double fy) {
    const cv::Vec3b p = img.at<cv::Vec3b>(static_cast<int>(fy * img.rows), static_cast<int>(fx * img.cols));
    return p[0] + p[1] + p[2];
  };
  EXPECT_LT(brightness(0.4, 0.3), 100);
  EXPECT_GT(brightness(0.4, 0.7), 600);
}

TEST(Plot, HeatmapGridOfPanels) {
  TempDir dir;
  std::vector<report::HeatmapPanel> panels;
  for (int k = 0; k < 6; ++k) {
    std::vector<std::vector<double>> z(12, std::vector<double>(15));
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 15; ++c) z[r][c] = std::exp(-std::pow(r * 15.0 / 12 - c, 2) / (k + 1));
    panels.push_back({"panel " + std::to_string(k), z});
  }
  report::heatmap(dir / "grid.png", {"grid", "demo frame", "video frame", 1200, 800}, panels, 3);
  expect_png(dir / "grid.png", 1200, 800);
}

TEST(Plot, BarPlotWithErrorsNegativeAndMissingValues) {
  TempDir dir;
  report::bar_plot(dir / "b.png", {"rho", "", "Spearman rho", 700, 450},
                   {{"gt", 1, 0, "black"}, {"rapl (150)", 0.4, 0.05, "#ee6677"}, {"rlhf (150)", -0.2, 0.1},
                    {"nan", std::nan(""), 0, "red"}, {"ceiling:\"quoted\"", 0.9, 0, "grey"}});
  expect_png(dir / "b.png", 700, 450);
}

TEST(Plot, BadInputIsAnErrorAndWritesNothing) {
  TempDir dir;
  const fs::path png = dir / "bad.png";
  EXPECT_THROW(report::heatmap(png, {}, {{"ragged", {{1, 2, 3}, {4, 5}}}}), std::invalid_argument);
  EXPECT_THROW(report::heatmap(png, {}, {{"empty", {}}}), std::invalid_argument);
  EXPECT_THROW(report::heatmap(png, {}, {{"empty row", {{}}}}), std::invalid_argument);
  EXPECT_THROW(report::heatmap(png, {}, {{"nan", {{1, std::nan("")}}}}), std::invalid_argument);
  EXPECT_THROW(report::heatmap(png, {}, {}), std::invalid_argument);
  EXPECT_THROW(report::heatmap(png, {}, {{"ok", {{1}}}}, 0), std::invalid_argument);
  EXPECT_THROW(report::line_plot(png, {}, {}), std::invalid_argument);
  EXPECT_THROW(report::line_plot(png, {}, {report::Series{"empty", {}, {}, {}}}), std::invalid_argument);
  EXPECT_THROW(report::line_plot(png, {}, {report::Series{"short", {1, 2}, {1}, {}}}), std::invalid_argument);
  EXPECT_THROW(report::bar_plot(png, {}, {}), std::invalid_argument);
  EXPECT_THROW(report::bar_plot(png, {}, {{"negative error", 1, -1}}), std::invalid_argument);
  EXPECT_THROW(report::line_plot(png, {"t", "x", "y", 0, 0}, {report::Series{"a", {1}, {1}, {}}}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(png));
  expect_no_temporaries(dir.path());
}

TEST(Plot, MissingGnuplotNamesTheFile) {
  TempDir dir;
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", (dir.path() / "nowhere").c_str(), 1);
  const fs::path png = dir / "no-gnuplot.png";
  try {
    report::bar_plot(png, {}, {{"a", 1}});
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(png.string()), std::string::npos) << e.what();
  }
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(fs::exists(png));
  expect_no_temporaries(dir.path());
}

data::EpisodeEntry entry(const std::string& id, const std::string& category) {
  data::EpisodeEntry e;
  e.id = id;
  e.category = category;
  e.split = "heldout";
  return e;
}

TEST(ReportVideos, PreferredHighestAndDislikedLowestReturn) {
  data::Manifest m;
  m.episodes = {entry("a", "preferred"), entry("b", "preferred"), entry("c", "disliked"),
                entry("d", "disliked"), entry("e", "partial"), entry("f", "failure")};
  const std::map<std::string, std::vector<double>> gt = {
      {"a", {1, 1}}, {"b", {2, 2}}, {"c", {-1, 0}}, {"d", {0, 0}}, {"e", {9, 9}}, {"f", {-9, -9}}};
  const auto v = learn::pick_report_videos(m, {"a", "b", "c", "d", "e", "f"}, gt);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].role, "preferred");
  EXPECT_EQ(v[0].id, "b");
  EXPECT_TRUE(v[0].by_category);
  EXPECT_DOUBLE_EQ(v[0].gt_return, 4);
  EXPECT_EQ(v[1].role, "disliked");
  EXPECT_EQ(v[1].id, "c");
  ASSERT_EQ(v[1].curves.size(), 1u);
  EXPECT_EQ(v[1].curves[0].method, "gt");
  EXPECT_EQ(v[1].curves[0].reward, (std::vector<double>{-1, 0}));
}

TEST(ReportVideos, FallsBackToGtReturnWithoutCategories) {
  data::Manifest m;
  m.episodes = {entry("a", "unknown"), entry("b", "unknown"), entry("c", "unknown")};
  const std::map<std::string, std::vector<double>> gt = {{"a", {1}}, {"b", {3}}, {"c", {-2}}};
  const auto v = learn::pick_report_videos(m, {"a", "b", "c"}, gt);
  EXPECT_EQ(v[0].id, "b");
  EXPECT_FALSE(v[0].by_category);
  EXPECT_EQ(v[1].id, "c");
  EXPECT_FALSE(v[1].by_category);
  EXPECT_THROW(learn::pick_report_videos(m, {}, gt), std::invalid_argument);
}

TEST(Scores, RhoByCategoryAveragesEachCategorysVideos) {
  // Four held-out videos of 4 frames, GT rising in each. The "reward" follows GT on the two
  // preferred videos (rho 1), runs against it on one disliked video (rho -1) and is constant on
  // the other (no rho: skipped, so the disliked mean is that one video's).
  learn::DatasetFeatures f;
  const std::vector<std::pair<std::string, std::string>> eps = {
      {"ep-a", "preferred"}, {"ep-b", "preferred"}, {"ep-c", "disliked"}, {"ep-d", "disliked"}};
  std::map<std::string, std::vector<double>> gt;
  std::vector<std::string> ids;
  for (const auto& [id, category] : eps) {
    data::EpisodeEntry e;
    e.id = id;
    e.length = 4;
    e.category = category;
    e.split = "heldout";
    f.manifest.episodes.push_back(e);
    f.episodes.push_back({id, torch::zeros({4, 1})});
    gt[id] = {0, 1, 2, 3};
    ids.push_back(id);
  }
  const learn::RewardFn reward = [](const std::string& id, const torch::Tensor&) -> std::vector<double> {
    if (id == "ep-c") return {3, 2, 1, 0};
    if (id == "ep-d") return {1, 1, 1, 1};
    return {0, 1, 2, 3};
  };
  const learn::MethodScore s = learn::score_method("m", reward, f, ids, gt, {});
  EXPECT_EQ(s.videos, 3);
  EXPECT_EQ(s.skipped, 1);
  EXPECT_NEAR(s.rho_mean, 1.0 / 3.0, 1e-12);
  ASSERT_EQ(s.rho_by_category.size(), 2u);
  EXPECT_NEAR(s.rho_by_category.at("preferred"), 1.0, 1e-12);
  EXPECT_NEAR(s.rho_by_category.at("disliked"), -1.0, 1e-12);
  EXPECT_EQ(s.videos_by_category.at("preferred"), 2);
  EXPECT_EQ(s.videos_by_category.at("disliked"), 1);
}

// Held-out videos whose GT and learned per-frame rewards rise alike (rho 1 each), with returns
// offset per video: GT returns in the order a < b < c < d, learned b < a < c < d.
TEST(Scores, KendallTauAndTripletAccuracyOfTheReturns) {
  learn::DatasetFeatures f;
  std::map<std::string, std::vector<double>> gt;
  std::map<std::string, double> learned_offset = {{"a", 1}, {"b", 0}, {"c", 2}, {"d", 3}};
  std::vector<std::string> ids;
  double gt_offset = 0;
  for (const auto& [id, offset] : learned_offset) {
    data::EpisodeEntry e;
    e.id = id;
    e.length = 4;
    e.split = "heldout";
    f.manifest.episodes.push_back(e);
    f.episodes.push_back({id, torch::zeros({4, 1})});
    gt[id] = {gt_offset, gt_offset + 1, gt_offset + 2, gt_offset + 3};
    gt_offset += 10;
    ids.push_back(id);
  }
  const learn::RewardFn reward = [&](const std::string& id, const torch::Tensor&) -> std::vector<double> {
    const double c = learned_offset.at(id);
    return {c, c + 0.25, c + 0.5, c + 0.75};
  };
  auto triplet = [](std::string anchor, std::string closer, std::string farther) {
    prefs::Triplet t;
    t.anchor = std::move(anchor);
    t.closer = std::move(closer);
    t.farther = std::move(farther);
    return t;
  };
  // d over c: right (3 > 2); b over a: wrong (0 < 1); one naming a video not scored is left out.
  const learn::MethodScore s = learn::score_method(
      "m", reward, f, ids, gt, {triplet("a", "d", "c"), triplet("d", "b", "a"), triplet("a", "zz", "b")});
  EXPECT_NEAR(s.rho_mean, 1.0, 1e-12);
  EXPECT_EQ(s.videos, 4);
  EXPECT_NEAR(s.kendall_tau, 4.0 / 6.0, 1e-12);  // 5 concordant pairs, 1 discordant (a, b)
  EXPECT_NEAR(s.triplet_accuracy, 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(learn::score_method("m", reward, f, ids, gt, {}).triplet_accuracy));
}

TEST(Ceilings, OracleEmbeddingMapsTheRewardRangeOntoAHalfCircle) {
  const torch::Tensor e = learn::oracle_embedding({0, 5, 10, -3, 12}, 0, 10);
  ASSERT_EQ(e.sizes(), (std::vector<long>{5, 2}));
  const auto at = [&](long t, long k) { return e[t][k].item<double>(); };
  EXPECT_NEAR(at(0, 0), 1, 1e-6);   // the lowest reward at angle 0
  EXPECT_NEAR(at(1, 0), 0, 1e-6);   // the middle at pi / 2
  EXPECT_NEAR(at(1, 1), 1, 1e-6);
  EXPECT_NEAR(at(2, 0), -1, 1e-6);  // the highest at pi: cosine -1 against the lowest
  EXPECT_NEAR(at(3, 0), 1, 1e-6);   // outside the range: clamped to its ends
  EXPECT_NEAR(at(4, 0), -1, 1e-6);
  // Unit vectors whose cosine falls with the reward difference.
  const torch::Tensor g = learn::oracle_embedding({0, 2, 4, 6, 8, 10}, 0, 10);
  for (long t = 0; t < 6; ++t) EXPECT_NEAR(g[t].norm().item<double>(), 1, 1e-6);
  for (long t = 1; t < 5; ++t)
    EXPECT_GT(g[0].dot(g[t]).item<double>(), g[0].dot(g[t + 1]).item<double>()) << t;
  // An empty range (lo = hi) gives angles from a span of 1, not a division by zero.
  EXPECT_TRUE(torch::isfinite(learn::oracle_embedding({3, 3.5}, 3, 3)).all().item<bool>());
}

TEST(Ceilings, LinearProbeRecoversALinearRewardOnNewEpisodes) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(7);  // a local generator for the features
  learn::DatasetFeatures f;
  std::map<std::string, std::vector<double>> gt;
  std::vector<std::string> train;
  const auto truth = [](const torch::Tensor& x) {
    const torch::Tensor r = 2 * x.select(1, 0) - x.select(1, 1) + 0.5;
    return std::vector<double>(r.data_ptr<double>(), r.data_ptr<double>() + r.numel());
  };
  for (int k = 0; k < 6; ++k) {
    const std::string id = "ep-" + std::to_string(k);
    const torch::Tensor x = torch::randn({20, 3}, gen, torch::kFloat64);
    f.episodes.push_back({id, x.to(torch::kFloat32)});
    data::EpisodeEntry e;
    e.id = id;
    e.length = 20;
    f.manifest.episodes.push_back(e);
    gt[id] = truth(x.to(torch::kFloat32).to(torch::kFloat64));
    if (k < 5) train.push_back(id);
  }
  const learn::RewardFn probe = learn::fit_linear_probe(f, train, gt, 1e-9);
  const std::vector<double> got = probe("ep-5", f.at("ep-5").features), want = gt.at("ep-5");
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t t = 0; t < got.size(); ++t) EXPECT_NEAR(got[t], want[t], 1e-6) << t;
  // A heavy ridge shrinks the slopes towards the training mean.
  const std::vector<double> shrunk = learn::fit_linear_probe(f, train, gt, 1e6)("ep-5", f.at("ep-5").features);
  double spread_want = 0, spread_shrunk = 0;
  for (std::size_t t = 0; t < got.size(); ++t) {
    spread_want += std::abs(want[t] - want[0]);
    spread_shrunk += std::abs(shrunk[t] - shrunk[0]);
  }
  EXPECT_LT(spread_shrunk, 0.01 * spread_want);
}

TEST(OtReward, TakenAgainstTheDemoOfSmallestTotalCost) {
  const torch::Tensor video = torch::tensor({{1.0f, 0.0f}, {0.7f, 0.7f}, {0.0f, 1.0f}});
  const torch::Tensor far = torch::tensor({{-1.0f, 0.1f}, {-0.5f, -0.8f}, {0.2f, -1.0f}, {-0.9f, -0.3f}});
  learn::TorchOtParams ot;
  ot.epsilon = 1.0;
  int index = -1;
  std::vector<double> costs;
  const torch::Tensor r = learn::ot_reward_embedded(video, {far, video, far}, ot, &index, &costs);
  EXPECT_EQ(index, 1);
  ASSERT_EQ(costs.size(), 3u);
  EXPECT_LT(costs[1], costs[0]);
  EXPECT_DOUBLE_EQ(costs[0], costs[2]);
  // r_t = -n sum_t' C_tt' P*_tt' against that demo, so the frames' rewards sum to -n <C, P*>.
  ASSERT_EQ(r.numel(), 3);
  EXPECT_NEAR(r.sum().item<double>(), -3 * costs[1], 1e-5);
  const learn::TorchOtResult direct = learn::entropic_ot(video.unsqueeze(0), video.unsqueeze(0), ot);
  EXPECT_TRUE(torch::allclose(r, learn::ot_row_reward(direct)[0], 1e-6, 1e-7));
  EXPECT_THROW(learn::ot_reward_embedded(video, {}, ot), std::invalid_argument);
}

// The report.md that write_experiment_report put into `dir`.
std::string read_report_md(const fs::path& dir) {
  std::ifstream in(dir / "report.md");
  return {std::istreambuf_iterator<char>(in), {}};
}

learn::ExperimentResult synthetic_result() {
  learn::ExperimentResult r;
  r.heldout_videos = 2;
  r.train_set = "train-set";
  r.eval_set = "eval-set";
  const auto row = [](std::string method, int triplets, double rho, double sd) {
    learn::ExperimentRow x;
    x.method = std::move(method);
    x.triplets = triplets;
    x.per_seed.resize(1);
    x.per_seed[0].videos = 2;
    x.rho_mean = rho;
    x.rho_std = sd;
    x.per_seed[0].videos_by_category = {{"preferred", 1}, {"disliked", 1}};
    x.rho_by_category = {{"preferred", rho + 0.25}, {"disliked", rho - 0.25}};
    return x;
  };
  r.rows = {row("gt", 0, 1, 0), row("pretrained-ot", 0, 0.5, 0), row("tcc", 0, 0.2, 0),
            row("ceiling:oracle-embedding-ot", 0, 0.95, 0), row("ceiling:linear-probe", 0, 0.6, 0),
            row("rapl", 25, 0.45, 0.05), row("rlhf", 25, 0.2, 0.1), row("rapl", 50, 0.5, 0.04),
            row("rlhf", 50, 0.4, 0.08)};
  r.rows[5].validation_loss = 0.7514;  // rapl 25: its seeds' kept-epoch validation figures
  r.rows[5].validation_accuracy = 0.8;
  r.rows[5].validation_return_accuracy = 0.9;
  for (const char* role : {"preferred", "disliked"}) {
    learn::ReportVideo v;
    v.role = role;
    v.id = std::string("ep-") + role;
    v.category = role;
    const int n = 10, m = 12;
    std::vector<double> gt;
    for (int t = 0; t < n; ++t) gt.push_back(v.role == "preferred" ? t : -t);
    v.gt_return = v.role == "preferred" ? 45 : -45;
    v.curves = {{"gt", 0, gt}, {"pretrained-ot", 0, std::vector<double>(n, 0.3)}, {"rapl", 50, gt}};
    for (const char* rep : {"pretrained-ot", "rapl", "ceiling:oracle-embedding-ot"}) {
      learn::CouplingPlan p;
      p.representation = rep;
      p.triplets = std::string(rep) == "rapl" ? 50 : 0;
      p.demo = "demo-0";
      p.plan.assign(n, std::vector<double>(m, 1.0 / (n * m)));
      for (int i = 0; i < n; ++i) p.plan[i][i * m / n] += 0.01;
      v.plans.push_back(p);
    }
    r.videos.push_back(v);
  }
  return r;
}

TEST(ExperimentReport, WritesEveryFileReportMdLinks) {
  TempDir dir;
  const learn::ExperimentResult r = synthetic_result();
  learn::ExperimentOptions o;
  o.triplet_counts = {25, 50};
  o.seeds = 1;
  const fs::path out = dir / "report";
  learn::write_experiment_report(r, o, out);

  const std::string md = read_report_md(out);
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+)\))");
  std::set<std::string> linked;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it)
    linked.insert((*it)[1].str());
  const std::set<std::string> expected = {"data-efficiency.png", "rho-bars.png", "reward-preferred.png",
                                          "reward-disliked.png", "coupling.png"};
  EXPECT_EQ(linked, expected);
  for (const auto& f : linked) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    const cv::Mat img = cv::imread((out / f).string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty()) << f;
    EXPECT_GE(img.cols, 400) << f;
    EXPECT_GE(img.rows, 300) << f;
  }
  const cv::Mat grid = cv::imread((out / "coupling.png").string(), cv::IMREAD_COLOR);
  EXPECT_GT(grid.cols, grid.rows) << "3 representations side by side, 2 videos stacked";

  std::ifstream js(out / "report.json");
  const auto j = nlohmann::json::parse(js);
  ASSERT_EQ(j["figure_videos"].size(), 2u);
  EXPECT_EQ(j["figure_videos"][0]["id"], "ep-preferred");
  EXPECT_EQ(j["figure_videos"][1]["role"], "disliked");
  EXPECT_EQ(j["figure_videos"][0]["coupling_plans"].size(), 3u);
  EXPECT_EQ(j["figure_videos"][0]["coupling_plans"][1]["demo"], "demo-0");
  EXPECT_EQ(j["figure_videos"][0]["coupling_plans"][0]["plan"].size(), 10u);
  EXPECT_EQ(j["figure_videos"][0]["reward_curves"][2]["reward"].size(), 10u);
  EXPECT_EQ(j["rows"].size(), r.rows.size());
  EXPECT_NEAR(j["rows"][5]["rho_by_category"]["disliked"].get<double>(), 0.20, 1e-12);  // rapl 25
  // Validation figures where a row has them (RAPL's), absent elsewhere; "-" in the table.
  EXPECT_DOUBLE_EQ(j["rows"][5]["validation_loss"].get<double>(), 0.7514);
  EXPECT_DOUBLE_EQ(j["rows"][5]["validation_accuracy"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["rows"][5]["validation_return_accuracy"].get<double>(), 0.9);
  EXPECT_FALSE(j["rows"][6].contains("validation_loss"));
  EXPECT_DOUBLE_EQ(j["validation_fraction"].get<double>(), 0.2);
  EXPECT_NE(md.find("1 seeds, each holding back 0.2 of its triplets for validation"), std::string::npos) << md;
  EXPECT_NE(md.find("| rapl | 25 | 0.450 +- 0.050 | 0.000 | 0.000 | 0.7514 / 0.800 / 0.900 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| rlhf | 25 | 0.200 +- 0.100 | 0.000 | 0.000 | - |"), std::string::npos) << md;
  // The per-category table: preferred before disliked, with the videos per category.
  const auto table = md.find("| method | triplets | preferred (1) | disliked (1) |");
  ASSERT_NE(table, std::string::npos) << md;
  EXPECT_NE(md.find("| rapl | 25 | 0.700 | 0.200 |", table), std::string::npos) << md;

  // An existing folder is never overwritten.
  EXPECT_THROW(learn::write_experiment_report(r, o, out), std::runtime_error);
  expect_no_temporaries(dir.path());
}

TEST(ExperimentReport, WithoutFigureVideosLinksOnlyTheSummaryPlots) {
  TempDir dir;
  learn::ExperimentResult r = synthetic_result();
  r.videos.clear();
  learn::ExperimentOptions o;
  const fs::path out = dir / "report";
  learn::write_experiment_report(r, o, out);
  const std::string md = read_report_md(out);
  EXPECT_NE(md.find("(rho-bars.png)"), std::string::npos);
  EXPECT_EQ(md.find("coupling.png"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "coupling.png"));
  // The header says which RAPL loss the rows are: the default has the demo-anchored term.
  EXPECT_NE(md.find("RAPL's demo-anchored term weighted 1 (on returns)"), std::string::npos);
  o.rapl.demo_weight = 0;
  const fs::path paper = dir / "report-paper";
  learn::write_experiment_report(r, o, paper);
  const std::string paper_md = read_report_md(paper);
  EXPECT_NE(paper_md.find("RAPL on the paper's loss alone"), std::string::npos);
  EXPECT_EQ(paper_md.find("demo-anchored term weighted"), std::string::npos);
}


// rapl report: what it reads back from eval's report.json, what it writes, and bad input.
TEST(RunsReport, ReadsBackWhatEvalWrote) {
  TempDir dir;
  const learn::ExperimentResult r = synthetic_result();
  learn::ExperimentOptions o;
  o.seeds = 1;
  learn::write_experiment_report(r, o, dir / "a-run");
  const learn::RunReport run = learn::read_run_report(dir / "a-run");
  EXPECT_EQ(run.name, "a-run");
  EXPECT_EQ(run.source, dir / "a-run" / "report.json");
  EXPECT_EQ(run.train_set, "train-set");
  EXPECT_EQ(run.eval_set, "eval-set");
  EXPECT_EQ(run.heldout_videos, 2);
  EXPECT_EQ(run.seeds, 1);
  ASSERT_EQ(run.rows.size(), r.rows.size());
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    EXPECT_EQ(run.rows[i].method, r.rows[i].method) << i;
    EXPECT_EQ(run.rows[i].triplets, r.rows[i].triplets) << i;
    EXPECT_DOUBLE_EQ(run.rows[i].rho_mean, r.rows[i].rho_mean) << i;
    EXPECT_DOUBLE_EQ(run.rows[i].rho_std, r.rows[i].rho_std) << i;
    EXPECT_EQ(run.rows[i].rho_by_category, r.rows[i].rho_by_category) << i;
    EXPECT_EQ(std::isfinite(run.rows[i].validation_loss), std::isfinite(r.rows[i].validation_loss)) << i;
  }
  EXPECT_DOUBLE_EQ(run.rows[5].validation_loss, 0.7514);
  EXPECT_DOUBLE_EQ(run.rows[5].validation_return_accuracy, 0.9);
  // The file itself names the same run.
  EXPECT_EQ(learn::read_run_report(dir / "a-run" / "report.json").name, "a-run");
  const auto largest = learn::largest_rows(run);
  EXPECT_EQ(largest.at("rapl")->triplets, 50);
  EXPECT_EQ(largest.at("tcc")->triplets, 0);
}

TEST(RunsReport, SummaryTablePerRunTablesAndFigures) {
  TempDir dir;
  learn::ExperimentOptions o;
  o.seeds = 1;
  learn::ExperimentResult a = synthetic_result(), b = synthetic_result();
  b.rows.resize(5);  // no RAPL or RLHF: one flat row per method, no data-efficiency curve
  b.rows[1].rho_mean = 0.125;
  learn::write_experiment_report(a, o, dir / "a-run");
  learn::write_experiment_report(b, o, dir / "b run");
  const fs::path out = dir / "combined";
  learn::write_runs_report({learn::read_run_report(dir / "a-run"), learn::read_run_report(dir / "b run")}, out);
  const std::string md = read_report_md(out);
  EXPECT_NE(md.find("| run | trained on | scored on | held-out videos | seeds | rapl | rlhf | pretrained-ot | tcc |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| a-run | `train-set` | `eval-set` | 2 | 1 | 0.500 +- 0.040 (50) | 0.400 +- 0.080 (50) | 0.500 | 0.200 |"),
            std::string::npos) << md;
  EXPECT_NE(md.find("| b run | `train-set` | `eval-set` | 2 | 1 | - | - | 0.125 | 0.200 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## a-run"), std::string::npos);
  EXPECT_NE(md.find("| rapl | 25 | 0.450 +- 0.050 | 0.000 | 0.000 | 0.7514 / 0.800 / 0.900 |"), std::string::npos) << md;
  EXPECT_NE(md.find("(data-efficiency-a-run.png)"), std::string::npos) << md;
  EXPECT_EQ(md.find("data-efficiency-b_run.png"), std::string::npos) << md;  // b has no sweep
  expect_png(out / "data-efficiency-a-run.png", 900, 500);
  ASSERT_TRUE(fs::exists(out / "rho-by-run.png"));
  const cv::Mat bars = cv::imread((out / "rho-by-run.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(bars.rows, 620);
  EXPECT_GE(bars.cols, 900);
  std::ifstream js(out / "report.json");
  const auto j = nlohmann::json::parse(js);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["name"], "b run");
  EXPECT_EQ(j["runs"][0]["rows"].size(), a.rows.size());
  EXPECT_DOUBLE_EQ(j["runs"][0]["rows"][5]["validation_loss"].get<double>(), 0.7514);

  // Two runs of the same folder name are told apart by their parent folders.
  fs::create_directories(dir / "x");
  fs::create_directories(dir / "y");
  learn::write_experiment_report(a, o, dir / "x" / "row");
  learn::write_experiment_report(b, o, dir / "y" / "row");
  learn::write_runs_report({learn::read_run_report(dir / "x" / "row"), learn::read_run_report(dir / "y" / "row")},
                           dir / "same-names");
  const std::string same = read_report_md(dir / "same-names");
  EXPECT_NE(same.find("| x/row | "), std::string::npos) << same;
  EXPECT_NE(same.find("| y/row | "), std::string::npos) << same;
  EXPECT_TRUE(fs::exists(dir / "same-names" / "data-efficiency-x_row.png"));  // '/' is not a file name's
  // A clash one parent up too takes one more: p/x/row and q/x/row.
  for (const char* p : {"p", "q"}) {
    fs::create_directories(dir / p / "x");
    learn::write_experiment_report(a, o, dir / p / "x" / "row");
  }
  const auto deeper = learn::named_runs({learn::read_run_report(dir / "p" / "x" / "row"),
                                         learn::read_run_report(dir / "q" / "x" / "row"),
                                         learn::read_run_report(dir / "a-run")});
  EXPECT_EQ(deeper[0].name, "p/x/row");
  EXPECT_EQ(deeper[1].name, "q/x/row");
  EXPECT_EQ(deeper[2].name, "a-run");

  // The same run twice (however its path is spelt), and an existing folder, are refused;
  // nothing is written or changed.
  EXPECT_THROW(learn::write_runs_report({learn::read_run_report(dir / "a-run"), learn::read_run_report(dir / "a-run")},
                                        dir / "twice"), std::invalid_argument);
  EXPECT_THROW(learn::write_runs_report({learn::read_run_report(dir / "a-run" / "report.json"),
                                         learn::read_run_report(dir / "a-run" / ".." / "a-run")},
                                        dir / "twice"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "twice"));
  // "out/" names the folder out, written beside the others.
  learn::write_runs_report({learn::read_run_report(dir / "a-run")}, (dir / "slash").string() + "/");
  EXPECT_TRUE(fs::exists(dir / "slash" / "report.md"));
  EXPECT_THROW(learn::write_runs_report({}, dir / "none"), std::invalid_argument);
  const auto before = fs::last_write_time(out / "report.md");
  EXPECT_THROW(learn::write_runs_report({learn::read_run_report(dir / "b run")}, out), std::runtime_error);
  EXPECT_EQ(fs::last_write_time(out / "report.md"), before);
  expect_no_temporaries(dir.path());
}

// The message of what read_run_report throws for `text` as a run's report.json.
std::string read_error(const fs::path& dir, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir / "report.json") << text;
  try {
    learn::read_run_report(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(RunsReport, BadReportsNameTheFileAndWhatIsWrong) {
  TempDir dir;
  const std::string head = R"({"train_set": "t", "eval_set": "e", "heldout_videos": 2, "seeds": 1, "rows": )";
  const std::string row = R"({"method": "rapl", "triplets": 25, "rho_mean": 0.5, "rho_std": 0.1, "kendall_tau": 0.2, "triplet_accuracy": 0.7})";
  EXPECT_EQ(read_error(dir / "ok", head + "[" + row + "]}"), "no error");
  const auto error = [](const fs::path& run) -> std::string {
    try {
      learn::read_run_report(run);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error(dir / "missing"), (dir / "missing").string() + ": does not exist");
  fs::create_directories(dir / "empty");
  EXPECT_NE(error(dir / "empty").find((dir / "empty" / "report.json").string() + ": cannot open"), std::string::npos)
      << error(dir / "empty");
  const std::string truncated = read_error(dir / "truncated", head + "[" + row);
  EXPECT_NE(truncated.find((dir / "truncated" / "report.json").string() + ": not JSON"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("line 1"), std::string::npos) << truncated;
  std::string no_std = row;
  no_std.replace(no_std.find(R"("rho_std": 0.1, )"), 16, "");
  EXPECT_NE(read_error(dir / "no-std", head + "[" + row + ", " + no_std + "]}").find("report.json: rows[1] has no \"rho_std\""),
            std::string::npos);
  std::string text_rho = row;
  text_rho.replace(text_rho.find("0.5"), 3, "\"high\"");
  EXPECT_NE(read_error(dir / "text-rho", head + "[" + text_rho + "]}").find("rows[0] \"rho_mean\" is not a number"),
            std::string::npos);
  EXPECT_NE(read_error(dir / "no-rows", head + "[]}").find("\"rows\" is not a list of rows"), std::string::npos);
  EXPECT_NE(read_error(dir / "no-seeds", R"({"train_set": "t", "eval_set": "e", "heldout_videos": 2, "rows": []})")
                .find("report.json: has no \"seeds\""), std::string::npos);
  // A NaN written by eval is a JSON null: it reads back as NaN.
  std::string null_tau = row;
  null_tau.replace(null_tau.find("0.2"), 3, "null");
  EXPECT_EQ(read_error(dir / "null-tau", head + "[" + null_tau + "]}"), "no error");
  EXPECT_TRUE(std::isnan(learn::read_run_report(dir / "null-tau").rows[0].tau_mean));
}

}  // namespace
}  // namespace rapl
