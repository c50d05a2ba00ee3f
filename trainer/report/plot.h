#pragma once
/// @file
/// PNG plots through gnuplot (pngcairo): line plots, heat maps and bar charts. The data and
/// script go to a temporary folder, gnuplot renders to a temporary file, which is renamed over
/// the target, so a failed plot never leaves a half-written PNG in place.
#include <filesystem>
#include <string>
#include <vector>

namespace rapl::report {

struct Series {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> err;  ///< optional error bars (same length as y), drawn when present
  std::string color = {};   ///< gnuplot colour ("black", "#1f77b4"); empty: gnuplot's cycle
  double line_width = 2;
  bool dashed = false;
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  int width = 800, height = 500;  ///< pixels
  bool logy = false;
  double ymin = 0, ymax = 0;  ///< fixed y range when ymin < ymax; otherwise automatic
};

/// Line plot of the series. @throws std::invalid_argument when there is no series, a series has
/// no points or mismatched lengths; std::runtime_error naming the file when gnuplot fails or
/// is missing.
void line_plot(const std::filesystem::path& png, const PlotSpec& spec,
               const std::vector<Series>& series);

/// One heat map: `z[row][col]`, drawn as a matrix (row 0 at the top, columns along x).
struct HeatmapPanel {
  std::string title;
  std::vector<std::vector<double>> z;
};

/// Heat maps (gnuplot `with image`, one colour scale per panel) laid out in a grid of
/// `columns` panels per row, in order; `spec.xlabel` labels the columns, `spec.ylabel` the rows
/// of every panel, `spec.title` the whole figure, `spec.width`/`height` the whole PNG.
/// @throws std::invalid_argument for no panel, an empty or ragged matrix, a non-finite value
/// or columns < 1; std::runtime_error naming the file when gnuplot fails.
void heatmap(const std::filesystem::path& png, const PlotSpec& spec,
             const std::vector<HeatmapPanel>& panels, int columns = 1);

struct Bar {
  std::string label;
  double value = 0;
  double err = 0;           ///< half-length of the error bar (0: none drawn)
  std::string color = {};   ///< gnuplot colour ("grey", "#4477aa"); empty: "#4477aa"
};

/// Vertical bars with error bars, in order, labelled on the x axis. A NaN value leaves its slot
/// empty. @throws std::invalid_argument when there is no bar or an error is negative;
/// std::runtime_error naming the file when gnuplot fails.
void bar_plot(const std::filesystem::path& png, const PlotSpec& spec, const std::vector<Bar>& bars);

}  // namespace rapl::report
