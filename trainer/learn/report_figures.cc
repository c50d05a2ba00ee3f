#include "trainer/learn/report_figures.h"

#include <cmath>
#include <cstdio>

namespace rapl::learn {

std::string method_color(const std::string& method) {
  if (method == "gt") return "black";
  if (method == "pretrained-ot") return "#4477aa";
  if (method == "tcc") return "#66ccee";
  if (method == "rapl") return "#ee6677";
  if (method == "rlhf") return "#228833";
  if (method == "rapl-last-stage") return "#aa3377";
  if (method == "ceiling:oracle-embedding-ot") return "#999999";
  if (method == "ceiling:linear-probe") return "#555555";
  return "#aa3377";
}

std::string method_label(const std::string& method, int triplets) {
  return triplets ? method + " (" + std::to_string(triplets) + ")" : method;
}

std::vector<report::Series> data_efficiency_series(const std::vector<ExperimentRow>& rows) {
  std::vector<report::Series> series;
  for (const char* method : {"rapl", "rapl-last-stage", "rlhf"}) {
    report::Series s{method, {}, {}, {}, method_color(method)};
    for (const auto& row : rows)
      if (row.method == method) {
        s.x.push_back(row.triplets);
        s.y.push_back(row.rho_mean);
        s.err.push_back(row.rho_std);
      }
    if (!s.x.empty()) series.push_back(s);
  }
  if (series.empty()) return series;
  const std::vector<double> counts = series.front().x;
  for (const auto& row : rows) {
    if (row.triplets != 0) continue;
    report::Series s{row.method, counts, std::vector<double>(counts.size(), row.rho_mean), {}, method_color(row.method)};
    s.line_width = 1.5;
    s.dashed = row.method.rfind("ceiling:", 0) == 0;
    series.push_back(s);
  }
  return series;
}

std::string methods_table_md(const std::vector<ExperimentRow>& rows) {
  std::string md =
      "| method | triplets | Spearman rho (mean +- std over seeds) | Kendall tau (returns) | held-out triplet accuracy "
      "| validation loss / triplet accuracy / return accuracy (RAPL, kept epoch) |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  char line[320];
  for (const auto& row : rows) {
    char validation[64] = "-";
    if (std::isfinite(row.validation_loss))
      std::snprintf(validation, sizeof validation, "%.4f / %.3f / %.3f", row.validation_loss, row.validation_accuracy,
                    row.validation_return_accuracy);
    std::snprintf(line, sizeof line, "| %s | %s | %.3f +- %.3f | %.3f | %.3f | %s |\n", row.method.c_str(),
                  row.triplets ? std::to_string(row.triplets).c_str() : "-", row.rho_mean, row.rho_std,
                  row.tau_mean, row.accuracy_mean, validation);
    md += line;
  }
  return md;
}

nlohmann::ordered_json row_json(const ExperimentRow& row) {
  nlohmann::ordered_json x;
  x["method"] = row.method;
  x["triplets"] = row.triplets;
  x["rho_mean"] = row.rho_mean;
  x["rho_std"] = row.rho_std;
  x["kendall_tau"] = row.tau_mean;
  x["triplet_accuracy"] = row.accuracy_mean;
  if (std::isfinite(row.validation_loss)) {
    x["validation_loss"] = row.validation_loss;
    x["validation_accuracy"] = row.validation_accuracy;
    if (std::isfinite(row.validation_return_accuracy)) x["validation_return_accuracy"] = row.validation_return_accuracy;
  }
  x["rho_by_category"] = nlohmann::ordered_json::object();
  for (const auto& [category, rho] : row.rho_by_category) x["rho_by_category"][category] = rho;
  return x;
}

}  // namespace rapl::learn
