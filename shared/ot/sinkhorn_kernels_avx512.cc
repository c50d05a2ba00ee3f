// The Sinkhorn loops of sinkhorn_kernels_impl.h with 64-byte vectors, built with -mavx512f -mfma;
// used only where the CPU has AVX-512F.
#define RAPL_OT_VECTOR_BYTES 64
#include "shared/ot/sinkhorn_kernels_impl.h"

RAPL_OT_DEFINE_TABLES(avx512, kAvx512)
