#pragma once
/// @file
/// Quantization of weights, activations and biases by the conventions of ARCHITECTURE.md §5:
/// weights int8 symmetric in [-127, 127] with one scale per output channel; activations int8
/// asymmetric per tensor with the zero point nudged so that 0.0 is exactly representable; bias
/// int32 with scale s_in * s_w[c]. Scalar references, used by the trainer's export and the tests.
///
/// Usage:
///   auto act = rapl::quant::choose_activation_params_ref(range_min, range_max);
///   std::vector<int8_t> q(w.size()); std::vector<float> s(cout);
///   rapl::quant::quantize_weights_per_channel_ref(w, cout, q, s);   // w is [cout][...]
///   rapl::quant::quantize_bias_ref(bias, act_in.scale, s, bias_q);
#include <cstdint>
#include <span>

namespace rapl::quant {

/// Lowest and highest int8 activation values.
inline constexpr std::int32_t kInt8Min = -128;
inline constexpr std::int32_t kInt8Max = 127;
/// Symmetric weight range.
inline constexpr std::int32_t kWeightMax = 127;

/// Affine parameters of an int8 tensor: real = scale * (q - zero_point).
struct AffineParams {
  float scale = 1.0f;           ///< real units per step, > 0
  std::int32_t zero_point = 0;  ///< in [-128, 127]
};

/// TFLite ChooseQuantizationParams for int8: the range is widened to contain 0, scale =
/// (max - min) / 255, and the zero point (the real-valued one that maps min to -128 or max to
/// 127, whichever has the smaller rounding error) is rounded and clamped to [-128, 127] so that
/// 0.0 quantizes exactly. A degenerate range (min == max == 0) gives scale 1, zero point 0.
/// @pre range_min <= range_max, both finite.
AffineParams choose_activation_params_ref(float range_min, float range_max);

/// round(real / scale) + zero_point, ties away from zero, saturated to [-128, 127].
std::int8_t quantize_value_ref(float real, const AffineParams& p);
/// scale * (q - zero_point).
inline float dequantize_value_ref(std::int8_t q, const AffineParams& p) {
  return p.scale * static_cast<float>(static_cast<std::int32_t>(q) - p.zero_point);
}

/// One weight at a symmetric scale: round(w / scale) (in double, ties away from zero) clamped to
/// [-127, 127]. @pre scale > 0.
std::int8_t quantize_weight_ref(float w, float scale);

/// Symmetric per-channel quantization of weights laid out with the output channel first
/// (weights.size() == scales.size() * per_channel). scale[c] = max|w_c| / 127 (1 for an all-zero
/// channel), q = round(w / scale[c]) clamped to [-127, 127].
/// @pre out.size() == weights.size(), weights.size() % scales.size() == 0, scales non-empty.
void quantize_weights_per_channel_ref(std::span<const float> weights, std::span<std::int8_t> out,
                                      std::span<float> scales);

/// q[c] = round(bias[c] / (input_scale * weight_scales[c])), saturated to int32.
/// @pre bias, weight_scales and out have the same size; input_scale > 0.
void quantize_bias_ref(std::span<const float> bias, float input_scale,
                       std::span<const float> weight_scales, std::span<std::int32_t> out);

}  // namespace rapl::quant
