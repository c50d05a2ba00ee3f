#pragma once
/// @file
/// Activation-range calibration for the int8 export: the float graph runs on real frames of a
/// dataset (FloatExecutor) and an observer records, per tensor, the exact min/max and a seeded
/// reservoir sample of values; the range of each tensor is then chosen by one of two methods:
///
///  - minmax: the observed [min, max]. Nothing is clipped, so large rare activations keep their
///    value, at the cost of resolution for everything else.
///  - percentile: the sample's quantiles at (100 - p) % and p % (p = 99.99 by default).
///    Clipping the rare tail buys resolution for the bulk of the values.
///
/// docs/export.md has the measurements behind the default.
///
/// The graph's input tensor is never observed: its range follows exactly from the preprocessing
/// (8-bit pixels), and max-pool outputs take their input's range (the int8 max-pool keeps the
/// input's quantization).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shared/random/rng.h"
#include "trainer/graph/float_executor.h"
#include "trainer/graph/float_graph.h"

namespace rapl::exporting {

enum class CalibrationMethod { kMinMax, kPercentile };
/// "minmax" | "percentile"; @throws std::invalid_argument listing the valid names.
CalibrationMethod parse_calibration_method(const std::string& name);
const char* to_string(CalibrationMethod m);

struct Range {
  float min = 0.0f, max = 0.0f;
};

class RangeObserver {
 public:
  /// `sample_size` values per tensor are kept (reservoir sampling, seeded).
  RangeObserver(const graph::FloatGraph& graph, std::uint64_t seed, std::size_t sample_size = 1 << 16);
  /// Records tensor `id`'s values of one frame.
  void observe(std::uint32_t id, std::span<const float> values);
  std::uint64_t frames() const { return frames_; }
  void next_frame() { ++frames_; }
  /// Records every tensor but the input of the frame `executor` has just run (an executor of
  /// this observer's graph), then moves to the next frame.
  void observe_frame(const graph::FloatExecutor& executor);
  /// Ranges of every tensor by `method`. The input tensor's range comes from preprocessing and
  /// max-pool outputs take their input's. @throws std::runtime_error if nothing was observed.
  std::vector<Range> ranges(CalibrationMethod method, double percentile) const;
  /// One vector per tensor: for the inputs of fully connected ops, the mean of each element's
  /// square over the observed frames (what quantize_graph weighs the head's weight error by);
  /// empty for every other tensor. @throws std::runtime_error if nothing was observed.
  std::vector<std::vector<double>> fc_input_mean_squares() const;

 private:
  struct Stats {
    float min = 0.0f, max = 0.0f;
    std::uint64_t seen = 0;
    std::vector<float> sample;
    bool fc_input = false;           ///< feeds a fully connected op: sum_squares is kept
    std::vector<double> sum_squares;  ///< per element, over the frames
  };
  const graph::FloatGraph& graph_;
  std::vector<Stats> stats_;
  std::size_t sample_size_;
  Rng rng_;
  std::uint64_t frames_ = 0;
};

/// The exact real range of the input tensor given the preprocessing of 8-bit pixels.
Range input_range(const graph::Preprocess& p);

}  // namespace rapl::exporting
