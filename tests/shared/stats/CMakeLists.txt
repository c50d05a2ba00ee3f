rapl_add_test(NAME stats_rank_correlation_test SOURCES rank_correlation_test.cc
  LIBS rapl_shared_stats rapl_shared_random LABELS unit)
rapl_add_test(NAME stats_summary_test SOURCES summary_test.cc LIBS rapl_shared_stats LABELS unit)
rapl_add_test(NAME stats_similarity_test SOURCES similarity_test.cc LIBS rapl_shared_stats LABELS unit)
