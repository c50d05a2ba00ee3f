// AVX2 kernels (built for AVX2 + FMA by the #pragma GCC target below; selected at run time only if the CPU has AVX2).
// Conv: the input is re-encoded once per call into a zero-padded buffer of int16 (x - zp_in),
// read as int32 pairs of channels; weights are packed as [8-channel block][tap][channel pair]
// [8][2] int16; _mm256_madd_epi16 of a broadcast pair with 8 weight pairs gives exact int32
// partial sums for 8 output channels, so the accumulators equal the reference's exactly.
// Requantization is the reference's arithmetic lane-wise (see vector_requant below).
#include <immintrin.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "firmware/nn/kernels.h"
#include "firmware/nn/kernels_x86_internal.h"
#include "firmware/nn/reference/add.h"
#include "firmware/nn/reference/avg_pool.h"
#include "firmware/nn/reference/max_pool.h"

// AVX2 for the code below only: the headers above are compiled for the baseline ISA, so an
// unoptimised build's weak copies of their inline functions (shared with other TUs) stay
// baseline code. <immintrin.h> declares the intrinsics with their own target attributes.
#pragma GCC target("avx2,fma")

namespace rapl::nn::detail {
namespace {

constexpr std::size_t align64(std::size_t v) { return (v + 63) / 64 * 64; }

// floor((a * b + 2^30) / 2^31) lane-wise, INT32_MIN * INT32_MIN saturating to INT32_MAX:
// equal to saturating_rounding_doubling_high_mul_ref (see shared/quant/fixed_point.h).
inline __m256i srdhm(__m256i a, __m256i b) {
  const __m256i nudge = _mm256_set1_epi64x(std::int64_t{1} << 30);
  __m256i even = _mm256_add_epi64(_mm256_mul_epi32(a, b), nudge);
  __m256i odd = _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(a, 32), _mm256_srli_epi64(b, 32)), nudge);
  even = _mm256_srli_epi64(even, 31);  // bits 31..62 into the low dword
  odd = _mm256_slli_epi64(odd, 1);     // bits 31..62 into the high dword
  const __m256i r = _mm256_blend_epi32(even, odd, 0xAA);
  const __m256i min = _mm256_set1_epi32(std::numeric_limits<std::int32_t>::min());
  const __m256i sat = _mm256_and_si256(_mm256_cmpeq_epi32(a, min), _mm256_cmpeq_epi32(b, min));
  return _mm256_blendv_epi8(r, _mm256_set1_epi32(std::numeric_limits<std::int32_t>::max()), sat);
}

// rounding_divide_by_pot_ref lane-wise, exponent per lane in [0, 31].
inline __m256i rdbpot(__m256i x, __m256i e) {
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, e), one);
  const __m256i rem = _mm256_and_si256(x, mask);
  const __m256i thr = _mm256_sub_epi32(_mm256_srai_epi32(mask, 1), _mm256_cmpgt_epi32(zero, x));
  return _mm256_sub_epi32(_mm256_srav_epi32(x, e), _mm256_cmpgt_epi32(rem, thr));
}

// multiply_by_quantized_multiplier_ref lane-wise.
inline __m256i mbqm(__m256i x, __m256i mult, __m256i shift) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i left = _mm256_max_epi32(shift, zero);
  const __m256i right = _mm256_max_epi32(_mm256_sub_epi32(zero, shift), zero);
  return rdbpot(srdhm(_mm256_sllv_epi32(x, left), mult), right);
}

// Adds the output offset, clamps and stores n <= 8 int8 values.
inline void store_int8(__m256i v, __m256i lo, __m256i hi, std::int8_t* out, int n) {
  v = _mm256_min_epi32(_mm256_max_epi32(v, lo), hi);
  const __m128i p16 = _mm_packs_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  const __m128i p8 = _mm_packs_epi16(p16, p16);
  if (n == 8) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), p8);
  } else {
    alignas(16) std::int8_t tmp[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(tmp), p8);
    std::memcpy(out, tmp, static_cast<std::size_t>(n));
  }
}

