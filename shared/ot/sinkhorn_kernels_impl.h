#pragma once
// Internal: the vectorised Sinkhorn loops, written once with GCC/Clang vector extensions and
// compiled per ISA. The including translation unit defines RAPL_OT_VECTOR_BYTES (16, 32 or 64),
// is compiled with the matching -m flags, and includes no Eigen: everything here sits in an
// anonymous namespace, so each TU has its own copy. No inline function of a library header is
// called either (std::min, std::numeric_limits, ...): unoptimised builds emit such functions as
// weak symbols, and the linker could keep the copy compiled with AVX-512 for every caller.
#include <cstdint>
#include <cstring>

#include "shared/ot/sinkhorn_kernels.h"

#ifndef RAPL_OT_VECTOR_BYTES
#error "define RAPL_OT_VECTOR_BYTES before including sinkhorn_kernels_impl.h"
#endif

namespace rapl::ot::detail {
namespace {

typedef double VecD __attribute__((vector_size(RAPL_OT_VECTOR_BYTES)));
typedef std::int64_t VecL __attribute__((vector_size(RAPL_OT_VECTOR_BYTES)));
typedef float VecF __attribute__((vector_size(RAPL_OT_VECTOR_BYTES)));
typedef std::int32_t VecI __attribute__((vector_size(RAPL_OT_VECTOR_BYTES)));

template <class Scalar>
struct VecOf;
template <>
struct VecOf<double> {
  using type = VecD;
  using bits = VecL;
};
template <>
struct VecOf<float> {
  using type = VecF;
  using bits = VecI;
};

template <class Scalar>
constexpr std::ptrdiff_t kLanes = RAPL_OT_VECTOR_BYTES / sizeof(Scalar);

template <class V, class Scalar>
inline V load(const Scalar* p) {
  V v;
  std::memcpy(&v, p, sizeof(V));
  return v;
}
template <class V, class Scalar>
inline void store(Scalar* p, const V& v) {
  std::memcpy(p, &v, sizeof(V));
}
template <class V, class Scalar>
inline V splat(Scalar s) {
  return V{} + s;
}
// Tree reductions of one vector (log2(lanes) steps of half-vector operations).
template <class Scalar, class V>
inline Scalar horizontal_sum(const V& v) {
  constexpr std::size_t kN = sizeof(V) / sizeof(Scalar);
  if constexpr (kN == 2) {
    return v[0] + v[1];
  } else if constexpr (kN == 4) {
    return horizontal_sum<Scalar>(__builtin_shufflevector(v, v, 0, 1) +
                                  __builtin_shufflevector(v, v, 2, 3));
  } else if constexpr (kN == 8) {
    return horizontal_sum<Scalar>(__builtin_shufflevector(v, v, 0, 1, 2, 3) +
                                  __builtin_shufflevector(v, v, 4, 5, 6, 7));
  } else {
    static_assert(kN == 16);
    return horizontal_sum<Scalar>(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7) +
                                  __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15));
  }
}

template <class V>
inline V vmin(const V& a, const V& b) {
  return a < b ? a : b;
}

template <class Scalar, class V>
inline Scalar horizontal_min(const V& v) {
  constexpr std::size_t kN = sizeof(V) / sizeof(Scalar);
  if constexpr (kN == 2) {
    return v[0] < v[1] ? v[0] : v[1];
  } else if constexpr (kN == 4) {
    return horizontal_min<Scalar>(
        vmin(__builtin_shufflevector(v, v, 0, 1), __builtin_shufflevector(v, v, 2, 3)));
  } else if constexpr (kN == 8) {
    return horizontal_min<Scalar>(vmin(__builtin_shufflevector(v, v, 0, 1, 2, 3),
                                       __builtin_shufflevector(v, v, 4, 5, 6, 7)));
  } else {
    static_assert(kN == 16);
    return horizontal_min<Scalar>(
        vmin(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7),
             __builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15)));
  }
}

