// The per-ISA Sinkhorn loops (shared/ot/sinkhorn_kernels.h) against the scalar reference on
// random shapes (vector tails, leading dimensions larger than the row count), the vectorised
// exp against glibc's over its whole range, and the failure reports (non-finite cost, a row or
// column of the kernel that underflowed).
#include "shared/ot/sinkhorn_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/random/rng.h"

namespace rapl::ot::detail {
namespace {

constexpr OtIsa kIsas[] = {OtIsa::kScalar, OtIsa::kVector, OtIsa::kAvx2, OtIsa::kAvx512};

template <class Scalar>
const OtKernels<Scalar>& table(OtIsa isa) {
  if constexpr (sizeof(Scalar) == sizeof(double)) {
    return ot_kernels_f64(isa);
  } else {
    return ot_kernels_f32(isa);
  }
}

template <class Scalar>
std::vector<Scalar> uniform(Rng& rng, std::size_t count, double lo, double hi) {
  std::vector<Scalar> x(count);
  for (Scalar& v : x) v = static_cast<Scalar>(lo + (hi - lo) * rng.uniform());
  return x;
}

template <class Scalar>
double max_relative_difference(const std::vector<Scalar>& a, const std::vector<Scalar>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double scale = std::max({std::abs(double(a[i])), std::abs(double(b[i])), 1e-300});
    worst = std::max(worst, std::abs(double(a[i]) - double(b[i])) / scale);
  }
  return worst;
}

template <class Scalar>
void expect_tables_agree(double tolerance) {
  Rng rng(11);
  const OtKernels<Scalar>& ref = table<Scalar>(OtIsa::kScalar);
  for (OtIsa isa : kIsas) {
    if (!ot_isa_available(isa)) continue;
    const OtKernels<Scalar>& k = table<Scalar>(isa);
    EXPECT_EQ(k.isa, isa);
    for (int trial = 0; trial < 40; ++trial) {
      const std::ptrdiff_t n = 1 + static_cast<std::ptrdiff_t>(rng.uniform() * 70);
      const std::ptrdiff_t m = 1 + static_cast<std::ptrdiff_t>(rng.uniform() * 70);
      const std::ptrdiff_t ld = n + static_cast<std::ptrdiff_t>(rng.uniform() * 5);
      SCOPED_TRACE(std::string(to_string(isa)) + " n=" + std::to_string(n) + " m=" +
                   std::to_string(m) + " ld=" + std::to_string(ld));
      const std::vector<Scalar> cost = uniform<Scalar>(rng, ld * m, 0.0, 2.0);
      const std::vector<Scalar> v = uniform<Scalar>(rng, m, 0.5, 2.0);
      const std::vector<Scalar> u = uniform<Scalar>(rng, n, 0.5, 2.0);
      const Scalar inv_eps = static_cast<Scalar>(1.0 / (0.05 + rng.uniform()));

      std::vector<Scalar> f_ref(n), g_ref(m), f(n), g(m);
      ASSERT_TRUE(ref.cold_start_potentials(cost.data(), ld, n, m, f_ref.data(), g_ref.data()));
      ASSERT_TRUE(k.cold_start_potentials(cost.data(), ld, n, m, f.data(), g.data()));
      EXPECT_EQ(f, f_ref);  // minima are exact
      EXPECT_LE(max_relative_difference(g, g_ref), tolerance);

      std::vector<Scalar> kern_ref(ld * m, Scalar(-1)), kern(ld * m, Scalar(-1));
      ref.fill_kernel(cost.data(), ld, f_ref.data(), g_ref.data(), n, m, inv_eps,
                      kern_ref.data(), ld);
      k.fill_kernel(cost.data(), ld, f_ref.data(), g_ref.data(), n, m, inv_eps, kern.data(), ld);
      EXPECT_LE(max_relative_difference(kern, kern_ref), tolerance);
      for (std::ptrdiff_t j = 0; j < m; ++j) {
        for (std::ptrdiff_t i = n; i < ld; ++i) EXPECT_EQ(kern[j * ld + i], Scalar(-1));  // padding untouched
      }

      std::vector<Scalar> out_ref(n), out(n), outt_ref(m), outt(m), w_ref(n), w(n);
      ref.matvec(kern_ref.data(), ld, n, m, v.data(), out_ref.data());
      k.matvec(kern_ref.data(), ld, n, m, v.data(), out.data());
      EXPECT_LE(max_relative_difference(out, out_ref), tolerance);
      ref.matvec_transposed(kern_ref.data(), ld, n, m, u.data(), outt_ref.data());
      k.matvec_transposed(kern_ref.data(), ld, n, m, u.data(), outt.data());
      EXPECT_LE(max_relative_difference(outt, outt_ref), tolerance);
      ref.weighted_row_costs(cost.data(), ld, kern_ref.data(), ld, n, m, v.data(), w_ref.data());
      k.weighted_row_costs(cost.data(), ld, kern_ref.data(), ld, n, m, v.data(), w.data());
      EXPECT_LE(max_relative_difference(w, w_ref), tolerance);

      std::vector<Scalar> plan_ref(n * m), plan(n * m);
      const Scalar mass_ref = ref.plan_and_row_costs(cost.data(), ld, kern_ref.data(), ld, n, m,
                                                     u.data(), v.data(), plan_ref.data(), n,
                                                     w_ref.data());
      const Scalar mass = k.plan_and_row_costs(cost.data(), ld, kern_ref.data(), ld, n, m,
                                               u.data(), v.data(), plan.data(), n, w.data());
      EXPECT_LE(max_relative_difference(plan, plan_ref), tolerance);
      EXPECT_LE(max_relative_difference(w, w_ref), tolerance);
      EXPECT_NEAR(mass, mass_ref, tolerance * mass_ref * 4);

      const Scalar a = Scalar(1) / Scalar(n), b = Scalar(1) / Scalar(m);
      std::vector<Scalar> us_ref(n), us(n), s_ref(m), s(m);
      ASSERT_TRUE(ref.row_scaling(kern_ref.data(), ld, n, m, v.data(), a, us_ref.data()));
      ASSERT_TRUE(k.row_scaling(kern_ref.data(), ld, n, m, v.data(), a, us.data()));
      EXPECT_LE(max_relative_difference(us, us_ref), tolerance);
      Scalar err_ref = 0, err = 0;
      ASSERT_TRUE(ref.column_marginal(kern_ref.data(), ld, n, m, us_ref.data(), v.data(), b,
                                      s_ref.data(), &err_ref));
      ASSERT_TRUE(k.column_marginal(kern_ref.data(), ld, n, m, us_ref.data(), v.data(), b,
                                    s.data(), &err));
      EXPECT_LE(max_relative_difference(s, s_ref), tolerance);
      EXPECT_NEAR(err, err_ref, tolerance * 100 * (1 + err_ref));
    }
  }
}

TEST(SinkhornKernels, EveryIsaAgreesWithTheScalarReferenceDouble) {
  expect_tables_agree<double>(1e-13);
}

TEST(SinkhornKernels, EveryIsaAgreesWithTheScalarReferenceFloat) {
  expect_tables_agree<float>(2e-5);
}

// exp through fill_kernel: K_i = exp((f_i + 0 - 0) * 1).
template <class Scalar>
std::vector<Scalar> exp_by_table(const OtKernels<Scalar>& k, const std::vector<Scalar>& x) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(x.size());
  const std::vector<Scalar> zero_cost(n, Scalar(0));
  const Scalar zero_g = 0;
  std::vector<Scalar> out(n);
  k.fill_kernel(zero_cost.data(), n, x.data(), &zero_g, n, 1, Scalar(1), out.data(), n);
  return out;
}

