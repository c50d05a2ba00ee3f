# rapl_shared_stats: Spearman's rho, Kendall's tau-b, Pearson's r, mean/std, cosine similarity. std only.
add_library(rapl_shared_stats rank_correlation.cc similarity.cc stats_status.cc summary.cc)
target_link_libraries(rapl_shared INTERFACE rapl_shared_stats)
