# rapl_firmware_nn: int8 kernels (header-only scalar references in reference/, AVX2 and AVX-512
# VNNI paths on x86-64 chosen at run time, NEON on aarch64) and the encoder executor that runs an
# artifact's graph from one arena sized at init (docs/int8.md). Depends on shared/ only.
set(_nn_sources kernels.cc kernels_reference.cc encoder.cc)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND _nn_sources kernels_avx2.cc kernels_avx512_vnni.cc)
  # The ISA is set by `#pragma GCC target` after each file's includes, not by -m flags: library
  # headers then stay baseline code, so no weak copy of one of their inline functions carries
  # AVX2/AVX-512 instructions into other translation units (unoptimised builds emit such copies).
  set_source_files_properties(kernels_avx512_vnni.cc PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
  # (GCC 12 warns about _mm512_undefined_* inside its own avx512fintrin.h: a known false positive.)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  list(APPEND _nn_sources kernels_neon.cc)
endif()
add_library(rapl_firmware_nn ${_nn_sources})
target_link_libraries(rapl_firmware_nn PUBLIC rapl_shared_artifact rapl_shared_quant)
