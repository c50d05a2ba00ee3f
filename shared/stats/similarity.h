#pragma once
/// @file
/// Cosine similarity of two vectors, accumulated in double (int8-vs-float embedding checks of the
/// export and of `rapl-runtime check`).
///
/// Usage:
///   double c = rapl::stats::cosine_similarity(std::span<const float>(a), std::span<const float>(b));
#include <span>

namespace rapl::stats {

/// <a, b> / (|a| |b|) in [-1, 1]. Both zero: 1 (the same vector); one zero: 0; different
/// lengths: NaN.
double cosine_similarity(std::span<const float> a, std::span<const float> b);
double cosine_similarity(std::span<const float> a, std::span<const double> b);

}  // namespace rapl::stats