TEST(SinkhornKernels, VectorExpIsWithinAFewUlpOfGlibcEverywhere) {
  Rng rng(3);
  for (OtIsa isa : kIsas) {
    if (!ot_isa_available(isa)) continue;
    SCOPED_TRACE(to_string(isa));
    {  // double: normal range, subnormal range, overflow and underflow
      std::vector<double> x = uniform<double>(rng, 20000, -708.0, 709.7);
      for (double s : {-1e-300, 0.0, 1e-300, 0.5 * std::log(2.0), -0.5 * std::log(2.0)}) x.push_back(s);
      const std::vector<double> got = exp_by_table(ot_kernels_f64(isa), x);
      double worst_ulp = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double want = std::exp(x[i]);
        worst_ulp = std::max(worst_ulp, std::abs(got[i] - want) / (want * 0x1p-52));
      }
      EXPECT_LE(worst_ulp, 4.0);
      const std::vector<double> sub = uniform<double>(rng, 2000, -745.0, -708.5);
      const std::vector<double> got_sub = exp_by_table(ot_kernels_f64(isa), sub);
      for (std::size_t i = 0; i < sub.size(); ++i) {
        EXPECT_NEAR(got_sub[i], std::exp(sub[i]), 4 * std::numeric_limits<double>::denorm_min());
      }
      const std::vector<double> ends = exp_by_table(ot_kernels_f64(isa), {-800.0, -746.0, 710.0, 800.0});
      EXPECT_EQ(ends[0], 0.0);
      EXPECT_EQ(ends[1], 0.0);
      EXPECT_TRUE(std::isinf(ends[2]));
      EXPECT_TRUE(std::isinf(ends[3]));
    }
    {  // float
      const std::vector<float> x = uniform<float>(rng, 20000, -87.0, 88.0);
      const std::vector<float> got = exp_by_table(ot_kernels_f32(isa), x);
      double worst_ulp = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double want = std::exp(double(x[i]));
        worst_ulp = std::max(worst_ulp, std::abs(double(got[i]) - want) / (want * 0x1p-23));
      }
      EXPECT_LE(worst_ulp, 4.0);
      const std::vector<float> ends = exp_by_table(ot_kernels_f32(isa), {-120.f, 89.f});
      EXPECT_EQ(ends[0], 0.0f);
      EXPECT_TRUE(std::isinf(ends[1]));
    }
  }
}