struct Layout {
  int pairs, blocks, taps, hp, wp;
  std::size_t bias_bytes, weight_bytes;
};
Layout layout(const ConvShape& s) {
  Layout l;
  l.pairs = (s.in_c + 1) / 2;
  l.blocks = (s.out_c + 7) / 8;
  l.taps = s.kernel_h * s.kernel_w;
  l.hp = s.in_h + s.pad_top + s.pad_bottom;
  l.wp = s.in_w + s.pad_left + s.pad_right;
  l.bias_bytes = align64(static_cast<std::size_t>(l.blocks) * 8 * 4);
  l.weight_bytes = static_cast<std::size_t>(l.blocks) * l.taps * l.pairs * 16 * 2;
  return l;
}

std::size_t conv_packed_bytes(const ConvShape& s) {
  const Layout l = layout(s);
  return l.bias_bytes + l.weight_bytes;
}
std::size_t conv_scratch_bytes(const ConvShape& s) {
  const Layout l = layout(s);
  return static_cast<std::size_t>(l.hp) * l.wp * l.pairs * 4 + 64;
}

void conv_pack(const ConvShape& s, const std::int8_t* w, const std::int32_t* bias, std::int32_t, void* packed) {
  const Layout l = layout(s);
  auto* b = static_cast<std::int32_t*>(packed);
  for (int oc = 0; oc < l.blocks * 8; ++oc) b[oc] = oc < s.out_c ? bias[oc] : 0;
  auto* pw = reinterpret_cast<std::int16_t*>(static_cast<std::uint8_t*>(packed) + l.bias_bytes);
  for (int blk = 0; blk < l.blocks; ++blk)
    for (int t = 0; t < l.taps; ++t)
      for (int p = 0; p < l.pairs; ++p)
        for (int j = 0; j < 8; ++j)
          for (int h = 0; h < 2; ++h) {
            const int oc = blk * 8 + j, ic = 2 * p + h;
            *pw++ = (oc < s.out_c && ic < s.in_c) ? w[(static_cast<std::size_t>(oc) * l.taps + t) * s.in_c + ic] : 0;
          }
}

// Re-encodes the input: padded [hp][wp][pairs] of int16 pairs (x + input_offset), zero elsewhere.
void fill_scratch(const ConvShape& s, const Layout& l, std::int32_t off, const std::int8_t* in, std::int32_t* scratch) {
  std::memset(scratch, 0, static_cast<std::size_t>(l.hp) * l.wp * l.pairs * 4);
  const __m256i voff = _mm256_set1_epi16(static_cast<std::int16_t>(off));
  for (int y = 0; y < s.in_h; ++y) {
    for (int x = 0; x < s.in_w; ++x) {
      const std::int8_t* src = in + (static_cast<std::size_t>(y) * s.in_w + x) * s.in_c;
      auto* dst = reinterpret_cast<std::int16_t*>(scratch + (static_cast<std::size_t>(y + s.pad_top) * l.wp + x + s.pad_left) * l.pairs);
      int c = 0;
      for (; c + 16 <= s.in_c; c += 16) {
        const __m256i v = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + c)));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + c), _mm256_add_epi16(v, voff));
      }
      for (; c < s.in_c; ++c) dst[c] = static_cast<std::int16_t>(src[c] + off);
    }
  }
}

template <int NB>
inline void conv_pixel(const Layout& l, const ConvShape& s, const std::int32_t* base, const std::int16_t* w0,
                       std::size_t block_stride, const std::int32_t* bias, __m256i acc[NB]) {
  for (int j = 0; j < NB; ++j) acc[j] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bias + 8 * j));
  // Within one kernel row, the kernel_w taps x pairs input words are contiguous in the padded
  // scratch, and so are their weights: one loop over row_words.
  const int row_words = s.kernel_w * l.pairs;
  const std::int16_t* w = w0;
  for (int ky = 0; ky < s.kernel_h; ++ky) {
    const std::int32_t* px = base + static_cast<std::size_t>(ky) * l.wp * l.pairs;
    for (int i = 0; i < row_words; ++i) {
      const __m256i bx = _mm256_set1_epi32(px[i]);
      for (int j = 0; j < NB; ++j) {
        const __m256i wv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w + j * block_stride + i * 16));
        acc[j] = _mm256_add_epi32(acc[j], _mm256_madd_epi16(bx, wv));
      }
    }
    w += static_cast<std::size_t>(row_words) * 16;
  }
}