// exp(x) for a vector of doubles, within ~2 ulp of the correctly rounded value, x in any range
// (inputs below -745.14 give 0, above 709.78 give +inf; NaN is not expected here).
// Range reduction x = n ln2 + r, |r| <= ln2/2 (Cody-Waite, two-part ln2), exp(r) by its Taylor
// polynomial of degree 12 (truncation 1.7e-16 relative), 2^n applied as two factors 2^(n/2) so
// that results in the subnormal range are right too.
inline VecD exp_vec(VecD x_in) {
  // Below -745.14 exp rounds to 0, above 709.7827 it overflows; the polynomial runs on x clamped
  // to that range and the ends are selected at the end.
  const VecD lo = splat<VecD>(-745.14), hi = splat<VecD>(709.782712893384);
  VecD x = x_in < lo ? lo : x_in;
  x = x > hi ? hi : x;
  // Rounding to the nearest integer by adding 1.5 * 2^52: the low mantissa bits of the sum are n.
  const VecD shifter = splat<VecD>(6755399441055744.0);
  const VecD shifted = x * 1.4426950408889634 + shifter;
  const VecD nf = shifted - shifter;
  VecL n;
  std::memcpy(&n, &shifted, sizeof n);
  std::int64_t shifter_bits;
  const double shifter_scalar = 6755399441055744.0;
  std::memcpy(&shifter_bits, &shifter_scalar, sizeof shifter_bits);
  n -= shifter_bits;
  VecD r = x - nf * 0.693145751953125;  // ln2 high part (exact in n * ln2_hi for |n| < 2^11)
  r = r - nf * 1.42860682030941723212e-6;  // ln2 low part
  VecD p = splat<VecD>(1.0 / 479001600.0);  // 1/12!
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // n in [-1075, 1024]: n1 = floor(n / 2) via a non-negative shift, n2 = n - n1.
  const VecL n1 = ((n + 2048) >> 1) - 1024;
  const VecL n2 = n - n1;
  VecL b1 = (n1 + 1023) << 52, b2 = (n2 + 1023) << 52;
  VecD s1, s2;
  std::memcpy(&s1, &b1, sizeof s1);
  std::memcpy(&s2, &b2, sizeof s2);
  VecD result = p * s1 * s2;
  result = x_in < lo ? VecD{} : result;
  return x_in > hi ? splat<VecD>(__builtin_huge_val()) : result;
}

// exp(x) for floats, within ~2 ulp: the same reduction, Taylor degree 7 (truncation 5e-9).
inline VecF exp_vec(VecF x_in) {
  const VecF lo = splat<VecF>(-103.97f), hi = splat<VecF>(88.7228f);
  VecF x = x_in < lo ? lo : x_in;
  x = x > hi ? hi : x;
  const VecF shifter = splat<VecF>(12582912.0f);  // 1.5 * 2^23
  const VecF shifted = x * 1.44269504f + shifter;
  const VecF nf = shifted - shifter;
  VecI n;
  std::memcpy(&n, &shifted, sizeof n);
  std::int32_t shifter_bits;
  const float shifter_scalar = 12582912.0f;
  std::memcpy(&shifter_bits, &shifter_scalar, sizeof shifter_bits);
  n -= shifter_bits;
  VecF r = x - nf * 0.693359375f;
  r = r - nf * -2.12194440e-4f;
  VecF p = splat<VecF>(1.0f / 5040.0f);
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  // n in [-150, 128].
  const VecI n1 = ((n + 256) >> 1) - 128;
  const VecI n2 = n - n1;
  VecI b1 = (n1 + 127) << 23, b2 = (n2 + 127) << 23;
  VecF s1, s2;
  std::memcpy(&s1, &b1, sizeof s1);
  std::memcpy(&s2, &b2, sizeof s2);
  VecF result = p * s1 * s2;
  result = x_in < lo ? VecF{} : result;
  return x_in > hi ? splat<VecF>(__builtin_huge_valf()) : result;
}

template <class Scalar>
inline Scalar exp_one(Scalar x) {
  using V = typename VecOf<Scalar>::type;
  return exp_vec(splat<V>(x))[0];
}

// K_ij = exp((f_i + g_j - C_ij) * inv_eps). Two vectors per step (two independent exp chains
// for the scheduler); the last vector of a column starts at n - W when n is not a multiple of W
// and rewrites a few entries with the same values instead of a scalar tail.
template <class Scalar>
void fill_kernel(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* f, const Scalar* g,
                 std::ptrdiff_t n, std::ptrdiff_t m, Scalar inv_eps, Scalar* kernel,
                 std::ptrdiff_t ld_kernel) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    const Scalar* c = cost + j * ld_cost;
    Scalar* k = kernel + j * ld_kernel;
    const Scalar gj = g[j];
    if (n < W) {
      for (std::ptrdiff_t i = 0; i < n; ++i) k[i] = exp_one<Scalar>((f[i] + gj - c[i]) * inv_eps);
      continue;
    }
    const auto argument = [&](std::ptrdiff_t i) {
      return (load<V>(f + i) + gj - load<V>(c + i)) * inv_eps;
    };
    std::ptrdiff_t i = 0;
    for (; i + 2 * W <= n; i += 2 * W) {
      const V e0 = exp_vec(argument(i));
      const V e1 = exp_vec(argument(i + W));
      store(k + i, e0);
      store(k + i + W, e1);
    }
    if (i + W <= n) {
      store(k + i, exp_vec(argument(i)));
      i += W;
    }
    if (i < n) store(k + n - W, exp_vec(argument(n - W)));
  }
}

