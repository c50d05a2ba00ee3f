#include "shared/ot/sinkhorn.h"

#include <algorithm>
#include <cmath>

#include "shared/ot/cosine_cost.h"
#include "shared/ot/sinkhorn_core.h"
#include "shared/ot/sinkhorn_kernels.h"

namespace rapl::ot {

OtStatus validate_params(const SinkhornParams& params) {
  if (!(params.epsilon > 0.0) || !std::isfinite(params.epsilon)) return OtStatus::kInvalidParameter;
  if (params.max_iterations < 1) return OtStatus::kInvalidParameter;
  if (!(params.tolerance >= 0.0) || !std::isfinite(params.tolerance)) {
    return OtStatus::kInvalidParameter;
  }
  return OtStatus::kOk;
}

namespace {

template <class Scalar>
OtStatus fail(SinkhornResult<Scalar>* result, OtStatus status) {
  *result = SinkhornResult<Scalar>{};
  result->status = status;
  return status;
}

}  // namespace

template <class Scalar>
SinkhornSolver<Scalar>::SinkhornSolver(const SinkhornParams& params) : params_(params) {}

template <class Scalar>
OtStatus SinkhornSolver<Scalar>::solve(ConstMatrixRef<Scalar> x, ConstMatrixRef<Scalar> y,
                                       SinkhornResult<Scalar>* result) {
  if (validate_params(params_) != OtStatus::kOk) return fail(result, OtStatus::kInvalidParameter);
  if (x.rows() == 0 || y.rows() == 0 || x.cols() == 0 || y.cols() == 0) {
    return fail(result, OtStatus::kEmptyInput);
  }
  if (x.cols() != y.cols()) return fail(result, OtStatus::kDimensionMismatch);
  // scratch_n_ / scratch_m_ hold the row norms here (run() reuses them at the same sizes).
  OtStatus status = normalize_rows<Scalar>(x, &x_unit_, &scratch_n_);
  if (status != OtStatus::kOk) return fail(result, status);
  status = normalize_rows<Scalar>(y, &y_unit_, &scratch_m_);
  if (status != OtStatus::kOk) return fail(result, status);
  cosine_cost_of_unit_rows<Scalar>(x_unit_, y_unit_, &cost_);
  return run(cost_, /*warm=*/false, result);
}

template <class Scalar>
OtStatus SinkhornSolver<Scalar>::solve_cost(ConstMatrixRef<Scalar> cost,
                                            SinkhornResult<Scalar>* result) {
  if (validate_params(params_) != OtStatus::kOk) return fail(result, OtStatus::kInvalidParameter);
  if (cost.rows() == 0 || cost.cols() == 0) return fail(result, OtStatus::kEmptyInput);
  // Finiteness is checked by the cold start, in the same pass over the cost.
  return run(cost, /*warm=*/false, result);
}

template <class Scalar>
OtStatus SinkhornSolver<Scalar>::solve_cost_warm(ConstMatrixRef<Scalar> cost,
                                                 const Vector<Scalar>& row_potential,
                                                 const Vector<Scalar>& col_potential,
                                                 SinkhornResult<Scalar>* result) {
  if (validate_params(params_) != OtStatus::kOk) return fail(result, OtStatus::kInvalidParameter);
  if (cost.rows() == 0 || cost.cols() == 0) return fail(result, OtStatus::kEmptyInput);
  if (row_potential.size() != cost.rows() || col_potential.size() != cost.cols()) {
    return fail(result, OtStatus::kDimensionMismatch);
  }
  if (!cost.allFinite() || !row_potential.allFinite() || !col_potential.allFinite()) {
    return fail(result, OtStatus::kNonFiniteInput);
  }
  f_ = row_potential;
  g_ = col_potential;
  return run(cost, /*warm=*/true, result);
}

template <class Scalar>
OtStatus SinkhornSolver<Scalar>::run(ConstMatrixRef<Scalar> cost, bool warm,
                                     SinkhornResult<Scalar>* result) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  const Scalar eps = static_cast<Scalar>(params_.epsilon);
  kernel_.resize(n, m);
  u_.setOnes(n);
  v_.setOnes(m);
  scratch_n_.resize(n);
  scratch_m_.resize(m);
  const detail::OtKernels<Scalar>& loops = detail::best_ot_kernels<Scalar>();
  const auto cold_start = [&] {
    // f_i = min_j C_ij, g_j = min_i (C_ij - f_i), so f_i + g_j <= C_ij with equality somewhere
    // in every column; the kernel's entries are then <= 1 and no column is all zero.
    f_.resize(n);
    g_.resize(m);
    u_.setOnes();
    v_.setOnes();
    return loops.cold_start_potentials(cost.data(), cost.outerStride(), n, m, f_.data(),
                                       g_.data());
  };
  if (!warm && !cold_start()) return fail(result, OtStatus::kNonFiniteInput);

