#include "shared/ot/sinkhorn_core.h"

#include <cmath>
#include <limits>

#include "shared/ot/sinkhorn_kernels.h"

namespace rapl::ot::detail {
namespace {

// One log-domain row update: f_i = eps log a - eps LSE_j((g_j - C_ij) / eps), which makes the
// rows of exp((f + g - C) / eps) sum to a exactly. Uses `row_max` and `row_sum` as workspace.
template <class Scalar>
void log_domain_row_update(ConstMatrixRef<Scalar> cost, VectorView<Scalar> f,
                           VectorView<Scalar> g, Scalar epsilon, VectorView<Scalar> row_max,
                           VectorView<Scalar> row_sum) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  const Scalar inv_eps = Scalar(1) / epsilon;
  row_max.setConstant(-std::numeric_limits<Scalar>::infinity());
  for (Eigen::Index j = 0; j < m; ++j) {
    row_max = row_max.cwiseMax((g(j) - cost.col(j).array()).matrix());
  }
  row_sum.setZero();
  for (Eigen::Index j = 0; j < m; ++j) {
    row_sum.array() += ((g(j) - cost.col(j).array() - row_max.array()) * inv_eps).exp();
  }
  const Scalar eps_log_a = epsilon * std::log(Scalar(1) / Scalar(n));
  f.array() = eps_log_a - row_max.array() - epsilon * row_sum.array().log();
}

// Log-sum-exp over column j of (f_i - C_ij) / eps, times eps.
template <class Scalar>
Scalar column_lse(ConstMatrixRef<Scalar> cost, VectorView<Scalar> f, Eigen::Index j,
                  Scalar epsilon) {
  const auto shifted = f.array() - cost.col(j).array();
  const Scalar mx = shifted.maxCoeff();
  return mx + epsilon * std::log(((shifted - mx) / epsilon).exp().sum());
}

template <class Scalar>
bool all_positive_finite(const VectorView<Scalar>& x) {
  return x.allFinite() && x.minCoeff() > Scalar(0);
}

}  // namespace

template <class Scalar>
void recompute_kernel(ConstMatrixRef<Scalar> cost, VectorView<Scalar> f, VectorView<Scalar> g,
                      Scalar epsilon, MatrixView<Scalar> kernel) {
  // The O(n m) part of every cold solve: a vectorised exp where the CPU allows (sinkhorn_kernels.h).
  best_ot_kernels<Scalar>().fill_kernel(cost.data(), cost.outerStride(), f.data(), g.data(),
                                         cost.rows(), cost.cols(), Scalar(1) / epsilon,
                                         kernel.data(), kernel.outerStride());
}

template <class Scalar>
void absorb_scalings(ConstMatrixRef<Scalar> cost, MatrixView<Scalar> kernel, VectorView<Scalar> f,
                     VectorView<Scalar> g, VectorView<Scalar> u, VectorView<Scalar> v,
                     Scalar epsilon) {
  f.array() += epsilon * u.array().log();
  g.array() += epsilon * v.array().log();
  u.setOnes();
  v.setOnes();
  recompute_kernel<Scalar>(cost, f, g, epsilon, kernel);
}

template <class Scalar>
void weighted_row_costs(ConstMatrixRef<Scalar> cost, ConstMatrixRef<Scalar> kernel,
                        VectorView<Scalar> v, VectorView<Scalar> w) {
  best_ot_kernels<Scalar>().weighted_row_costs(cost.data(), cost.outerStride(), kernel.data(),
                                                kernel.outerStride(), cost.rows(), cost.cols(),
                                                v.data(), w.data());
}