// Lane k of the result is x_k if k >= skip, else 0: for a last vector that starts before the
// rows already handled (the overlapping rows are then not counted twice).
template <class Scalar, class V>
inline V zero_first_lanes(const V& x, std::ptrdiff_t skip) {
  using B = typename VecOf<Scalar>::bits;
  B lane{};
  for (std::ptrdiff_t k = 0; k < kLanes<Scalar>; ++k) lane[k] = static_cast<decltype(lane[0] + 0)>(k);
  return lane >= static_cast<decltype(lane[0] + 0)>(skip) ? x : V{};
}

// NV row vectors of out = K v in one pass over the columns, the accumulators in registers
// (NV independent FMA chains hide the FMA latency). starts[k]: first row of vector k.
template <class Scalar, int NV>
inline void matvec_rows(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t m,
                        const Scalar* v, const std::ptrdiff_t* starts, Scalar* out) {
  using V = typename VecOf<Scalar>::type;
  V acc[NV];
  for (int k = 0; k < NV; ++k) acc[k] = V{};
  const Scalar* col = kernel;
  for (std::ptrdiff_t j = 0; j < m; ++j, col += ld) {
    const Scalar vj = v[j];
    for (int k = 0; k < NV; ++k) acc[k] += load<V>(col + starts[k]) * vj;
  }
  for (int k = 0; k < NV; ++k) store(out + starts[k], acc[k]);
}

// out = K v, up to eight row vectors per pass over the columns. The last vector starts at n - W
// when n is not a multiple of W: it recomputes a few rows with the same operations in the same
// order (so the same values) instead of a scalar tail.
template <class Scalar>
void matvec(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n, std::ptrdiff_t m,
            const Scalar* v, Scalar* out) {
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  if (n < W) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      Scalar acc = 0;
      for (std::ptrdiff_t j = 0; j < m; ++j) acc += kernel[j * ld + i] * v[j];
      out[i] = acc;
    }
    return;
  }
  const std::ptrdiff_t vectors = (n + W - 1) / W;
  for (std::ptrdiff_t first = 0; first < vectors; first += 8) {
    const int count = static_cast<int>(vectors - first < 8 ? vectors - first : 8);
    std::ptrdiff_t starts[8];
    for (int k = 0; k < count; ++k) starts[k] = (first + k) * W < n - W ? (first + k) * W : n - W;
    switch (count) {
      case 8: matvec_rows<Scalar, 8>(kernel, ld, m, v, starts, out); break;
      case 7: matvec_rows<Scalar, 7>(kernel, ld, m, v, starts, out); break;
      case 6: matvec_rows<Scalar, 6>(kernel, ld, m, v, starts, out); break;
      case 5: matvec_rows<Scalar, 5>(kernel, ld, m, v, starts, out); break;
      case 4: matvec_rows<Scalar, 4>(kernel, ld, m, v, starts, out); break;
      case 3: matvec_rows<Scalar, 3>(kernel, ld, m, v, starts, out); break;
      case 2: matvec_rows<Scalar, 2>(kernel, ld, m, v, starts, out); break;
      default: matvec_rows<Scalar, 1>(kernel, ld, m, v, starts, out); break;
    }
  }
}

// NC dot products out_j = <K[:, j], u>, j = j0 .. j0 + NC - 1, sharing the loads of u.
template <class Scalar, int NC>
inline void dot_columns(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n,
                        std::ptrdiff_t full, const Scalar* u,
                        const typename VecOf<Scalar>::type& u_tail, Scalar* out) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  V acc[NC];
  for (int c = 0; c < NC; ++c) acc[c] = V{};
  for (std::ptrdiff_t i = 0; i < full; i += W) {
    const V ui = load<V>(u + i);
    for (int c = 0; c < NC; ++c) acc[c] += load<V>(kernel + c * ld + i) * ui;
  }
  if (full != n) {
    for (int c = 0; c < NC; ++c) acc[c] += load<V>(kernel + c * ld + n - W) * u_tail;
  }
  for (int c = 0; c < NC; ++c) out[c] = horizontal_sum<Scalar>(acc[c]);
}

