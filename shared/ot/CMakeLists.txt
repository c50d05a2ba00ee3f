# rapl_shared_ot: entropic optimal transport (batch and streaming Sinkhorn, cosine cost) and an
# exact assignment solver used as test oracle. Depends on Eigen only. See docs/ot.md.
# The O(n m) loops live in sinkhorn_kernels_*.cc, one translation unit per instruction set
# (no Eigen in them), chosen at run time (sinkhorn_kernels.h).
set(_ot_sources
  cosine_cost.cc
  exact_assignment.cc
  ot_status.cc
  sinkhorn.cc
  sinkhorn_core.cc
  sinkhorn_kernels.cc
  sinkhorn_kernels_vector.cc
  streaming_ot_reward.cc)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND _ot_sources sinkhorn_kernels_avx2.cc sinkhorn_kernels_avx512.cc)
  set_source_files_properties(sinkhorn_kernels_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(sinkhorn_kernels_avx512.cc PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mfma;-Wno-maybe-uninitialized")
endif()
add_library(rapl_shared_ot ${_ot_sources})
target_link_libraries(rapl_shared_ot PUBLIC Eigen3::Eigen)
target_link_libraries(rapl_shared INTERFACE rapl_shared_ot)
