#pragma once
/// @file
/// FloatGraph + calibrated activation ranges -> the artifact's int8 EncoderGraph, by the
/// conventions of ARCHITECTURE.md §5 / docs/int8.md: activations asymmetric per tensor from the
/// range (shared/quant choose_activation_params_ref), weights symmetric per output channel,
/// int32 bias at scale s_in * s_w[c]; max-pool outputs keep their input's quantization.
#include <vector>

#include "shared/artifact/artifact.h"
#include "trainer/export/calibrate.h"
#include "trainer/graph/float_graph.h"

namespace rapl::exporting {

/// @param ranges one per tensor of `graph` (RangeObserver::ranges).
/// @param input_mean_squares empty, or one vector per tensor (RangeObserver::fc_input_mean_squares):
///        where a fully connected op's input has one, each output row's weight scale is chosen
///        among clipped ones (alpha * max|w| / 127, alpha in (0, 1]) to least weighted error
///        sum_i E[x_i^2] (w_i - s q_i)^2 instead of max|w| / 127 (docs/int8.md); convolutions
///        always take max|w| / 127.
/// @throws std::runtime_error naming the op when the result is not a valid graph (e.g. a bias
///         beyond the int32 limit the format allows); std::invalid_argument on mismatched sizes.
artifact::EncoderGraph quantize_graph(const graph::FloatGraph& graph, const std::vector<Range>& ranges,
                                      const std::vector<std::vector<double>>& input_mean_squares = {});

/// Calibrates on `inputs` (real-valued input tensors, e.g. graph::preprocess_frame of frames) with
/// the float reference executor and quantizes: what export does, for graphs that do not come
/// from a trained model (an imported ONNX backbone, benchmarks, fidelity checks).
artifact::EncoderGraph calibrate_and_quantize(const graph::FloatGraph& graph,
                                              const std::vector<std::vector<float>>& inputs,
                                              CalibrationMethod method, double percentile, std::uint64_t seed);

/// The artifact input spec matching a float graph's input tensor and preprocessing.
artifact::InputSpecRecord input_spec(const graph::FloatGraph& graph);

/// Symmetric per-row quantization of demo embeddings: demos[k] holds length_k x dim floats
/// (row-major); each row gets scale = max|e| / 127 and q = round(e / scale).
/// @throws std::runtime_error naming the demo and frame if a row is zero or not finite.
artifact::ReferenceSet quantize_references(const std::vector<std::vector<float>>& demos, std::uint32_t dim);

}  // namespace rapl::exporting