  // Epsilon scaling (cold starts only) is a fallback: plain Sinkhorn first gets a tenth of the
  // budget (at least 20 iterations), which is enough for most problems; if it has not converged
  // by then, restart with coarse-to-fine stages eps * 2^k warm-starting the final solve.
  int stages = 0;
  if (params_.epsilon_scaling && !warm) {
    const double range = static_cast<double>(cost.maxCoeff() - cost.minCoeff());
    while (stages < 30 && params_.epsilon * std::ldexp(1.0, stages) < range) ++stages;
  }
  int used = 0;
  bool truncated = false;
  bool done = false;
  detail::SinkhornOutcome outcome;
  if (stages > 0) {
    SinkhornParams first = params_;
    first.max_iterations =
        std::min(params_.max_iterations, std::max(20, params_.max_iterations / 10));
    outcome = detail::run_sinkhorn<Scalar>(cost, kernel_, f_, g_, u_, v_, scratch_n_, scratch_m_,
                                           first, /*kernel_valid=*/false);
    if (outcome.numerical_failure) return fail(result, OtStatus::kNumericalFailure);
    used = outcome.iterations;
    done = outcome.converged || used >= params_.max_iterations;
    if (!done) cold_start();
  }
  if (!done) {
    // Each stage may use at most half the remaining budget spread over the stages, so that the
    // final solve keeps at least half of it. If the budget runs out before the last stage, the
    // schedule is truncated and the result is reported as not converged (a plan that meets the
    // marginal tolerance at eps from far-off potentials need not be the entropic optimum).
    const int remaining = params_.max_iterations - used;
    const int stage_cap = std::max(1, remaining / (2 * std::max(1, stages)));
    for (int k = stages; k >= 1; --k) {
      SinkhornParams stage = params_;
      stage.epsilon = params_.epsilon * std::ldexp(1.0, k);
      stage.tolerance = std::max(params_.tolerance, 1e-6);
      stage.max_iterations = std::min(stage_cap, params_.max_iterations - used - 1);
      if (stage.max_iterations < 1) {
        truncated = true;
        break;
      }
      const detail::SinkhornOutcome o = detail::run_sinkhorn<Scalar>(
          cost, kernel_, f_, g_, u_, v_, scratch_n_, scratch_m_, stage, /*kernel_valid=*/false);
      if (o.numerical_failure) return fail(result, OtStatus::kNumericalFailure);
      used += o.iterations;
      // Fold the scalings into the potentials for the next stage's kernel.
      f_.array() += static_cast<Scalar>(stage.epsilon) * u_.array().log();
      g_.array() += static_cast<Scalar>(stage.epsilon) * v_.array().log();
      u_.setOnes();
      v_.setOnes();
    }
    SinkhornParams final_stage = params_;
    final_stage.max_iterations = std::max(1, params_.max_iterations - used);
    outcome = detail::run_sinkhorn<Scalar>(cost, kernel_, f_, g_, u_, v_, scratch_n_, scratch_m_,
                                           final_stage, /*kernel_valid=*/false);
    if (outcome.numerical_failure) return fail(result, OtStatus::kNumericalFailure);
    outcome.iterations += used;
    if (truncated) outcome.converged = false;
  }

