// AVX-512 VNNI kernels (built for AVX-512 F/BW/VL/VNNI by the #pragma GCC target below; selected at
// run time only if the CPU has all four). Conv: the input is re-encoded into a padded buffer of
// u8 = x + 128 (real pixels) and 128 + zp_in (padding, i.e. x = zp_in, contributing zero), four
// channels per int32; weights are packed as [16-channel block][tap][channel quad][16][4] int8.
// vpdpbusd accumulates u8 x s8 products exactly in int32; the +128 offset is removed with one
// per-channel constant folded into the bias at pack time:
//   sum (x + off) w = sum (x + 128) w + (off - 128) sum w,
// so the accumulators equal the reference's exactly (two's complement int32 arithmetic).
// Max-pool, add and average pool reuse the AVX2 kernels.
#include <immintrin.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "firmware/nn/kernels.h"
#include "firmware/nn/kernels_x86_internal.h"

// AVX-512 for the code below only (see kernels_avx2.cc): the headers above stay baseline code.
#pragma GCC target("avx2,avx512f,avx512bw,avx512vl,avx512vnni")

namespace rapl::nn::detail {
namespace {

constexpr std::size_t align64(std::size_t v) { return (v + 63) / 64 * 64; }

inline __m512i srdhm(__m512i a, __m512i b) {
  const __m512i nudge = _mm512_set1_epi64(std::int64_t{1} << 30);
  __m512i even = _mm512_add_epi64(_mm512_mul_epi32(a, b), nudge);
  __m512i odd = _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(a, 32), _mm512_srli_epi64(b, 32)), nudge);
  even = _mm512_srli_epi64(even, 31);
  odd = _mm512_slli_epi64(odd, 1);
  const __m512i r = _mm512_mask_blend_epi32(0xAAAA, even, odd);
  const __m512i min = _mm512_set1_epi32(std::numeric_limits<std::int32_t>::min());
  const __mmask16 sat = _mm512_cmpeq_epi32_mask(a, min) & _mm512_cmpeq_epi32_mask(b, min);
  return _mm512_mask_mov_epi32(r, sat, _mm512_set1_epi32(std::numeric_limits<std::int32_t>::max()));
}

inline __m512i rdbpot(__m512i x, __m512i e) {
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i mask = _mm512_sub_epi32(_mm512_sllv_epi32(one, e), one);
  const __m512i rem = _mm512_and_si512(x, mask);
  __m512i thr = _mm512_srai_epi32(mask, 1);
  thr = _mm512_mask_add_epi32(thr, _mm512_cmplt_epi32_mask(x, zero), thr, one);
  const __m512i r = _mm512_srav_epi32(x, e);
  return _mm512_mask_add_epi32(r, _mm512_cmpgt_epi32_mask(rem, thr), r, one);
}

inline __m512i mbqm(__m512i x, __m512i mult, __m512i shift) {
  const __m512i zero = _mm512_setzero_si512();
  const __m512i left = _mm512_max_epi32(shift, zero);
  const __m512i right = _mm512_max_epi32(_mm512_sub_epi32(zero, shift), zero);
  return rdbpot(srdhm(_mm512_sllv_epi32(x, left), mult), right);
}

struct Layout {
  int quads, blocks, taps, hp, wp;
  std::size_t bias_bytes, weight_bytes;
};
Layout layout(const ConvShape& s) {
  Layout l;
  l.quads = (s.in_c + 3) / 4;
  l.blocks = (s.out_c + 15) / 16;
  l.taps = s.kernel_h * s.kernel_w;
  l.hp = s.in_h + s.pad_top + s.pad_bottom;
  l.wp = s.in_w + s.pad_left + s.pad_right;
  l.bias_bytes = align64(static_cast<std::size_t>(l.blocks) * 16 * 4);
  l.weight_bytes = static_cast<std::size_t>(l.blocks) * l.taps * l.quads * 64;
  return l;
}

std::size_t conv_packed_bytes(const ConvShape& s) {
  const Layout l = layout(s);
  return l.bias_bytes + l.weight_bytes;
}
std::size_t conv_scratch_bytes(const ConvShape& s) {
  const Layout l = layout(s);
  return static_cast<std::size_t>(l.hp) * l.wp * l.quads * 4 + 64;
}

void conv_pack(const ConvShape& s, const std::int8_t* w, const std::int32_t* bias, std::int32_t input_offset, void* packed) {
  const Layout l = layout(s);
  auto* b = static_cast<std::int32_t*>(packed);
  const std::size_t per_oc = static_cast<std::size_t>(l.taps) * s.in_c;
  for (int oc = 0; oc < l.blocks * 16; ++oc) {
    if (oc >= s.out_c) {
      b[oc] = 0;
      continue;
    }
    std::int32_t sum = 0;
    for (std::size_t i = 0; i < per_oc; ++i) sum += w[oc * per_oc + i];
    b[oc] = static_cast<std::int32_t>(static_cast<std::uint32_t>(bias[oc]) +
                                      static_cast<std::uint32_t>(input_offset - 128) * static_cast<std::uint32_t>(sum));
  }
  auto* pw = static_cast<std::int8_t*>(packed) + l.bias_bytes;
  for (int blk = 0; blk < l.blocks; ++blk)
    for (int t = 0; t < l.taps; ++t)
      for (int qd = 0; qd < l.quads; ++qd)
        for (int j = 0; j < 16; ++j)
          for (int h = 0; h < 4; ++h) {
            const int oc = blk * 16 + j, ic = 4 * qd + h;
            *pw++ = (oc < s.out_c && ic < s.in_c) ? w[(static_cast<std::size_t>(oc) * l.taps + t) * s.in_c + ic] : 0;
          }
}

