#include "trainer/learn/standardise.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <tuple>

namespace rapl::learn {

Standardisation fit_standardisation(const torch::Tensor& rows) {
  if (rows.dim() != 2 || rows.size(0) < 2 || rows.size(1) < 1)
    throw std::invalid_argument("standardisation needs N x F rows with N >= 2 frames, got shape " +
                                c10::str(rows.sizes()));
  // A column whose deviation is under 1 % of the median column's is (nearly) dead: a ReLU channel
  // that fires on a handful of training frames. Dividing by its own deviation would scale it by up
  // to 1e6, so that a trace of it on another frame swamps the embedding (and the int8 export, whose
  // per-row weight scale it would set). Such columns are scaled as if their deviation were the
  // floor; every other column keeps 1 / (std + 1e-6) exactly.
  const torch::Tensor sd = rows.std(0);
  const torch::Tensor floor = 0.01 * sd.median();
  return {rows.mean(0), 1.0 / (torch::maximum(sd, floor) + 1e-6)};
}

LinearMap pca_projection(const torch::Tensor& z, long dim) {
  if (z.dim() != 2 || dim < 1 || dim > std::min(z.size(0), z.size(1)))
    throw std::invalid_argument("PCA projection to " + std::to_string(dim) + " dimensions of rows of shape " +
                                c10::str(z.sizes()) + ": need N x F rows and 1 <= dim <= min(N, F)");
  const torch::Tensor centre = z.mean(0);
  const auto svd = torch::linalg::svd(z - centre, false, c10::nullopt);
  const torch::Tensor w = std::get<2>(svd).narrow(0, 0, dim).clone();
  return {w, -w.matmul(centre)};
}

}  // namespace rapl::learn
