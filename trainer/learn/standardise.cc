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
  return {rows.mean(0), 1.0 / (rows.std(0) + 1e-6)};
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
