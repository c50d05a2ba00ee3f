#include "trainer/report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "trainer/io/atomic_file.h"

namespace rapl::report {
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A number for a gnuplot data file; non-finite values become the "missing" marker.
std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

// The temporary folder one plot is made in (removed on scope exit).
struct PlotDir {
  explicit PlotDir(const fs::path& png) : dir(io::temp_sibling(png)), guard(dir) {
    fs::create_directories(dir);
  }
  fs::path dir;
  io::TempGuard guard;
};

// Renders `body` (everything after terminal and output) into `png`.
void render(const fs::path& png, const PlotDir& d, const PlotSpec& spec, const std::string& body) {
  {
    std::ofstream script(d.dir / "plot.gp");
    script << "set terminal pngcairo size " << spec.width << "," << spec.height
           << " enhanced font 'Sans,10'\n"
           << "set output " << quoted((d.dir / "out.png").string()) << "\n"
           << "set datafile missing \"NaN\"\n"
           << body;
    if (!script) throw std::runtime_error(png.string() + ": cannot write the gnuplot script");
  }
  const std::string cmd = "gnuplot " + shell_quoted((d.dir / "plot.gp").string()) + " 2>" +
                          shell_quoted((d.dir / "gnuplot.err").string());
  if (std::system(cmd.c_str()) != 0 || !fs::exists(d.dir / "out.png") || fs::file_size(d.dir / "out.png") == 0) {
    std::ifstream err(d.dir / "gnuplot.err");
    const std::string why((std::istreambuf_iterator<char>(err)), {});
    throw std::runtime_error(png.string() + ": gnuplot failed (is gnuplot installed? scripts/bootstrap installs it): " + why);
  }
  std::error_code ec;
  fs::rename(d.dir / "out.png", png, ec);
  if (ec) throw std::runtime_error(png.string() + ": cannot rename into place: " + ec.message());
}

void check_size(const char* what, const PlotSpec& spec) {
  if (spec.width < 16 || spec.height < 16)
    throw std::invalid_argument(std::string(what) + ": image size " + std::to_string(spec.width) + "x" +
                                std::to_string(spec.height) + " is too small");
}

}  // namespace

void line_plot(const fs::path& png, const PlotSpec& spec, const std::vector<Series>& series) {
  if (series.empty()) throw std::invalid_argument("line_plot: no series");
  check_size("line_plot", spec);
  for (const Series& s : series) {
    if (s.x.size() != s.y.size() || (!s.err.empty() && s.err.size() != s.y.size()))
      throw std::invalid_argument("line_plot: series '" + s.name + "' has mismatched lengths");
    if (s.x.empty()) throw std::invalid_argument("line_plot: series '" + s.name + "' has no points");
  }
  const PlotDir d(png);
  std::ostringstream gp;
  gp << "set title " << quoted(spec.title) << "\n"
     << "set xlabel " << quoted(spec.xlabel) << "\nset ylabel " << quoted(spec.ylabel) << "\n"
     << "set grid\nset key outside right noenhanced\n"
     << "set offsets 0, 0, graph 0.03, graph 0.03\n";  // lines at the range's ends stay visible
  if (spec.logy) gp << "set logscale y\n";
  if (spec.ymin < spec.ymax) gp << "set yrange [" << num(spec.ymin) << ":" << num(spec.ymax) << "]\n";
  gp << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const fs::path data = d.dir / ("series" + std::to_string(i) + ".dat");
    std::ofstream out(data);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      out << num(s.x[k]) << " " << num(s.y[k]);
      if (!s.err.empty()) out << " " << num(s.err[k]);
      out << "\n";
    }
    gp << (i ? ", " : "") << quoted(data.string())
       << (s.err.empty() ? " using 1:2 with lines" : " using 1:2:3 with yerrorlines")
       << " lw " << s.line_width;
    if (!s.color.empty()) gp << " lc rgb " << quoted(s.color);
    if (s.dashed) gp << " dt 2";
    gp << " title " << quoted(s.name);
  }
  gp << "\n";
  render(png, d, spec, gp.str());
}