void conv_run(const ConvShape& s, const ConvQuant& q, const void* packed, const std::int8_t* in, void* scratch_v,
              std::int8_t* out) {
  const Layout l = layout(s);
  auto* scratch = static_cast<std::int32_t*>(scratch_v);
  fill_scratch(s, l, q.input_offset, in, scratch);
  const auto* bias = static_cast<const std::int32_t*>(packed);
  const auto* wbase = reinterpret_cast<const std::int16_t*>(static_cast<const std::uint8_t*>(packed) + l.bias_bytes);
  const std::size_t block_stride = static_cast<std::size_t>(l.taps) * l.pairs * 16;
  const __m256i lo = _mm256_set1_epi32(q.act_min), hi = _mm256_set1_epi32(q.act_max);
  const __m256i ooff = _mm256_set1_epi32(q.output_offset);
  // Per-block multipliers/shifts, padded to whole blocks (no read past out_c).
  alignas(32) std::int32_t mult[8], shift[8];
  for (int oy = 0; oy < s.out_h; ++oy) {
    for (int ox = 0; ox < s.out_w; ++ox) {
      const std::int32_t* base = scratch + (static_cast<std::size_t>(oy) * s.stride_h * l.wp + static_cast<std::size_t>(ox) * s.stride_w) * l.pairs;
      std::int8_t* o = out + (static_cast<std::size_t>(oy) * s.out_w + ox) * s.out_c;
      for (int blk = 0; blk < l.blocks;) {
        const int nb = std::min(4, l.blocks - blk);
        __m256i acc[4];
        const std::int16_t* w0 = wbase + blk * block_stride;
        switch (nb) {
          case 4: conv_pixel<4>(l, s, base, w0, block_stride, bias + blk * 8, acc); break;
          case 3: conv_pixel<3>(l, s, base, w0, block_stride, bias + blk * 8, acc); break;
          case 2: conv_pixel<2>(l, s, base, w0, block_stride, bias + blk * 8, acc); break;
          default: conv_pixel<1>(l, s, base, w0, block_stride, bias + blk * 8, acc); break;
        }
        for (int j = 0; j < nb; ++j) {
          const int oc0 = (blk + j) * 8;
          const int n = std::min(8, s.out_c - oc0);
          __m256i vm, vs;
          if (n == 8) {
            vm = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q.multiplier + oc0));
            vs = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q.shift + oc0));
          } else {
            for (int k = 0; k < 8; ++k) {
              mult[k] = k < n ? q.multiplier[oc0 + k] : 0;
              shift[k] = k < n ? q.shift[oc0 + k] : 0;
            }
            vm = _mm256_load_si256(reinterpret_cast<const __m256i*>(mult));
            vs = _mm256_load_si256(reinterpret_cast<const __m256i*>(shift));
          }
          const __m256i y = _mm256_add_epi32(mbqm(acc[j], vm, vs), ooff);
          store_int8(y, lo, hi, o + oc0, n);
        }
        blk += nb;
      }
    }
  }
}

}  // namespace