TEST(SinkhornKernels, ReportNonFiniteCostAndUnderflowedRowsOrColumns) {
  for (OtIsa isa : kIsas) {
    if (!ot_isa_available(isa)) continue;
    SCOPED_TRACE(to_string(isa));
    const OtKernels<double>& k = ot_kernels_f64(isa);
    const std::ptrdiff_t n = 19, m = 13;
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
      for (std::ptrdiff_t at : {std::ptrdiff_t(0), std::ptrdiff_t(n * m / 2), std::ptrdiff_t(n * m - 1)}) {
        std::vector<double> cost(n * m, 0.5), f(n), g(m);
        cost[at] = bad;
        EXPECT_FALSE(k.cold_start_potentials(cost.data(), n, n, m, f.data(), g.data())) << at;
      }
    }
    // A kernel row (column) of zeros: (K v)_i = 0 (K^T u)_j = 0 must be reported.
    std::vector<double> kern(n * m, 0.25), ones_m(m, 1.0), ones_n(n, 1.0), u(n), s(m);
    for (std::ptrdiff_t j = 0; j < m; ++j) kern[j * n + 17] = 0.0;
    EXPECT_FALSE(k.row_scaling(kern.data(), n, n, m, ones_m.data(), 1.0 / n, u.data()));
    std::vector<double> kern2(n * m, 0.25);
    for (std::ptrdiff_t i = 0; i < n; ++i) kern2[11 * n + i] = 0.0;
    double err = 0;
    EXPECT_TRUE(k.row_scaling(kern2.data(), n, n, m, ones_m.data(), 1.0 / n, u.data()));
    EXPECT_FALSE(k.column_marginal(kern2.data(), n, n, m, ones_n.data(), ones_m.data(), 1.0 / m,
                                   s.data(), &err));
    // A NaN in v propagates to K v and is reported, not divided through.
    std::vector<double> v_nan(m, 1.0);
    v_nan[5] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(k.row_scaling(kern2.data(), n, n, m, v_nan.data(), 1.0 / n, u.data()));
  }
}

TEST(SinkhornKernels, EnvironmentOverrideIsHonouredOnlyForAvailableIsas) {
  EXPECT_TRUE(ot_isa_available(OtIsa::kScalar));
  EXPECT_TRUE(ot_isa_available(OtIsa::kVector));
#if defined(__x86_64__)
  EXPECT_EQ(ot_isa_available(OtIsa::kAvx512), static_cast<bool>(__builtin_cpu_supports("avx512f")));
#endif
  const OtIsa best = best_ot_isa();
  EXPECT_TRUE(ot_isa_available(best));
  EXPECT_EQ(best_ot_kernels<double>().isa, best);
  EXPECT_EQ(best_ot_kernels<float>().isa, best);
}

}  // namespace
}  // namespace rapl::ot::detail
