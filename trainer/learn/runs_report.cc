#include "trainer/learn/runs_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "trainer/io/atomic_file.h"
#include "trainer/learn/report_figures.h"
#include "trainer/report/plot.h"

namespace rapl::learn {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The summary's columns and figure's bars, in this order, with the figure's bar label; a method
// no run has is left out.
struct Column {
  const char* method;
  const char* short_name;
};
const Column kColumns[] = {{"rapl", "rapl"},         {"rapl-last-stage", "variant"},
                           {"rlhf", "rlhf"},         {"pretrained-ot", "ot"},
                           {"tcc", "tcc"},           {"ceiling:oracle-embedding-ot", "oracle"},
                           {"ceiling:linear-probe", "probe"}};

[[noreturn]] void bad(const fs::path& file, const std::string& where, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + where + what);
}

const json& field(const json& j, const char* key, const fs::path& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) bad(file, where, std::string("has no \"") + key + "\"");
  return j.at(key);
}

double number(const json& j, const char* key, const fs::path& file, const std::string& where) {
  const json& v = field(j, key, file, where);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) bad(file, where, std::string("\"") + key + "\" is not a number");
  return v.get<double>();
}

int integer(const json& j, const char* key, const fs::path& file, const std::string& where) {
  const json& v = field(j, key, file, where);
  if (!v.is_number_integer()) bad(file, where, std::string("\"") + key + "\" is not an integer");
  return v.get<int>();
}

std::string text(const json& j, const char* key, const fs::path& file, const std::string& where) {
  const json& v = field(j, key, file, where);
  if (!v.is_string()) bad(file, where, std::string("\"") + key + "\" is not a string");
  return v.get<std::string>();
}

// A run's name as a file name part: anything but letters, digits, '.', '-' and '_' becomes '_'.
std::string file_part(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  return out;
}

std::string cell(const ExperimentRow* row) {
  if (!row) return "-";
  char b[64];
  if (row->triplets) std::snprintf(b, sizeof b, "%.3f +- %.3f (%d)", row->rho_mean, row->rho_std, row->triplets);
  else std::snprintf(b, sizeof b, "%.3f", row->rho_mean);
  return b;
}

}  // namespace

std::map<std::string, const ExperimentRow*> largest_rows(const RunReport& run) {
  std::map<std::string, const ExperimentRow*> out;
  for (const auto& row : run.rows) {
    const auto it = out.find(row.method);
    if (it == out.end() || row.triplets > it->second->triplets) out[row.method] = &row;
  }
  return out;
}

RunReport read_run_report(const fs::path& run) {
  if (!fs::exists(run)) throw std::runtime_error(run.string() + ": does not exist");
  const fs::path file = fs::is_directory(run) ? run / "report.json" : run;
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open (is it a rapl eval --out folder?)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
  RunReport r;
  r.source = fs::weakly_canonical(file);
  r.name = r.source.parent_path().filename().string();
  r.train_set = text(j, "train_set", file, "");
  r.eval_set = text(j, "eval_set", file, "");
  if (j.contains("eval_demos")) r.eval_demos = text(j, "eval_demos", file, "");
  r.heldout_videos = integer(j, "heldout_videos", file, "");
  r.seeds = integer(j, "seeds", file, "");
  const json& rows = field(j, "rows", file, "");
  if (!rows.is_array() || rows.empty()) bad(file, "", "\"rows\" is not a list of rows");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string where = "rows[" + std::to_string(i) + "] ";
    const json& x = rows[i];
    ExperimentRow row;
    row.method = text(x, "method", file, where);
    row.triplets = integer(x, "triplets", file, where);
    row.rho_mean = number(x, "rho_mean", file, where);
    row.rho_std = number(x, "rho_std", file, where);
    row.tau_mean = number(x, "kendall_tau", file, where);
    row.accuracy_mean = number(x, "triplet_accuracy", file, where);
    if (x.contains("validation_loss")) {
      row.validation_loss = number(x, "validation_loss", file, where);
      row.validation_accuracy = number(x, "validation_accuracy", file, where);
      if (x.contains("validation_return_accuracy"))
        row.validation_return_accuracy = number(x, "validation_return_accuracy", file, where);
    }
    if (x.contains("rho_by_category")) {
      const json& c = x.at("rho_by_category");
      if (!c.is_object()) bad(file, where, "\"rho_by_category\" is not an object");
      for (const auto& [category, v] : c.items()) row.rho_by_category[category] = number(c, category.c_str(), file, where + "rho_by_category ");
    }
    r.rows.push_back(std::move(row));
  }
  return r;
}

std::vector<RunReport> named_runs(std::vector<RunReport> runs) {
  std::map<fs::path, std::size_t> seen;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto [it, fresh] = seen.emplace(runs[i].source, i);
    if (!fresh) throw std::invalid_argument("rapl report: " + runs[i].source.string() + " is given twice");
  }
  // Each run's name is the last `depth` components of its folder; a name two runs share takes
  // one more parent until none does (distinct canonical sources always end up distinct).
  std::vector<int> depth(runs.size(), 1);
  const auto name_of = [&](std::size_t i) {
    std::vector<std::string> parts;
    for (const auto& part : runs[i].source.parent_path()) parts.push_back(part.string());
    std::string name;
    const std::size_t from = parts.size() > static_cast<std::size_t>(depth[i]) ? parts.size() - depth[i] : 0;
    for (std::size_t k = from; k < parts.size(); ++k)
      if (parts[k] != "/") name += (name.empty() ? "" : "/") + parts[k];
    return name;
  };
  for (bool clash = true; clash;) {
    clash = false;
    std::map<std::string, std::vector<std::size_t>> by_name;
    for (std::size_t i = 0; i < runs.size(); ++i) by_name[name_of(i)].push_back(i);
    for (const auto& [name, members] : by_name)
      if (members.size() > 1)
        for (std::size_t i : members)
          if (static_cast<std::size_t>(depth[i]) < 64) ++depth[i], clash = true;
  }
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].name = name_of(i);
  return runs;
}