template <class Scalar>
SinkhornOutcome run_sinkhorn(ConstMatrixRef<Scalar> cost, MatrixView<Scalar> kernel,
                             VectorView<Scalar> f, VectorView<Scalar> g, VectorView<Scalar> u,
                             VectorView<Scalar> v, VectorView<Scalar> scratch_n,
                             VectorView<Scalar> scratch_m, const SinkhornParams& params,
                             bool kernel_valid) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  const Scalar eps = static_cast<Scalar>(params.epsilon);
  const Scalar a = Scalar(1) / Scalar(n);
  const Scalar b = Scalar(1) / Scalar(m);
  const Scalar eps_log_b = eps * std::log(b);
  const double tol = params.tolerance;
  const Scalar tau = absorption_bound<Scalar>();
  const OtKernels<Scalar>& k = best_ot_kernels<Scalar>();
  const auto kernel_times_v = [&] {  // u = K v
    k.matvec(kernel.data(), kernel.outerStride(), n, m, v.data(), u.data());
  };
  const auto kernel_transposed_times_u = [&] {  // scratch_m = K^T u
    k.matvec_transposed(kernel.data(), kernel.outerStride(), n, m, u.data(), scratch_m.data());
  };
  const Scalar inv_tau = Scalar(1) / tau;
  SinkhornOutcome out;
  bool log_domain = params.method == SinkhornMethod::kLogDomain;
  int consecutive_rescues = 0;

  if (log_domain) {
    // Keep the potentials only: fold any warm-start scalings in.
    f.array() += eps * u.array().log();
    g.array() += eps * v.array().log();
    u.setOnes();
    v.setOnes();
  } else if (!kernel_valid) {
    recompute_kernel<Scalar>(cost, f, g, eps, kernel);
  }

  for (int it = 1; it <= params.max_iterations; ++it) {
    out.iterations = it;
    if (log_domain) {
      log_domain_row_update<Scalar>(cost, f, g, eps, scratch_n, u);
      u.setOnes();
      double err = 0.0;
      for (Eigen::Index j = 0; j < m; ++j) {
        scratch_m(j) = column_lse<Scalar>(cost, f, j, eps);  // eps log sum_i exp((f_i-C_ij)/eps)
        err += std::abs(static_cast<double>(std::exp((g(j) + scratch_m(j)) / eps)) -
                        static_cast<double>(b));
      }
      out.marginal_error = err;
      if (!std::isfinite(err) || !f.allFinite()) {
        out.numerical_failure = true;
        break;
      }
      if (err <= tol) {
        out.converged = true;
        break;
      }
      g.array() = eps_log_b - scratch_m.array();
      continue;
    }

    // Row update: u = a / (K v).
    if (!k.row_scaling(kernel.data(), kernel.outerStride(), n, m, v.data(), a, u.data())) {
      // v is still valid: fold it into g and take an exact log-domain row step instead.
      g.array() += eps * v.array().log();
      v.setOnes();
      log_domain_row_update<Scalar>(cost, f, g, eps, scratch_n, u);
      u.setOnes();
      recompute_kernel<Scalar>(cost, f, g, eps, kernel);
      ++out.rescues;
      if (++consecutive_rescues >= 2) log_domain = true;
      if (!f.allFinite() || !g.allFinite()) {
        out.numerical_failure = true;
        break;
      }
      continue;  // a rescue counts as an iteration
    }

    // Column marginal of the plan diag(u) K diag(v): v .* (K^T u), and its L1 error.
    Scalar column_error = 0;
    if (!k.column_marginal(kernel.data(), kernel.outerStride(), n, m, u.data(), v.data(), b,
                           scratch_m.data(), &column_error)) {
      // u and v are valid: absorb them and fall back to a log-domain column step.
      f.array() += eps * u.array().log();
      g.array() += eps * v.array().log();
      u.setOnes();
      v.setOnes();
      for (Eigen::Index j = 0; j < m; ++j) g(j) = eps_log_b - column_lse<Scalar>(cost, f, j, eps);
      recompute_kernel<Scalar>(cost, f, g, eps, kernel);
      ++out.rescues;
      if (++consecutive_rescues >= 2) log_domain = true;
      if (!f.allFinite() || !g.allFinite()) {
        out.numerical_failure = true;
        break;
      }
      continue;
    }
    consecutive_rescues = 0;
    const double err = static_cast<double>(column_error);
    out.marginal_error = err;
    if (!std::isfinite(err)) {
      out.numerical_failure = true;
      break;
    }
    if (err <= tol) {
      out.converged = true;
      break;
    }
    v.array() = b / scratch_m.array();

    if (u.maxCoeff() > tau || u.minCoeff() < inv_tau || v.maxCoeff() > tau ||
        v.minCoeff() < inv_tau) {
      absorb_scalings<Scalar>(cost, kernel, f, g, u, v, eps);
    }
  }
  if (!out.converged && !out.numerical_failure) {
    // Out of iterations: finish with a row update so that the rows are exact, and report the
    // column error of the plan actually returned.
    if (log_domain) {
      log_domain_row_update<Scalar>(cost, f, g, eps, scratch_n, u);
      u.setOnes();
      double err = 0.0;
      for (Eigen::Index j = 0; j < m; ++j) {
        err += std::abs(static_cast<double>(
                            std::exp((g(j) + column_lse<Scalar>(cost, f, j, eps)) / eps)) -
                        static_cast<double>(b));
      }
      out.marginal_error = err;
    } else {
      kernel_times_v();
      if (all_positive_finite<Scalar>(u)) {
        u.array() = a / u.array();
        kernel_transposed_times_u();
        out.marginal_error =
            static_cast<double>((v.array() * scratch_m.array() - b).abs().sum());
      } else {
        g.array() += eps * v.array().log();
        v.setOnes();
        log_domain_row_update<Scalar>(cost, f, g, eps, scratch_n, u);
        u.setOnes();
        recompute_kernel<Scalar>(cost, f, g, eps, kernel);
        kernel_transposed_times_u();
        out.marginal_error = static_cast<double>((scratch_m.array() - b).abs().sum());
      }
    }
    if (!std::isfinite(out.marginal_error) || !u.allFinite()) out.numerical_failure = true;
  }
  if (log_domain) {
    // Leave a consistent scaling-form state: K from the potentials, unit scalings.
    u.setOnes();
    v.setOnes();
    recompute_kernel<Scalar>(cost, f, g, eps, kernel);
  }
  return out;
}

#define RAPL_OT_INSTANTIATE(S)                                                                 \
  template void recompute_kernel<S>(ConstMatrixRef<S>, VectorView<S>, VectorView<S>, S,        \
                                    MatrixView<S>);                                            \
  template void absorb_scalings<S>(ConstMatrixRef<S>, MatrixView<S>, VectorView<S>,            \
                                   VectorView<S>, VectorView<S>, VectorView<S>, S);            \
  template void weighted_row_costs<S>(ConstMatrixRef<S>, ConstMatrixRef<S>, VectorView<S>,     \
                                      VectorView<S>);                                          \
  template SinkhornOutcome run_sinkhorn<S>(ConstMatrixRef<S>, MatrixView<S>, VectorView<S>,    \
                                           VectorView<S>, VectorView<S>, VectorView<S>,        \
                                           VectorView<S>, VectorView<S>,                       \
                                           const SinkhornParams&, bool);
RAPL_OT_INSTANTIATE(float)
RAPL_OT_INSTANTIATE(double)
#undef RAPL_OT_INSTANTIATE

}  // namespace rapl::ot::detail
