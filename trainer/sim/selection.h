#pragma once
/// @file
/// Choosing which simulated candidates a dataset keeps.
#include <cstddef>
#include <vector>

namespace rapl::sim {

/// Indices (ascending) of `n` candidates whose returns spread evenly over the candidates'
/// return range: for k = 0..n-1 the unused candidate nearest to lo + (k + 0.5)(hi - lo)/n.
/// This makes the kept set's return distribution roughly uniform (the paper's footnote).
/// @pre n <= returns.size()
std::vector<std::size_t> select_uniform(const std::vector<double>& returns, std::size_t n);

/// Indices (ascending) of the `n` highest returns (ties: lower index first).
std::vector<std::size_t> select_top(const std::vector<double>& returns, std::size_t n);

/// Marks `count` of the episodes as held out, spread evenly over their return ranking, so the
/// held-out set covers good and bad behaviour alike. @pre count <= returns.size()
std::vector<bool> spread_heldout(const std::vector<double>& returns, std::size_t count);

/// How evenly returns spread over their range: `bins` equal-width bins over [min, max], the
/// largest bin's share (uniform: 1 / bins) and the Kolmogorov-Smirnov distance between the
/// returns and the uniform distribution on [min, max] (0: perfectly even; what `rapl data check`
/// prints, since the recorders aim for a roughly uniform spread).
struct ReturnSpread {
  double min = 0, max = 0;
  std::vector<int> counts;   ///< per bin, lowest returns first; the maximum falls in the last
  double largest_share = 0;  ///< max(counts) / n
  double ks_distance = 0;    ///< sup |F_n(x) - (x - min) / (max - min)|
};

/// @throws std::invalid_argument for no returns, bins < 1 or a non-finite return. All equal
/// returns: every count in the first bin, largest_share 1, ks_distance 1.
ReturnSpread return_spread(const std::vector<double>& returns, int bins = 10);

}  // namespace rapl::sim
