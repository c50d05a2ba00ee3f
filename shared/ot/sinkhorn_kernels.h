#pragma once
// Internal: the O(n m) loops of Sinkhorn (kernel fill with exp, K v, K^T u, plan and row costs)
// behind one table per instruction set, chosen at run time. Not part of the public API.
//
// Every table computes the same quantities; they differ only in rounding (fused multiply-add, a
// polynomial exp within a few ulp of glibc's), so plans agree to ~1e-15 relative in double.
// Matrices are column-major with a leading dimension (the streaming reward keeps a kernel of
// max_frames rows and uses its first t). Nothing allocates.
//
// The SIMD tables are written once (sinkhorn_kernels_impl.h, GCC vector extensions) and compiled
// per ISA in their own translation units (SSE2 baseline / NEON, AVX2+FMA, AVX-512F), which hold
// no Eigen code, so no inline function is ever shared between TUs built with different flags.
#include <cstddef>

namespace rapl::ot::detail {

enum class OtIsa {
  kScalar,   ///< plain loops over glibc's exp (the reference)
  kVector,   ///< 128-bit vectors of the baseline ISA (SSE2 on x86-64, NEON on aarch64)
  kAvx2,     ///< x86-64 AVX2 + FMA, 256-bit
  kAvx512,   ///< x86-64 AVX-512F, 512-bit
};

const char* to_string(OtIsa isa);
/// Compiled in and supported by this CPU.
bool ot_isa_available(OtIsa isa);
/// The widest available ISA; RAPL_OT_ISA=scalar|vector|avx2|avx512 in the environment overrides
/// it (if available). Decided once per process.
OtIsa best_ot_isa();

template <class Scalar>
struct OtKernels {
  OtIsa isa;
  /// K_ij = exp((f_i + g_j - C_ij) * inv_eps), i < n, j < m.
  void (*fill_kernel)(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* f, const Scalar* g,
                      std::ptrdiff_t n, std::ptrdiff_t m, Scalar inv_eps, Scalar* kernel,
                      std::ptrdiff_t ld_kernel);
  /// out = K v (n values).
  void (*matvec)(const Scalar* kernel, std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                 const Scalar* v, Scalar* out);
  /// out = K^T u (m values).
  void (*matvec_transposed)(const Scalar* kernel, std::ptrdiff_t ld_kernel, std::ptrdiff_t n,
                            std::ptrdiff_t m, const Scalar* u, Scalar* out);
  /// w_i = sum_j C_ij K_ij v_j (n values), so that row i of the plan diag(u) K diag(v) costs u_i w_i.
  void (*weighted_row_costs)(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                             std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                             const Scalar* v, Scalar* w);
  /// Cold-start potentials: f_i = min_j C_ij, g_j = min_i (C_ij - f_i), so that f_i + g_j <= C_ij
  /// with equality somewhere in every column (the kernel's entries are <= 1, no column is zero).
  /// Returns false (f, g unspecified) if the cost has a non-finite entry.
  bool (*cold_start_potentials)(const Scalar* cost, std::ptrdiff_t ld_cost, std::ptrdiff_t n,
                                std::ptrdiff_t m, Scalar* f, Scalar* g);
  /// plan_ij = u_i K_ij v_j (leading dimension ld_plan) and w_i = sum_j C_ij plan_ij. Returns the
  /// plan's total mass (non-finite iff an entry is, the entries being >= 0).
  Scalar (*plan_and_row_costs)(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                             std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                             const Scalar* u, const Scalar* v, Scalar* plan,
                             std::ptrdiff_t ld_plan, Scalar* w);
  /// Sinkhorn's row step: u = a / (K v). Returns false, leaving K v in u, if some (K v)_i is not
  /// positive and finite (the caller then takes a log-domain step).
  bool (*row_scaling)(const Scalar* kernel, std::ptrdiff_t ld_kernel, std::ptrdiff_t n,
                      std::ptrdiff_t m, const Scalar* v, Scalar a, Scalar* u);
  /// The column marginal before the column step: s = K^T u and *error = sum_j |v_j s_j - b|.
  /// Returns false if some s_j is not positive and finite.
  bool (*column_marginal)(const Scalar* kernel, std::ptrdiff_t ld_kernel, std::ptrdiff_t n,
                          std::ptrdiff_t m, const Scalar* u, const Scalar* v, Scalar b, Scalar* s,
                          Scalar* error);
};

/// @pre ot_isa_available(isa).
const OtKernels<float>& ot_kernels_f32(OtIsa isa);
const OtKernels<double>& ot_kernels_f64(OtIsa isa);

/// The tables of best_ot_isa().
template <class Scalar>
const OtKernels<Scalar>& best_ot_kernels();
template <>
const OtKernels<float>& best_ot_kernels<float>();
template <>
const OtKernels<double>& best_ot_kernels<double>();

// Defined by each ISA's translation unit.
const OtKernels<float>& scalar_ot_kernels_f32();
const OtKernels<double>& scalar_ot_kernels_f64();
const OtKernels<float>& vector_ot_kernels_f32();
const OtKernels<double>& vector_ot_kernels_f64();
const OtKernels<float>& avx2_ot_kernels_f32();
const OtKernels<double>& avx2_ot_kernels_f64();
const OtKernels<float>& avx512_ot_kernels_f32();
const OtKernels<double>& avx512_ot_kernels_f64();

}  // namespace rapl::ot::detail
