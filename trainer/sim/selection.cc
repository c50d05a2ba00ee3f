#include "trainer/sim/selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rapl::sim {

std::vector<std::size_t> select_uniform(const std::vector<double>& returns, std::size_t n) {
  if (n > returns.size()) throw std::invalid_argument("select_uniform: n exceeds the candidates");
  if (n == 0) return {};
  const auto [lo_it, hi_it] = std::minmax_element(returns.begin(), returns.end());
  const double lo = *lo_it, hi = *hi_it;
  std::vector<bool> used(returns.size(), false);
  std::vector<std::size_t> chosen;
  chosen.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double target =
        lo + (static_cast<double>(k) + 0.5) * (hi - lo) / static_cast<double>(n);
    std::size_t best = returns.size();
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < returns.size(); ++i) {
      if (used[i]) continue;
      const double d = std::abs(returns[i] - target);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    used[best] = true;
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<std::size_t> select_top(const std::vector<double>& returns, std::size_t n) {
  if (n > returns.size()) throw std::invalid_argument("select_top: n exceeds the candidates");
  std::vector<std::size_t> order(returns.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return returns[a] > returns[b]; });
  order.resize(n);
  std::sort(order.begin(), order.end());
  return order;
}

std::vector<bool> spread_heldout(const std::vector<double>& returns, std::size_t count) {
  const std::size_t n = returns.size();
  if (count > n) throw std::invalid_argument("spread_heldout: more held out than episodes");
  std::vector<std::size_t> by_return(n);
  std::iota(by_return.begin(), by_return.end(), 0);
  std::stable_sort(by_return.begin(), by_return.end(),
                   [&](std::size_t a, std::size_t b) { return returns[a] < returns[b]; });
  std::vector<bool> heldout(n, false);
  for (std::size_t j = 0; j < count; ++j) {
    const auto k = static_cast<std::size_t>((static_cast<double>(j) + 0.5) *
                                            static_cast<double>(n) / static_cast<double>(count));
    heldout[by_return[std::min(k, n - 1)]] = true;
  }
  return heldout;
}

ReturnSpread return_spread(const std::vector<double>& returns, int bins) {
  if (returns.empty()) throw std::invalid_argument("return_spread: no returns");
  if (bins < 1) throw std::invalid_argument("return_spread: bins must be >= 1");
  for (double r : returns)
    if (!std::isfinite(r)) throw std::invalid_argument("return_spread: a return is not finite");
  std::vector<double> sorted = returns;
  std::sort(sorted.begin(), sorted.end());
  ReturnSpread s;
  s.min = sorted.front();
  s.max = sorted.back();
  s.counts.assign(static_cast<std::size_t>(bins), 0);
  const double n = static_cast<double>(sorted.size()), span = s.max - s.min;
  if (!(span > 0)) {
    s.counts[0] = static_cast<int>(sorted.size());
    s.largest_share = s.ks_distance = 1.0;
    return s;
  }
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double u = (sorted[i] - s.min) / span;
    ++s.counts[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>(u * bins)))];
    const double below = static_cast<double>(i) / n, upto = static_cast<double>(i + 1) / n;
    s.ks_distance = std::max({s.ks_distance, std::abs(upto - u), std::abs(u - below)});
  }
  s.largest_share = *std::max_element(s.counts.begin(), s.counts.end()) / n;
  return s;
}

}  // namespace rapl::sim