void write_runs_report(const std::vector<RunReport>& given, const fs::path& out) {
  if (given.empty()) throw std::invalid_argument("rapl report: no run given");
  const std::vector<RunReport> runs = named_runs(given);
  if (fs::exists(out)) throw std::runtime_error(out.string() + ": already exists; nothing was written");
  const fs::path tmp = io::temp_sibling(out);
  io::TempGuard guard(tmp);
  fs::create_directories(tmp);

  std::vector<std::map<std::string, const ExperimentRow*>> largest;  // per run
  for (const auto& run : runs) largest.push_back(largest_rows(run));
  std::vector<Column> columns;  // those some run has, in kColumns' order
  for (const Column& c : kColumns)
    if (std::any_of(largest.begin(), largest.end(), [&](const auto& rows) { return rows.count(c.method) > 0; }))
      columns.push_back(c);

  // The summary figure: per run an empty slot labelled with its name, then each method at its
  // largest count under a short name (the colours are the methods' in every figure).
  std::vector<report::Bar> bars;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    bars.push_back({"[" + runs[r].name + "]", std::numeric_limits<double>::quiet_NaN(), 0, ""});
    for (const Column& c : columns) {
      const auto it = largest[r].find(c.method);
      if (it == largest[r].end()) continue;
      const ExperimentRow& row = *it->second;
      bars.push_back({method_label(c.short_name, row.triplets), row.rho_mean,
                      std::isfinite(row.rho_std) ? row.rho_std : 0.0, method_color(c.method)});
    }
  }
  const int width = std::max(900, 34 * static_cast<int>(bars.size()) + 200);
  report::bar_plot(tmp / "rho-by-run.png", {"Spearman rho per run and method (held-out videos)", "", "mean per-video Spearman rho", width, 620}, bars);

  nlohmann::ordered_json j;
  j["runs"] = nlohmann::ordered_json::array();
  std::ofstream md(tmp / "report.md");
  md << "# RAPL evaluation runs\n\n"
     << runs.size() << " `rapl eval` runs; mean per-video Spearman rho on each run's held-out videos, +- std over its "
        "seeds. The summary gives each method at its largest triplet count (in brackets); rows `ceiling:*` use "
        "ground truth and are not methods.\n\n"
     << "| run | trained on | scored on | held-out videos | seeds |";
  for (const Column& c : columns) md << " " << c.method << " |";
  md << "\n| --- | --- | --- | --- | --- |";
  for (std::size_t i = 0; i < columns.size(); ++i) md << " --- |";
  md << "\n";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const RunReport& run = runs[r];
    md << "| " << run.name << " | `" << run.train_set << "` | `" << run.eval_set << "` | " << run.heldout_videos
       << " | " << run.seeds << " |";
    for (const Column& c : columns) {
      const auto it = largest[r].find(c.method);
      md << " " << cell(it == largest[r].end() ? nullptr : it->second) << " |";
    }
    md << "\n";
  }
  md << "\n![rho per run](rho-by-run.png)\n\nEvery run's methods at their largest triplet count "
        "(error bars: std over seeds; grey: the ceilings).\n";

  for (const auto& run : runs) {
    md << "\n## " << run.name << "\n\nFrom `" << run.source.string() << "`: trained on `" << run.train_set
       << "`, scored on " << run.heldout_videos << " held-out videos of `" << run.eval_set << "`";
    if (!run.eval_demos.empty()) md << " against `" << run.eval_demos << "`";
    md << ", " << run.seeds << " seeds.\n\n" << methods_table_md(run.rows);
    std::set<int> counts;
    for (const auto& row : run.rows)
      if (row.triplets) counts.insert(row.triplets);
    if (counts.size() >= 2) {
      const std::string file = "data-efficiency-" + file_part(run.name) + ".png";
      report::line_plot(tmp / file, {run.name + ": Spearman rho vs number of triplets", "triplets", "mean per-video Spearman rho", 900, 500},
                        data_efficiency_series(run.rows));
      md << "\n![" << run.name << " data efficiency](" << file << ")\n";
    }
    nlohmann::ordered_json x;
    x["name"] = run.name;
    x["source"] = run.source.string();
    x["train_set"] = run.train_set;
    x["eval_set"] = run.eval_set;
    if (!run.eval_demos.empty()) x["eval_demos"] = run.eval_demos;
    x["heldout_videos"] = run.heldout_videos;
    x["seeds"] = run.seeds;
    x["rows"] = nlohmann::ordered_json::array();
    for (const auto& row : run.rows) x["rows"].push_back(row_json(row));
    j["runs"].push_back(x);
  }
  md.close();
  if (!md) throw std::runtime_error(out.string() + ": cannot write report.md");
  io::write_file_atomic(tmp / "report.json", j.dump(2) + "\n");
  io::commit_directory(tmp, out, false);
  guard.release();
}

}  // namespace rapl::learn
