rapl_add_test(NAME ot_cosine_cost_test SOURCES cosine_cost_test.cc
  LIBS rapl_shared_ot rapl_shared_random LABELS unit)
rapl_add_test(NAME ot_exact_assignment_test SOURCES exact_assignment_test.cc
  LIBS rapl_shared_ot rapl_shared_random LABELS unit)
rapl_add_test(NAME ot_sinkhorn_test SOURCES sinkhorn_test.cc
  LIBS rapl_shared_ot rapl_shared_random LABELS unit)
rapl_add_test(NAME ot_streaming_ot_reward_test SOURCES streaming_ot_reward_test.cc
  LIBS rapl_shared_ot rapl_shared_random LABELS unit)
# Counts allocations (tests/support/allocation_guard.h) in the per-frame path.
rapl_add_test(NAME ot_streaming_allocation_test SOURCES streaming_allocation_test.cc
  LIBS rapl_shared_ot rapl_shared_random rapl_test_allocation_guard LABELS unit)
# Every instruction set's Sinkhorn loops against the scalar reference (run for each available ISA).
rapl_add_test(NAME ot_sinkhorn_kernels_test SOURCES sinkhorn_kernels_test.cc
  LIBS rapl_shared_ot rapl_shared_random LABELS unit)
