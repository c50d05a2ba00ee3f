#pragma once
/// @file
/// What `rapl eval`'s report and `rapl report` draw the same way: a colour and a label per
/// method, the methods table, a row's JSON and the data-efficiency figure's series.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trainer/learn/experiment.h"
#include "trainer/report/plot.h"

namespace rapl::learn {

/// One colour per method in every figure (Paul Tol's bright scheme; GT black, ceilings grey).
std::string method_color(const std::string& method);

/// "rapl (150)" for a method trained on triplets, the name alone for one that uses none (0).
std::string method_label(const std::string& method, int triplets);

/// The data-efficiency figure: mean ρ (error bars: std over seeds) of rapl, rapl-last-stage and
/// rlhf against the triplet count, then every row without triplets as a flat line over the
/// first method's counts (the ceilings dashed). Empty when no row is trained on triplets.
std::vector<report::Series> data_efficiency_series(const std::vector<ExperimentRow>& rows);

/// The Markdown table of the rows: method, triplets, rho mean +- std, Kendall tau, held-out
/// triplet accuracy, and RAPL's validation figures ("-" for the other methods).
std::string methods_table_md(const std::vector<ExperimentRow>& rows);

/// A row's figures as report.json holds them: method, triplets, rho_mean, rho_std, kendall_tau,
/// triplet_accuracy, the validation figures when finite, rho_by_category.
nlohmann::ordered_json row_json(const ExperimentRow& row);

}  // namespace rapl::learn