void heatmap(const fs::path& png, const PlotSpec& spec, const std::vector<HeatmapPanel>& panels, int columns) {
  if (panels.empty()) throw std::invalid_argument("heatmap: no panel");
  if (columns < 1) throw std::invalid_argument("heatmap: columns must be >= 1");
  check_size("heatmap", spec);
  for (const HeatmapPanel& p : panels) {
    if (p.z.empty() || p.z.front().empty())
      throw std::invalid_argument("heatmap: panel '" + p.title + "' has an empty matrix");
    for (std::size_t r = 0; r < p.z.size(); ++r) {
      if (p.z[r].size() != p.z.front().size())
        throw std::invalid_argument("heatmap: panel '" + p.title + "' is ragged (row " + std::to_string(r) +
                                    " has " + std::to_string(p.z[r].size()) + " values, row 0 has " +
                                    std::to_string(p.z.front().size()) + ")");
      for (double v : p.z[r])
        if (!std::isfinite(v))
          throw std::invalid_argument("heatmap: panel '" + p.title + "' has a non-finite value in row " +
                                      std::to_string(r));
    }
  }
  const PlotDir d(png);
  const int cols = std::min<int>(columns, static_cast<int>(panels.size()));
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  std::ostringstream gp;
  // A perceptually ordered dark-to-light palette (after matplotlib's magma).
  gp << "set palette defined (0 '#000004', 1 '#3b0f70', 2 '#8c2981', 3 '#de4968', 4 '#fe9f6d', 5 '#fcfdbf')\n"
     << "set xlabel " << quoted(spec.xlabel) << "\nset ylabel " << quoted(spec.ylabel) << "\n"
     << "set tics out nomirror\nset colorbox\n"
     << "set multiplot layout " << rows << "," << cols << " title " << quoted(spec.title) << " noenhanced\n";
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const HeatmapPanel& p = panels[i];
    const fs::path data = d.dir / ("panel" + std::to_string(i) + ".dat");
    std::ofstream out(data);
    for (const auto& row : p.z) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? " " : "") << num(row[c]);
      out << "\n";
    }
    gp << "set title " << quoted(p.title) << " noenhanced\n"
       << "set xrange [-0.5:" << p.z.front().size() - 0.5 << "]\n"
       << "set yrange [" << p.z.size() - 0.5 << ":-0.5]\n"  // row 0 at the top
       << "plot " << quoted(data.string()) << " matrix with image notitle\n";
  }
  gp << "unset multiplot\n";
  render(png, d, spec, gp.str());
}

void bar_plot(const fs::path& png, const PlotSpec& spec, const std::vector<Bar>& bars) {
  if (bars.empty()) throw std::invalid_argument("bar_plot: no bar");
  check_size("bar_plot", spec);
  double lo = 0, hi = 0;
  for (const Bar& b : bars) {
    if (b.err < 0 || std::isnan(b.err))
      throw std::invalid_argument("bar_plot: bar '" + b.label + "' has a negative error");
    if (!std::isfinite(b.value)) continue;
    lo = std::min(lo, b.value - b.err);
    hi = std::max(hi, b.value + b.err);
  }
  if (hi - lo < 1e-12) hi = lo + 1;
  const double pad = 0.05 * (hi - lo);
  const PlotDir d(png);
  const fs::path data = d.dir / "bars.dat";
  {
    std::ofstream out(data);
    for (std::size_t i = 0; i < bars.size(); ++i) {
      std::string label = bars[i].label;
      std::replace(label.begin(), label.end(), '"', '\'');
      out << i << " \"" << label << "\" " << num(bars[i].value) << " "
          << (bars[i].err > 0 ? num(bars[i].err) : "NaN") << "\n";
    }
  }
  std::ostringstream gp;
  gp << "set title " << quoted(spec.title) << "\n"
     << "set xlabel " << quoted(spec.xlabel) << "\nset ylabel " << quoted(spec.ylabel) << "\n"
     << "set style fill solid 0.8 border rgb 'black'\nset boxwidth 0.7\n"
     << "set grid ytics\nset xzeroaxis lt -1\nset xtics rotate by 30 right nomirror noenhanced\n"
     << "set xrange [-0.6:" << bars.size() - 0.4 << "]\n"
     << "set yrange [" << lo - (lo < 0 ? pad : 0) << ":" << hi + pad << "]\n"
     << "plot " << quoted(data.string()) << " using 1:3:xtic(2) with boxes lc rgb '#4477aa' notitle";
  for (std::size_t i = 0; i < bars.size(); ++i)  // each bar over the default one, in its colour
    if (!bars[i].color.empty())
      gp << ", " << quoted(data.string()) << " every ::" << i << "::" << i << " using 1:3 with boxes lc rgb "
         << quoted(bars[i].color) << " notitle";
  gp << ", " << quoted(data.string()) << " using 1:3:4 with yerrorbars lc rgb 'black' lw 1.5 pt 7 ps 0.4 notitle\n";
  render(png, d, spec, gp.str());
}

}  // namespace rapl::report
