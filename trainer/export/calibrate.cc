#include "trainer/export/calibrate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rapl::exporting {

CalibrationMethod parse_calibration_method(const std::string& name) {
  if (name == "minmax") return CalibrationMethod::kMinMax;
  if (name == "percentile") return CalibrationMethod::kPercentile;
  throw std::invalid_argument("unknown calibration method '" + name + "' (valid: minmax, percentile)");
}

const char* to_string(CalibrationMethod m) {
  return m == CalibrationMethod::kMinMax ? "minmax" : "percentile";
}

RangeObserver::RangeObserver(const graph::FloatGraph& graph, std::uint64_t seed, std::size_t sample_size)
    : graph_(graph), stats_(graph.tensors.size()), sample_size_(sample_size), rng_(seed) {
  if (sample_size_ == 0) throw std::invalid_argument("RangeObserver: sample_size must be positive");
  for (const graph::Op& op : graph.ops)
    if (op.kind == graph::OpKind::kFullyConnected) stats_.at(op.input0).fc_input = true;
}

void RangeObserver::observe(std::uint32_t id, std::span<const float> values) {
  Stats& s = stats_.at(id);
  if (s.fc_input) {
    if (s.sum_squares.empty()) s.sum_squares.assign(values.size(), 0.0);
    if (s.sum_squares.size() != values.size()) {
      throw std::runtime_error("calibration: tensor '" + graph_.tensors[id].name + "' has " +
                               std::to_string(values.size()) + " values in frame " + std::to_string(frames_) +
                               ", " + std::to_string(s.sum_squares.size()) + " before");
    }
    for (std::size_t i = 0; i < values.size(); ++i)
      s.sum_squares[i] += static_cast<double>(values[i]) * static_cast<double>(values[i]);
  }
  for (const float v : values) {
    if (!std::isfinite(v)) {
      throw std::runtime_error("calibration: tensor '" + graph_.tensors[id].name + "' has a non-finite value in frame " +
                               std::to_string(frames_));
    }
    if (s.seen == 0) {
      s.min = s.max = v;
    } else {
      s.min = std::min(s.min, v);
      s.max = std::max(s.max, v);
    }
    ++s.seen;
    if (s.sample.size() < sample_size_) {
      s.sample.push_back(v);
    } else {
      const std::uint64_t j = rng_.below(s.seen);
      if (j < sample_size_) s.sample[j] = v;
    }
  }
}

Range input_range(const graph::Preprocess& p) {
  Range r{INFINITY, -INFINITY};
  for (int c = 0; c < 3; ++c) {
    const float a = (0.0f * p.pixel_scale - p.mean[c]) / p.stddev[c];
    const float b = (255.0f * p.pixel_scale - p.mean[c]) / p.stddev[c];
    r.min = std::min({r.min, a, b});
    r.max = std::max({r.max, a, b});
  }
  return r;
}

namespace {

float quantile(std::vector<float> v, double q) {
  const std::size_t k = static_cast<std::size_t>(std::llround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::vector<Range> RangeObserver::ranges(CalibrationMethod method, double percentile) const {
  if (!(percentile > 50.0 && percentile <= 100.0)) {
    throw std::invalid_argument("calibration percentile must be in (50, 100], got " + std::to_string(percentile));
  }
  std::vector<Range> out(stats_.size());
  for (std::size_t id = 0; id < stats_.size(); ++id) {
    if (id == graph_.input) continue;
    const Stats& s = stats_[id];
    if (s.seen == 0) continue;  // max-pool outputs, filled below
    if (method == CalibrationMethod::kMinMax || percentile >= 100.0) {
      out[id] = {s.min, s.max};
    } else {
      out[id] = {quantile(s.sample, (100.0 - percentile) / 100.0), quantile(s.sample, percentile / 100.0)};
    }
  }
  out[graph_.input] = input_range(graph_.preprocess);
  for (const graph::Op& op : graph_.ops) {
    if (op.kind == graph::OpKind::kMaxPool2D) out[op.output] = out[op.input0];
  }
  for (const graph::Op& op : graph_.ops) {
    if (op.kind != graph::OpKind::kMaxPool2D && stats_[op.output].seen == 0) {
      throw std::runtime_error("calibration: tensor '" + graph_.tensors[op.output].name + "' (output of " +
                               op.name + ") was never observed");
    }
  }
  return out;
}

std::vector<std::vector<double>> RangeObserver::fc_input_mean_squares() const {
  if (frames_ == 0) throw std::runtime_error("calibration: no frame observed");
  std::vector<std::vector<double>> out(stats_.size());
  for (std::size_t id = 0; id < stats_.size(); ++id) {
    out[id] = stats_[id].sum_squares;
    for (double& v : out[id]) v /= static_cast<double>(frames_);
  }
  return out;
}

void RangeObserver::observe_frame(const graph::FloatExecutor& ex) {
  for (std::uint32_t id = 0; id < ex.graph().tensors.size(); ++id)
    if (id != ex.graph().input) observe(id, ex.tensor(id));
  next_frame();
}

}  // namespace rapl::exporting
