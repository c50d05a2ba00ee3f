// The Sinkhorn loops of sinkhorn_kernels_impl.h with 16-byte vectors: the baseline ISA (SSE2 on
// x86-64, NEON on aarch64).
#define RAPL_OT_VECTOR_BYTES 16
#include "shared/ot/sinkhorn_kernels_impl.h"

RAPL_OT_DEFINE_TABLES(vector, kVector)
