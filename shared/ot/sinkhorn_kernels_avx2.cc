// The Sinkhorn loops of sinkhorn_kernels_impl.h with 32-byte vectors, built with -mavx2 -mfma;
// used only where the CPU has both.
#define RAPL_OT_VECTOR_BYTES 32
#include "shared/ot/sinkhorn_kernels_impl.h"

RAPL_OT_DEFINE_TABLES(avx2, kAvx2)
