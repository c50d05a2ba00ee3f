#include "shared/ot/cosine_cost.h"

#include <cmath>

namespace rapl::ot {

namespace {

// Validates x and writes its row norms. Column-wise passes only (x is column-major): a sum of
// x - x is 0 exactly when every entry is finite.
template <class Scalar>
OtStatus row_norms(ConstMatrixRef<Scalar> x, Vector<Scalar>* norms) {
  if (x.rows() == 0 || x.cols() == 0) return OtStatus::kEmptyInput;
  if (!std::isfinite((x.array() - x.array()).sum())) return OtStatus::kNonFiniteInput;
  *norms = x.array().square().rowwise().sum().sqrt().matrix();
  if (!std::isfinite(norms->sum())) return OtStatus::kNonFiniteInput;  // |x|^2 overflows
  if (norms->minCoeff() < zero_norm_threshold<Scalar>()) return OtStatus::kZeroVector;
  return OtStatus::kOk;
}

}  // namespace

template <class Scalar>
OtStatus validate_embeddings(ConstMatrixRef<Scalar> x) {
  Vector<Scalar> norms;
  return row_norms<Scalar>(x, &norms);
}

template <class Scalar>
OtStatus normalize_rows(ConstMatrixRef<Scalar> x, Matrix<Scalar>* unit_rows,
                        Vector<Scalar>* norms) {
  const OtStatus status = row_norms<Scalar>(x, norms);
  if (status != OtStatus::kOk) return status;
  unit_rows->resize(x.rows(), x.cols());
  unit_rows->array() = x.array().colwise() / norms->array();
  return OtStatus::kOk;
}

template <class Scalar>
OtStatus normalize_rows(ConstMatrixRef<Scalar> x, Matrix<Scalar>* unit_rows) {
  Vector<Scalar> norms;
  return normalize_rows<Scalar>(x, unit_rows, &norms);
}

template <class Scalar>
void cosine_cost_of_unit_rows(ConstMatrixRef<Scalar> x_unit, ConstMatrixRef<Scalar> y_unit,
                              Matrix<Scalar>* cost) {
  cost->resize(x_unit.rows(), y_unit.rows());
  cost->noalias() = x_unit * y_unit.transpose();
  *cost = (Scalar(1) - cost->array()).cwiseMax(Scalar(0)).cwiseMin(Scalar(2)).matrix();
}

template <class Scalar>
OtStatus cosine_cost(ConstMatrixRef<Scalar> x, ConstMatrixRef<Scalar> y, Matrix<Scalar>* cost) {
  if (x.rows() == 0 || y.rows() == 0 || x.cols() == 0 || y.cols() == 0) {
    return OtStatus::kEmptyInput;
  }
  if (x.cols() != y.cols()) return OtStatus::kDimensionMismatch;
  Matrix<Scalar> xn, yn;
  OtStatus status = normalize_rows<Scalar>(x, &xn);
  if (status != OtStatus::kOk) return status;
  status = normalize_rows<Scalar>(y, &yn);
  if (status != OtStatus::kOk) return status;
  cosine_cost_of_unit_rows<Scalar>(xn, yn, cost);
  return OtStatus::kOk;
}

#define RAPL_OT_INSTANTIATE(S)                                                          \
  template OtStatus validate_embeddings<S>(ConstMatrixRef<S>);                          \
  template OtStatus normalize_rows<S>(ConstMatrixRef<S>, Matrix<S>*);                   \
  template OtStatus normalize_rows<S>(ConstMatrixRef<S>, Matrix<S>*, Vector<S>*);       \
  template void cosine_cost_of_unit_rows<S>(ConstMatrixRef<S>, ConstMatrixRef<S>, Matrix<S>*); \
  template OtStatus cosine_cost<S>(ConstMatrixRef<S>, ConstMatrixRef<S>, Matrix<S>*);
RAPL_OT_INSTANTIATE(float)
RAPL_OT_INSTANTIATE(double)
#undef RAPL_OT_INSTANTIATE

}  // namespace rapl::ot