  result->status = OtStatus::kOk;
  result->iterations = outcome.iterations;
  result->converged = outcome.converged;
  result->marginal_error = outcome.marginal_error;
  // One column-major pass builds the plan and the per-row costs sum_j C_ij P_ij.
  result->plan.resize(n, m);
  const Scalar mass = loops.plan_and_row_costs(cost.data(), cost.outerStride(), kernel_.data(), kernel_.outerStride(),
                           n, m, u_.data(), v_.data(), result->plan.data(), result->plan.outerStride(),
                           scratch_n_.data());
  result->total_cost = scratch_n_.sum();
  result->row_reward = -Scalar(n) * scratch_n_;
  result->row_potential = f_.array() + eps * u_.array().log();
  result->col_potential = g_.array() + eps * v_.array().log();
  if (!std::isfinite(mass)) return fail(result, OtStatus::kNumericalFailure);
  return OtStatus::kOk;
}

template <class Scalar>
SinkhornResult<Scalar> solve_entropic_ot(ConstMatrixRef<Scalar> x, ConstMatrixRef<Scalar> y,
                                         const SinkhornParams& params) {
  SinkhornSolver<Scalar> solver(params);
  SinkhornResult<Scalar> result;
  solver.solve(x, y, &result);
  return result;
}

template <class Scalar>
OtStatus solve_entropic_ot_batch(std::span<const Matrix<Scalar>> xs,
                                 std::span<const Matrix<Scalar>> ys, const SinkhornParams& params,
                                 std::vector<SinkhornResult<Scalar>>* results) {
  results->clear();
  if (validate_params(params) != OtStatus::kOk) return OtStatus::kInvalidParameter;
  if (xs.size() != ys.size()) return OtStatus::kDimensionMismatch;
  results->resize(xs.size());
  SinkhornSolver<Scalar> solver(params);
  for (std::size_t k = 0; k < xs.size(); ++k) solver.solve(xs[k], ys[k], &(*results)[k]);
  return OtStatus::kOk;
}

template <class Scalar>
ClosestReferenceResult<Scalar> solve_against_closest_reference(
    ConstMatrixRef<Scalar> x, std::span<const Matrix<Scalar>> references,
    const SinkhornParams& params) {
  ClosestReferenceResult<Scalar> out;
  if (references.empty()) {
    out.status = OtStatus::kEmptyInput;
    return out;
  }
  SinkhornSolver<Scalar> solver(params);
  SinkhornResult<Scalar> result;
  for (std::size_t k = 0; k < references.size(); ++k) {
    const OtStatus status = solver.solve(x, references[k], &result);
    if (status != OtStatus::kOk) {
      out = ClosestReferenceResult<Scalar>{};
      out.status = status;
      return out;
    }
    out.total_costs.push_back(result.total_cost);
    if (out.reference_index < 0 || result.total_cost < out.best.total_cost) {
      out.reference_index = static_cast<int>(k);
      out.best = result;
    }
  }
  out.status = OtStatus::kOk;
  return out;
}

#define RAPL_OT_INSTANTIATE(S)                                                                 \
  template class SinkhornSolver<S>;                                                            \
  template SinkhornResult<S> solve_entropic_ot<S>(ConstMatrixRef<S>, ConstMatrixRef<S>,        \
                                                  const SinkhornParams&);                      \
  template OtStatus solve_entropic_ot_batch<S>(std::span<const Matrix<S>>,                     \
                                               std::span<const Matrix<S>>,                     \
                                               const SinkhornParams&,                          \
                                               std::vector<SinkhornResult<S>>*);               \
  template ClosestReferenceResult<S> solve_against_closest_reference<S>(                       \
      ConstMatrixRef<S>, std::span<const Matrix<S>>, const SinkhornParams&);
RAPL_OT_INSTANTIATE(float)
RAPL_OT_INSTANTIATE(double)
#undef RAPL_OT_INSTANTIATE

}  // namespace rapl::ot
