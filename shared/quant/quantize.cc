#include "shared/quant/quantize.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rapl::quant {

AffineParams choose_activation_params_ref(float range_min, float range_max) {
  const double rmin = std::min(0.0, static_cast<double>(range_min));
  const double rmax = std::max(0.0, static_cast<double>(range_max));
  AffineParams p;
  if (rmin == rmax) return p;
  const double qmin = kInt8Min;
  const double qmax = kInt8Max;
  const double scale = (rmax - rmin) / (qmax - qmin);
  const double zp_from_min = qmin - rmin / scale;
  const double zp_from_max = qmax - rmax / scale;
  const double err_min = std::abs(qmin) + std::abs(rmin / scale);
  const double err_max = std::abs(qmax) + std::abs(rmax / scale);
  const double zp_real = err_min < err_max ? zp_from_min : zp_from_max;
  double nudged;
  if (zp_real < qmin) {
    nudged = qmin;
  } else if (zp_real > qmax) {
    nudged = qmax;
  } else {
    nudged = std::round(zp_real);
  }
  p.scale = static_cast<float>(scale);
  p.zero_point = static_cast<std::int32_t>(nudged);
  return p;
}

std::int8_t quantize_value_ref(float real, const AffineParams& p) {
  const double q = std::round(static_cast<double>(real) / static_cast<double>(p.scale)) + p.zero_point;
  return static_cast<std::int8_t>(std::clamp(q, static_cast<double>(kInt8Min), static_cast<double>(kInt8Max)));
}

std::int8_t quantize_weight_ref(float w, float scale) {
  const double q = std::round(static_cast<double>(w) / static_cast<double>(scale));
  return static_cast<std::int8_t>(std::clamp(q, static_cast<double>(-kWeightMax), static_cast<double>(kWeightMax)));
}

void quantize_weights_per_channel_ref(std::span<const float> weights, std::span<std::int8_t> out,
                                      std::span<float> scales) {
  const std::size_t channels = scales.size();
  const std::size_t per_channel = weights.size() / channels;
  for (std::size_t c = 0; c < channels; ++c) {
    const std::span<const float> w = weights.subspan(c * per_channel, per_channel);
    float max_abs = 0.0f;
    for (float v : w) max_abs = std::max(max_abs, std::abs(v));
    const float scale = max_abs > 0.0f ? max_abs / static_cast<float>(kWeightMax) : 1.0f;
    scales[c] = scale;
    for (std::size_t i = 0; i < per_channel; ++i) out[c * per_channel + i] = quantize_weight_ref(w[i], scale);
  }
}

void quantize_bias_ref(std::span<const float> bias, float input_scale,
                       std::span<const float> weight_scales, std::span<std::int32_t> out) {
  for (std::size_t c = 0; c < bias.size(); ++c) {
    const double s = static_cast<double>(input_scale) * static_cast<double>(weight_scales[c]);
    const double q = std::round(static_cast<double>(bias[c]) / s);
    out[c] = static_cast<std::int32_t>(std::clamp(q, static_cast<double>(std::numeric_limits<std::int32_t>::min()),
                                                  static_cast<double>(std::numeric_limits<std::int32_t>::max())));
  }
}

}  // namespace rapl::quant