void avx2_max_pool(const PoolShape& s, const std::int8_t* in, std::int8_t* out) {
  for (int oy = 0; oy < s.out_h; ++oy) {
    for (int ox = 0; ox < s.out_w; ++ox) {
      std::int8_t* o = out + (static_cast<std::size_t>(oy) * s.out_w + ox) * s.channels;
      const int y0 = std::max(0, oy * s.stride_h - s.pad_top), y1 = std::min(s.in_h, oy * s.stride_h - s.pad_top + s.kernel_h);
      const int x0 = std::max(0, ox * s.stride_w - s.pad_left), x1 = std::min(s.in_w, ox * s.stride_w - s.pad_left + s.kernel_w);
      int c = 0;
      for (; c + 32 <= s.channels; c += 32) {
        __m256i m = _mm256_set1_epi8(-128);
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x)
            m = _mm256_max_epi8(m, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in + (static_cast<std::size_t>(y) * s.in_w + x) * s.channels + c)));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + c), m);
      }
      for (; c + 16 <= s.channels; c += 16) {
        __m128i m = _mm_set1_epi8(-128);
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x)
            m = _mm_max_epi8(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + (static_cast<std::size_t>(y) * s.in_w + x) * s.channels + c)));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o + c), m);
      }
      for (; c < s.channels; ++c) {
        std::int8_t m = -128;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) m = std::max(m, in[(static_cast<std::size_t>(y) * s.in_w + x) * s.channels + c]);
        o[c] = m;
      }
    }
  }
}

void avx2_add(const AddQuant& q, const std::int8_t* a, const std::int8_t* b, std::int8_t* out, std::int64_t n) {
  const __m256i off1 = _mm256_set1_epi32(q.input1_offset), off2 = _mm256_set1_epi32(q.input2_offset);
  const __m128i ls = _mm_cvtsi32_si128(q.left_shift);
  const __m256i m1 = _mm256_set1_epi32(q.input1_multiplier), s1 = _mm256_set1_epi32(q.input1_shift);
  const __m256i m2 = _mm256_set1_epi32(q.input2_multiplier), s2 = _mm256_set1_epi32(q.input2_shift);
  const __m256i mo = _mm256_set1_epi32(q.output_multiplier), so = _mm256_set1_epi32(q.output_shift);
  const __m256i ooff = _mm256_set1_epi32(q.output_offset);
  const __m256i lo = _mm256_set1_epi32(q.act_min), hi = _mm256_set1_epi32(q.act_max);
  std::int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256i x1 = _mm256_sll_epi32(_mm256_add_epi32(_mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a + i))), off1), ls);
    const __m256i x2 = _mm256_sll_epi32(_mm256_add_epi32(_mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + i))), off2), ls);
    const __m256i sum = _mm256_add_epi32(mbqm(x1, m1, s1), mbqm(x2, m2, s2));
    store_int8(_mm256_add_epi32(mbqm(sum, mo, so), ooff), lo, hi, out + i, 8);
  }
  for (; i < n; ++i) out[i] = reference::add_one(q, a[i], b[i]);
}

void avx2_global_avg_pool(const AvgPoolQuant& q, const std::int8_t* in, std::int8_t* out) {
  const __m256i m = _mm256_set1_epi32(q.multiplier), sh = _mm256_set1_epi32(q.shift);
  const __m256i off = _mm256_set1_epi32(q.input_offset * q.hw);
  const __m256i ooff = _mm256_set1_epi32(q.output_offset);
  const __m256i lo = _mm256_set1_epi32(-128), hi = _mm256_set1_epi32(127);
  int c = 0;
  for (; c + 8 <= q.channels; c += 8) {
    __m256i acc = off;
    for (int i = 0; i < q.hw; ++i)
      acc = _mm256_add_epi32(acc, _mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(in + static_cast<std::size_t>(i) * q.channels + c))));
    store_int8(_mm256_add_epi32(mbqm(acc, m, sh), ooff), lo, hi, out + c, 8);
  }
  if (c < q.channels) {
    // Remaining channels through the reference on a strided view.
    for (; c < q.channels; ++c) {
      std::int32_t acc = 0;
      for (int i = 0; i < q.hw; ++i) acc += in[static_cast<std::size_t>(i) * q.channels + c] + q.input_offset;
      out[c] = quant::clamp_to_int8_ref(quant::multiply_by_quantized_multiplier_ref(acc, q.multiplier, q.shift) + q.output_offset, -128, 127);
    }
  }
}

const KernelTable& avx2_kernels() {
  static const KernelTable t{Isa::kAvx2, conv_packed_bytes, conv_scratch_bytes, conv_pack, conv_run,
                             avx2_max_pool, avx2_add, avx2_global_avg_pool};
  return t;
}

}  // namespace rapl::nn::detail
