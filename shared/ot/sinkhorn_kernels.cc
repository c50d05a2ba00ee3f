// Run-time choice of the Sinkhorn loops, and the scalar reference table (plain loops, glibc exp).
#include "shared/ot/sinkhorn_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace rapl::ot::detail {
namespace {

template <class Scalar>
void scalar_fill_kernel(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* f,
                        const Scalar* g, std::ptrdiff_t n, std::ptrdiff_t m, Scalar inv_eps,
                        Scalar* kernel, std::ptrdiff_t ld_kernel) {
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      kernel[j * ld_kernel + i] = std::exp((f[i] + g[j] - cost[j * ld_cost + i]) * inv_eps);
    }
  }
}

template <class Scalar>
void scalar_matvec(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n, std::ptrdiff_t m,
                   const Scalar* v, Scalar* out) {
  for (std::ptrdiff_t i = 0; i < n; ++i) out[i] = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    for (std::ptrdiff_t i = 0; i < n; ++i) out[i] += kernel[j * ld + i] * v[j];
  }
}

template <class Scalar>
void scalar_matvec_transposed(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n,
                              std::ptrdiff_t m, const Scalar* u, Scalar* out) {
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    Scalar s = 0;
    for (std::ptrdiff_t i = 0; i < n; ++i) s += kernel[j * ld + i] * u[i];
    out[j] = s;
  }
}

template <class Scalar>
void scalar_weighted_row_costs(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                               std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                               const Scalar* v, Scalar* w) {
  for (std::ptrdiff_t i = 0; i < n; ++i) w[i] = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      w[i] += cost[j * ld_cost + i] * kernel[j * ld_kernel + i] * v[j];
    }
  }
}

template <class Scalar>
bool scalar_cold_start_potentials(const Scalar* cost, std::ptrdiff_t ld, std::ptrdiff_t n,
                                  std::ptrdiff_t m, Scalar* f, Scalar* g) {
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f[i] = cost[i];
    for (std::ptrdiff_t j = 0; j < m; ++j) {
      if (!std::isfinite(cost[j * ld + i])) return false;
      f[i] = std::min(f[i], cost[j * ld + i]);
    }
  }
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    g[j] = cost[j * ld] - f[0];
    for (std::ptrdiff_t i = 1; i < n; ++i) g[j] = std::min(g[j], cost[j * ld + i] - f[i]);
  }
  return true;
}

template <class Scalar>
Scalar scalar_plan_and_row_costs(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                               std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                               const Scalar* u, const Scalar* v, Scalar* plan,
                               std::ptrdiff_t ld_plan, Scalar* w) {
  for (std::ptrdiff_t i = 0; i < n; ++i) w[i] = 0;
  Scalar mass = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const Scalar p = u[i] * kernel[j * ld_kernel + i] * v[j];
      plan[j * ld_plan + i] = p;
      mass += p;
      w[i] += cost[j * ld_cost + i] * p;
    }
  }
  return mass;
}

template <class Scalar>
bool scalar_row_scaling(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n,
                        std::ptrdiff_t m, const Scalar* v, Scalar a, Scalar* u) {
  scalar_matvec(kernel, ld, n, m, v, u);
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (!(u[i] > Scalar(0) && std::isfinite(u[i]))) return false;
  }
  for (std::ptrdiff_t i = 0; i < n; ++i) u[i] = a / u[i];
  return true;
}

template <class Scalar>
bool scalar_column_marginal(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n,
                            std::ptrdiff_t m, const Scalar* u, const Scalar* v, Scalar b,
                            Scalar* s, Scalar* error) {
  scalar_matvec_transposed(kernel, ld, n, m, u, s);
  Scalar e = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    if (!(s[j] > Scalar(0) && std::isfinite(s[j]))) return false;
    e += std::abs(v[j] * s[j] - b);
  }
  *error = e;
  return true;
}

template <class Scalar>
OtKernels<Scalar> scalar_table() {
  return OtKernels<Scalar>{OtIsa::kScalar, &scalar_fill_kernel<Scalar>, &scalar_matvec<Scalar>,
                           &scalar_matvec_transposed<Scalar>, &scalar_weighted_row_costs<Scalar>,
                           &scalar_cold_start_potentials<Scalar>,
                           &scalar_plan_and_row_costs<Scalar>, &scalar_row_scaling<Scalar>,
                           &scalar_column_marginal<Scalar>};
}

constexpr OtIsa kAllIsas[] = {OtIsa::kScalar, OtIsa::kVector, OtIsa::kAvx2, OtIsa::kAvx512};

OtIsa choose_best_isa() {
  if (const char* env = std::getenv("RAPL_OT_ISA")) {
    for (OtIsa isa : kAllIsas) {
      if (std::strcmp(env, to_string(isa)) == 0 && ot_isa_available(isa)) return isa;
    }
  }
  OtIsa best = OtIsa::kScalar;
  for (OtIsa isa : kAllIsas) {
    if (ot_isa_available(isa)) best = isa;
  }
  return best;
}

}  // namespace

const OtKernels<float>& scalar_ot_kernels_f32() {
  static const OtKernels<float> table = scalar_table<float>();
  return table;
}

const OtKernels<double>& scalar_ot_kernels_f64() {
  static const OtKernels<double> table = scalar_table<double>();
  return table;
}

const char* to_string(OtIsa isa) {
  switch (isa) {
    case OtIsa::kScalar: return "scalar";
    case OtIsa::kVector: return "vector";
    case OtIsa::kAvx2: return "avx2";
    case OtIsa::kAvx512: return "avx512";
  }
  return "?";
}

bool ot_isa_available(OtIsa isa) {
  switch (isa) {
    case OtIsa::kScalar:
    case OtIsa::kVector: return true;
#if defined(__x86_64__)
    case OtIsa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case OtIsa::kAvx512: return __builtin_cpu_supports("avx512f");
#endif
    default: return false;
  }
}

OtIsa best_ot_isa() {
  static const OtIsa isa = choose_best_isa();
  return isa;
}

const OtKernels<float>& ot_kernels_f32(OtIsa isa) {
  switch (isa) {
    case OtIsa::kVector: return vector_ot_kernels_f32();
#if defined(__x86_64__)
    case OtIsa::kAvx2: return avx2_ot_kernels_f32();
    case OtIsa::kAvx512: return avx512_ot_kernels_f32();
#endif
    default: return scalar_ot_kernels_f32();
  }
}

const OtKernels<double>& ot_kernels_f64(OtIsa isa) {
  switch (isa) {
    case OtIsa::kVector: return vector_ot_kernels_f64();
#if defined(__x86_64__)
    case OtIsa::kAvx2: return avx2_ot_kernels_f64();
    case OtIsa::kAvx512: return avx512_ot_kernels_f64();
#endif
    default: return scalar_ot_kernels_f64();
  }
}

template <>
const OtKernels<float>& best_ot_kernels<float>() {
  static const OtKernels<float>& table = ot_kernels_f32(best_ot_isa());
  return table;
}

template <>
const OtKernels<double>& best_ot_kernels<double>() {
  static const OtKernels<double>& table = ot_kernels_f64(best_ot_isa());
  return table;
}

}  // namespace rapl::ot::detail
