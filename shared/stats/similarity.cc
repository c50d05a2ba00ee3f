#include "shared/stats/similarity.h"

#include <cmath>
#include <limits>

namespace rapl::stats {
namespace {

template <class A, class B>
double cosine(std::span<const A> a, std::span<const B> b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::quiet_NaN();
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double x = a[i], y = b[i];
    ab += x * y;
    aa += x * x;
    bb += y * y;
  }
  if (aa > 0 && bb > 0) return ab / std::sqrt(aa * bb);
  return aa == bb ? 1.0 : 0.0;
}

}  // namespace

double cosine_similarity(std::span<const float> a, std::span<const float> b) { return cosine(a, b); }
double cosine_similarity(std::span<const float> a, std::span<const double> b) { return cosine(a, b); }

}  // namespace rapl::stats