// out = K^T u, eight columns per pass; the rows past the last full vector are read as one vector
// ending at row n with the already-counted lanes zeroed.
template <class Scalar>
void matvec_transposed(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n, std::ptrdiff_t m,
                       const Scalar* u, Scalar* out) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  if (n < W) {
    for (std::ptrdiff_t j = 0; j < m; ++j) {
      Scalar acc = 0;
      for (std::ptrdiff_t i = 0; i < n; ++i) acc += kernel[j * ld + i] * u[i];
      out[j] = acc;
    }
    return;
  }
  const std::ptrdiff_t full = n - n % W;  // rows [0, full) in whole vectors
  const V u_tail = n % W != 0 ? zero_first_lanes<Scalar>(load<V>(u + n - W), W - n % W) : V{};
  std::ptrdiff_t j = 0;
  for (; j + 8 <= m; j += 8) dot_columns<Scalar, 8>(kernel + j * ld, ld, n, full, u, u_tail, out + j);
  for (; j < m; ++j) dot_columns<Scalar, 1>(kernel + j * ld, ld, n, full, u, u_tail, out + j);
}

template <class Scalar>
void weighted_row_costs(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                        std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                        const Scalar* v, Scalar* w) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  for (std::ptrdiff_t i = 0; i < n; ++i) w[i] = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    const Scalar* c = cost + j * ld_cost;
    const Scalar* k = kernel + j * ld_kernel;
    const Scalar vj = v[j];
    std::ptrdiff_t i = 0;
    for (; i + W <= n; i += W) {
      store(w + i, load<V>(w + i) + load<V>(c + i) * load<V>(k + i) * vj);
    }
    for (; i < n; ++i) w[i] += c[i] * k[i] * vj;
  }
}

// f_i = min_j C_ij, then g_j = min_i (C_ij - f_i). Returns false if C has a non-finite entry
// (c - c is 0 for finite c and NaN otherwise, so one sum of them tells).
template <class Scalar>
bool cold_start_potentials(const Scalar* cost, std::ptrdiff_t ld, std::ptrdiff_t n,
                           std::ptrdiff_t m, Scalar* f, Scalar* g) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  V finite_probe{};
  Scalar finite_probe_tail = 0;
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    f[i] = cost[i];
    finite_probe_tail += cost[i] - cost[i];
  }
  for (std::ptrdiff_t j = 1; j < m; ++j) {
    const Scalar* c = cost + j * ld;
    std::ptrdiff_t i = 0;
    for (; i + W <= n; i += W) {
      const V ci = load<V>(c + i);
      finite_probe += ci - ci;
      store(f + i, vmin(load<V>(f + i), ci));
    }
    for (; i < n; ++i) {
      finite_probe_tail += c[i] - c[i];
      f[i] = c[i] < f[i] ? c[i] : f[i];
    }
  }
  if (horizontal_sum<Scalar>(finite_probe) + finite_probe_tail != Scalar(0)) return false;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    const Scalar* c = cost + j * ld;
    Scalar best = c[0] - f[0];
    std::ptrdiff_t i = 0;
    if (n >= W) {
      V acc = load<V>(c) - load<V>(f);
      for (i = W; i + W <= n; i += W) acc = vmin(acc, load<V>(c + i) - load<V>(f + i));
      best = horizontal_min<Scalar>(acc);
    }
    for (; i < n; ++i) best = c[i] - f[i] < best ? c[i] - f[i] : best;
    g[j] = best;
  }
  return true;
}

// plan_ij = u_i K_ij v_j and w_i = sum_j C_ij plan_ij; returns the sum of the plan's entries.
template <class Scalar>
Scalar plan_and_row_costs(const Scalar* cost, std::ptrdiff_t ld_cost, const Scalar* kernel,
                        std::ptrdiff_t ld_kernel, std::ptrdiff_t n, std::ptrdiff_t m,
                        const Scalar* u, const Scalar* v, Scalar* plan, std::ptrdiff_t ld_plan,
                        Scalar* w) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  for (std::ptrdiff_t i = 0; i < n; ++i) w[i] = 0;
  V mass{};
  Scalar mass_tail = 0;
  for (std::ptrdiff_t j = 0; j < m; ++j) {
    const Scalar* c = cost + j * ld_cost;
    const Scalar* k = kernel + j * ld_kernel;
    Scalar* p = plan + j * ld_plan;
    const Scalar vj = v[j];
    std::ptrdiff_t i = 0;
    for (; i + W <= n; i += W) {
      const V pij = load<V>(u + i) * load<V>(k + i) * vj;
      store(p + i, pij);
      mass += pij;
      store(w + i, load<V>(w + i) + load<V>(c + i) * pij);
    }
    for (; i < n; ++i) {
      p[i] = u[i] * k[i] * vj;
      mass_tail += p[i];
      w[i] += c[i] * p[i];
    }
  }
  return horizontal_sum<Scalar>(mass) + mass_tail;
}