void fill_scratch(const ConvShape& s, const Layout& l, std::int32_t off, const std::int8_t* in, std::uint8_t* scratch) {
  const std::size_t row = static_cast<std::size_t>(l.quads) * 4;
  // Padding stands for x = zp_in = -off, i.e. u8 128 - off; channel tails meet zero weights.
  std::memset(scratch, 128 - off, static_cast<std::size_t>(l.hp) * l.wp * row);
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80));
  for (int y = 0; y < s.in_h; ++y) {
    for (int x = 0; x < s.in_w; ++x) {
      const std::int8_t* src = in + (static_cast<std::size_t>(y) * s.in_w + x) * s.in_c;
      std::uint8_t* dst = scratch + (static_cast<std::size_t>(y + s.pad_top) * l.wp + x + s.pad_left) * row;
      int c = 0;
      for (; c + 64 <= s.in_c; c += 64)
        _mm512_storeu_si512(dst + c, _mm512_xor_si512(_mm512_loadu_si512(src + c), flip));
      for (; c + 16 <= s.in_c; c += 16)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + c),
                         _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + c)), _mm512_castsi512_si128(flip)));
      for (; c < s.in_c; ++c) dst[c] = static_cast<std::uint8_t>(src[c] ^ 0x80);
      for (; c < static_cast<int>(row); ++c) dst[c] = 0;
    }
  }
}

template <int NB>
inline void conv_pixel(const Layout& l, const ConvShape& s, const std::int32_t* base, const std::int8_t* w0,
                       std::size_t block_stride, const std::int32_t* bias, __m512i acc[NB]) {
  for (int j = 0; j < NB; ++j) acc[j] = _mm512_loadu_si512(bias + 16 * j);
  // Within one kernel row, the kernel_w taps x quads input words are contiguous in the padded
  // scratch, and so are their weights: one loop over row_words.
  const int row_words = s.kernel_w * l.quads;
  const std::int8_t* w = w0;
  for (int ky = 0; ky < s.kernel_h; ++ky) {
    const std::int32_t* px = base + static_cast<std::size_t>(ky) * l.wp * l.quads;
    for (int i = 0; i < row_words; ++i) {
      const __m512i bx = _mm512_set1_epi32(px[i]);
      for (int j = 0; j < NB; ++j)
        acc[j] = _mm512_dpbusd_epi32(acc[j], bx, _mm512_loadu_si512(w + j * block_stride + i * 64));
    }
    w += static_cast<std::size_t>(row_words) * 64;
  }
}

void conv_run(const ConvShape& s, const ConvQuant& q, const void* packed, const std::int8_t* in, void* scratch_v,
              std::int8_t* out) {
  const Layout l = layout(s);
  fill_scratch(s, l, q.input_offset, in, static_cast<std::uint8_t*>(scratch_v));
  const auto* scratch = static_cast<const std::int32_t*>(scratch_v);
  const auto* bias = static_cast<const std::int32_t*>(packed);
  const auto* wbase = static_cast<const std::int8_t*>(packed) + l.bias_bytes;
  const std::size_t block_stride = static_cast<std::size_t>(l.taps) * l.quads * 64;
  const __m512i lo = _mm512_set1_epi32(q.act_min), hi = _mm512_set1_epi32(q.act_max);
  const __m512i ooff = _mm512_set1_epi32(q.output_offset);
  for (int oy = 0; oy < s.out_h; ++oy) {
    for (int ox = 0; ox < s.out_w; ++ox) {
      const std::int32_t* base = scratch + (static_cast<std::size_t>(oy) * s.stride_h * l.wp + static_cast<std::size_t>(ox) * s.stride_w) * l.quads;
      std::int8_t* o = out + (static_cast<std::size_t>(oy) * s.out_w + ox) * s.out_c;
      for (int blk = 0; blk < l.blocks;) {
        const int nb = std::min(4, l.blocks - blk);
        __m512i acc[4];
        const std::int8_t* w0 = wbase + blk * block_stride;
        switch (nb) {
          case 4: conv_pixel<4>(l, s, base, w0, block_stride, bias + blk * 16, acc); break;
          case 3: conv_pixel<3>(l, s, base, w0, block_stride, bias + blk * 16, acc); break;
          case 2: conv_pixel<2>(l, s, base, w0, block_stride, bias + blk * 16, acc); break;
          default: conv_pixel<1>(l, s, base, w0, block_stride, bias + blk * 16, acc); break;
        }
        for (int j = 0; j < nb; ++j) {
          const int oc0 = (blk + j) * 16;
          const int n = std::min(16, s.out_c - oc0);
          const __mmask16 m = static_cast<__mmask16>(n == 16 ? 0xFFFF : (1u << n) - 1);
          const __m512i vm = _mm512_maskz_loadu_epi32(m, q.multiplier + oc0);
          const __m512i vs = _mm512_maskz_loadu_epi32(m, q.shift + oc0);
          __m512i y = _mm512_add_epi32(mbqm(acc[j], vm, vs), ooff);
          y = _mm512_min_epi32(_mm512_max_epi32(y, lo), hi);
          _mm_mask_storeu_epi8(o + oc0, m, _mm512_cvtsepi32_epi8(y));
        }
        blk += nb;
      }
    }
  }
}

}  // namespace

const KernelTable& avx512_vnni_kernels() {
  static const KernelTable t{Isa::kAvx512Vnni, conv_packed_bytes, conv_scratch_bytes, conv_pack, conv_run,
                             avx2_max_pool, avx2_add, avx2_global_avg_pool};
  return t;
}

}  // namespace rapl::nn::detail
