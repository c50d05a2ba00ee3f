#pragma once
/// @file
/// Cosine cost between two embedding sequences: C_ij = 1 - <x_i, y_j> / (|x_i| |y_j|), clamped to
/// [0, 2]. An embedding whose Euclidean norm is below zero_norm_threshold<Scalar>() has no
/// direction, so its cosine is undefined: such input is refused with OtStatus::kZeroVector instead
/// of producing NaN. NaN or infinite entries, or a norm that overflows (|x| > ~1e154 in double,
/// ~1e19 in float), give OtStatus::kNonFiniteInput.
///
/// Usage:
///   rapl::ot::Matrix<double> cost;
///   if (rapl::ot::cosine_cost<double>(X, Y, &cost) != rapl::ot::OtStatus::kOk) { ... }
#include "shared/ot/ot_status.h"
#include "shared/ot/ot_types.h"

namespace rapl::ot {

/// Norm below which an embedding counts as the zero vector: 1e-30 for double, 1e-18 for float
/// (both far above the range where the squared norm underflows).
template <class Scalar>
constexpr Scalar zero_norm_threshold() {
  return sizeof(Scalar) >= sizeof(double) ? Scalar(1e-30) : Scalar(1e-18);
}

/// Checks one embedding sequence: non-empty, finite entries, no zero rows.
/// @return kEmptyInput, kNonFiniteInput, kZeroVector or kOk.
template <class Scalar>
OtStatus validate_embeddings(ConstMatrixRef<Scalar> x);

/// Writes x with every row scaled to unit Euclidean norm into `unit_rows` (resized to x's shape).
/// `norms` is workspace for the row norms (resized to x.rows(); pass the same vector again to
/// avoid allocating).
/// @return the status of validate_embeddings(x); `unit_rows` is untouched unless kOk.
template <class Scalar>
OtStatus normalize_rows(ConstMatrixRef<Scalar> x, Matrix<Scalar>* unit_rows,
                        Vector<Scalar>* norms);
/// As above with a temporary workspace.
template <class Scalar>
OtStatus normalize_rows(ConstMatrixRef<Scalar> x, Matrix<Scalar>* unit_rows);

/// Cosine cost matrix (n x m) between x (n x d) and y (m x d), each entry in [0, 2].
/// @return kOk, or kDimensionMismatch (different d) or any status of validate_embeddings;
///         `cost` is untouched unless kOk.
template <class Scalar>
OtStatus cosine_cost(ConstMatrixRef<Scalar> x, ConstMatrixRef<Scalar> y, Matrix<Scalar>* cost);

/// Cosine cost from rows that are already unit-norm (no checks): C = clamp(1 - xn yn^T, 0, 2).
template <class Scalar>
void cosine_cost_of_unit_rows(ConstMatrixRef<Scalar> x_unit, ConstMatrixRef<Scalar> y_unit,
                              Matrix<Scalar>* cost);

}  // namespace rapl::ot