// True if every x_i is > 0 and finite (NaN fails both comparisons).
template <class Scalar>
inline bool positive_finite(const Scalar* x, std::ptrdiff_t n) {
  using V = typename VecOf<Scalar>::type;
  using B = typename VecOf<Scalar>::bits;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  constexpr Scalar kMax = sizeof(Scalar) == sizeof(double) ? Scalar(__DBL_MAX__) : Scalar(__FLT_MAX__);
  B ok = B{} - 1;
  std::ptrdiff_t i = 0;
  for (; i + W <= n; i += W) {
    const V xi = load<V>(x + i);
    ok &= (xi > Scalar(0)) & (xi <= kMax);
  }
  bool all = true;
  for (std::ptrdiff_t k = 0; k < W; ++k) all = all && ok[k] != 0;
  for (; i < n; ++i) all = all && x[i] > Scalar(0) && x[i] <= kMax;
  return all;
}

// u = a / (K v) if every (K v)_i is positive and finite; else returns false (u then holds K v).
template <class Scalar>
bool row_scaling(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n, std::ptrdiff_t m,
                 const Scalar* v, Scalar a, Scalar* u) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  matvec<Scalar>(kernel, ld, n, m, v, u);
  if (!positive_finite<Scalar>(u, n)) return false;
  std::ptrdiff_t i = 0;
  for (; i + W <= n; i += W) store(u + i, splat<V>(a) / load<V>(u + i));
  for (; i < n; ++i) u[i] = a / u[i];
  return true;
}

// s = K^T u, and *error = sum_j |v_j s_j - b| (the L1 column marginal error of diag(u) K
// diag(v)); returns false if some s_j is not positive and finite.
template <class Scalar>
bool column_marginal(const Scalar* kernel, std::ptrdiff_t ld, std::ptrdiff_t n, std::ptrdiff_t m,
                     const Scalar* u, const Scalar* v, Scalar b, Scalar* s, Scalar* error) {
  using V = typename VecOf<Scalar>::type;
  constexpr std::ptrdiff_t W = kLanes<Scalar>;
  matvec_transposed<Scalar>(kernel, ld, n, m, u, s);
  if (!positive_finite<Scalar>(s, m)) return false;
  V acc{};
  std::ptrdiff_t j = 0;
  for (; j + W <= m; j += W) {
    const V d = load<V>(v + j) * load<V>(s + j) - b;
    acc += d < Scalar(0) ? -d : d;
  }
  Scalar e = horizontal_sum<Scalar>(acc);
  for (; j < m; ++j) {
    const Scalar d = v[j] * s[j] - b;
    e += d < Scalar(0) ? -d : d;
  }
  *error = e;
  return true;
}

template <class Scalar>
OtKernels<Scalar> make_table(OtIsa isa) {
  return OtKernels<Scalar>{isa, &fill_kernel<Scalar>, &matvec<Scalar>, &matvec_transposed<Scalar>,
                           &weighted_row_costs<Scalar>, &cold_start_potentials<Scalar>,
                           &plan_and_row_costs<Scalar>, &row_scaling<Scalar>,
                           &column_marginal<Scalar>};
}

}  // namespace
}  // namespace rapl::ot::detail

// Defines <prefix>_ot_kernels_f32() and _f64() for the including TU's ISA.
#define RAPL_OT_DEFINE_TABLES(prefix, isa_enum)                                       \
  namespace rapl::ot::detail {                                                       \
  const OtKernels<float>& prefix##_ot_kernels_f32() {                                \
    static const OtKernels<float> table = make_table<float>(OtIsa::isa_enum);        \
    return table;                                                                    \
  }                                                                                  \
  const OtKernels<double>& prefix##_ot_kernels_f64() {                               \
    static const OtKernels<double> table = make_table<double>(OtIsa::isa_enum);      \
    return table;                                                                    \
  }                                                                                  \
  }
