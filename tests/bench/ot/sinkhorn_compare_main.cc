// ot_sinkhorn_compare: the C++ half of tests/bench/ot/sinkhorn_vs_pot.py (run by hand).
//
//   ot_sinkhorn_compare write-inputs OUT_DIR [--n 50] [--m 50] [--d 32] [--seed 1]
//       writes x.txt (n x d), y.txt (m x d) from rapl::Rng and cost.txt (n x m cosine cost).
//   ot_sinkhorn_compare solve IN_DIR [--epsilon 0.1] [--tolerance 1e-9] [--max-iterations 10000]
//                       [--repeat 2000] [--epsilon-scaling 0|1] [--float]
//       solves OT on IN_DIR/cost.txt, writes IN_DIR/plan_rapl.txt and prints one line of
//       key=value timings (median microseconds over --repeat runs): solve from the cost matrix,
//       and end to end from the embeddings (cosine cost + solve).
//   ot_sinkhorn_compare streaming [--frames 50] [--demos 10] [--ref-frames 50] [--d 32]
//                       [--epsilon 0.1] [--episodes 200] [--float]
//       per-frame latency percentiles of StreamingOtReward::push_frame.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "shared/ot/cosine_cost.h"
#include "shared/ot/sinkhorn.h"
#include "shared/ot/sinkhorn_kernels.h"
#include "shared/ot/streaming_ot_reward.h"
#include "shared/random/rng.h"

namespace {

using rapl::ot::Matrix;
using Clock = std::chrono::steady_clock;

std::map<std::string, std::string> parse_flags(int argc, char** argv, int first) {
  std::map<std::string, std::string> flags;
  for (int i = first; i < argc; ++i) {
    if (std::strncmp(argv[i], "--", 2) != 0) {
      std::cerr << "unexpected argument: " << argv[i] << "\n";
      std::exit(2);
    }
    const std::string key(argv[i] + 2);
    if (key == "float") {
      flags[key].assign(1, '1');
    } else if (i + 1 < argc) {
      flags[key] = argv[++i];
    } else {
      std::cerr << "missing value for --" << key << "\n";
      std::exit(2);
    }
  }
  return flags;
}

double flag(const std::map<std::string, std::string>& f, const std::string& k, double fallback) {
  const auto it = f.find(k);
  return it == f.end() ? fallback : std::stod(it->second);
}

void write_matrix(const std::string& path, const Matrix<double>& m) {
  std::ofstream out(path);
  char buf[64];
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", m(i, j));
      out << (j ? " " : "") << buf;
    }
    out << "\n";
  }
  if (!out) {
    std::cerr << "cannot write " << path << "\n";
    std::exit(1);
  }
}

Matrix<double> read_matrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cannot read " << path << "\n";
    std::exit(1);
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<double> row;
    double v;
    while (ss >> v) row.push_back(v);
    if (!row.empty()) rows.push_back(row);
  }
  Matrix<double> m(rows.size(), rows.empty() ? 0 : rows[0].size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != static_cast<std::size_t>(m.cols())) {
      std::cerr << path << ": ragged row " << i << "\n";
      std::exit(1);
    }
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(i, j) = rows[i][j];
  }
  return m;
}

Matrix<double> gaussian(rapl::Rng& rng, int n, int d) {
  Matrix<double> x(n, d);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k) x(i, k) = rng.normal();
  return x;
}

Matrix<double> trajectory(rapl::Rng& rng, int n, int d) {
  Matrix<double> x(n, d);
  for (int k = 0; k < d; ++k) x(0, k) = rng.normal();
  for (int i = 1; i < n; ++i)
    for (int k = 0; k < d; ++k) x(i, k) = x(i - 1, k) + 0.3 * rng.normal();
  return x;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()));
  return v[k];
}

int write_inputs(const std::string& dir, const std::map<std::string, std::string>& f) {
  const int n = static_cast<int>(flag(f, "n", 50)), m = static_cast<int>(flag(f, "m", 50));
  const int d = static_cast<int>(flag(f, "d", 32));
  rapl::Rng rng(static_cast<std::uint64_t>(flag(f, "seed", 1)));
  const Matrix<double> x = gaussian(rng, n, d), y = gaussian(rng, m, d);
  Matrix<double> cost;
  if (rapl::ot::cosine_cost<double>(x, y, &cost) != rapl::ot::OtStatus::kOk) return 1;
  write_matrix(dir + "/x.txt", x);
  write_matrix(dir + "/y.txt", y);
  write_matrix(dir + "/cost.txt", cost);
  return 0;
}

template <class Scalar>
int solve(const std::string& dir, const std::map<std::string, std::string>& f) {
  const Matrix<Scalar> x = read_matrix(dir + "/x.txt").cast<Scalar>();
  const Matrix<Scalar> y = read_matrix(dir + "/y.txt").cast<Scalar>();
  const Matrix<Scalar> cost = read_matrix(dir + "/cost.txt").cast<Scalar>();
  rapl::ot::SinkhornParams p;
  p.epsilon = flag(f, "epsilon", 0.1);
  p.tolerance = std::max(flag(f, "tolerance", 1e-9), sizeof(Scalar) == 8 ? 0.0 : 1e-6);
  p.max_iterations = static_cast<int>(flag(f, "max-iterations", 10000));
  p.epsilon_scaling = flag(f, "epsilon-scaling", 0) != 0;
  const int repeat = static_cast<int>(flag(f, "repeat", 2000));
  rapl::ot::SinkhornSolver<Scalar> solver(p);
  rapl::ot::SinkhornResult<Scalar> r;
  if (solver.solve_cost(cost, &r) != rapl::ot::OtStatus::kOk) {
    std::cerr << "solve failed: " << rapl::ot::ot_status_message(r.status) << "\n";
    return 1;
  }
  write_matrix(dir + "/plan_rapl.txt", r.plan.template cast<double>());
  std::vector<double> t_cost, t_e2e;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = Clock::now();
    solver.solve_cost(cost, &r);
    const auto t1 = Clock::now();
    solver.solve(x, y, &r);
    const auto t2 = Clock::now();
    t_cost.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    t_e2e.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
  }
  std::printf("rapl_solve_us=%.3f rapl_end_to_end_us=%.3f iterations=%d converged=%d "
              "marginal_error=%.3g total_cost=%.15g isa=%s\n",
              median(t_cost), median(t_e2e), r.iterations, r.converged ? 1 : 0, r.marginal_error,
              static_cast<double>(r.total_cost),
              rapl::ot::detail::to_string(rapl::ot::detail::best_ot_isa()));
  return 0;
}

template <class Scalar>
int streaming_impl(const std::map<std::string, std::string>& f) {
  const int frames = static_cast<int>(flag(f, "frames", 50));
  const int demos = static_cast<int>(flag(f, "demos", 10));
  const int ref_frames = static_cast<int>(flag(f, "ref-frames", 50));
  const int d = static_cast<int>(flag(f, "d", 32));
  const int episodes = static_cast<int>(flag(f, "episodes", 200));
  rapl::ot::SinkhornParams p;
  p.epsilon = flag(f, "epsilon", 0.1);
  p.tolerance = flag(f, "tolerance", sizeof(Scalar) == 8 ? 1e-9 : 1e-6);
  p.max_iterations = static_cast<int>(flag(f, "max-iterations", 1000));
  rapl::Rng rng(7);
  std::vector<Matrix<Scalar>> refs;
  for (int k = 0; k < demos; ++k) refs.push_back(trajectory(rng, ref_frames, d).cast<Scalar>());
  const Matrix<Scalar> video = trajectory(rng, frames, d).transpose().cast<Scalar>();
  rapl::ot::StreamingOtReward<Scalar> stream;
  if (stream.init(refs, frames, p) != rapl::ot::OtStatus::kOk) return 1;
  std::vector<double> latency, last_frame;
  rapl::ot::StreamingFrameReward<Scalar> r;
  int max_iterations = 0, not_converged = 0;
  for (int e = 0; e < episodes; ++e) {
    stream.reset();
    for (int i = 0; i < frames; ++i) {
      const auto t0 = Clock::now();
      stream.push_frame(std::span<const Scalar>(video.data() + static_cast<std::size_t>(i) * d, d), &r);
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      latency.push_back(us);
      if (i == frames - 1) last_frame.push_back(us);
      max_iterations = std::max(max_iterations, r.iterations);
      not_converged += r.converged ? 0 : 1;
    }
  }
  std::printf("scalar=%s frames=%d demos=%d ref_frames=%d d=%d epsilon=%g per_frame_us_p50=%.2f "
              "p99=%.2f max=%.2f last_frame_us_p50=%.2f last_frame_p99=%.2f max_iterations=%d "
              "frames_not_converged=%d\n",
              sizeof(Scalar) == 8 ? "double" : "float", frames, demos, ref_frames, d, p.epsilon,
              percentile(latency, 0.5), percentile(latency, 0.99),
              *std::max_element(latency.begin(), latency.end()), percentile(last_frame, 0.5),
              percentile(last_frame, 0.99), max_iterations, not_converged);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: ot_sinkhorn_compare write-inputs DIR | solve DIR | streaming [flags]\n";
    return 2;
  }
  const std::string mode = argv[1];
  if (mode == "write-inputs" && argc >= 3) return write_inputs(argv[2], parse_flags(argc, argv, 3));
  if (mode == "solve" && argc >= 3) {
    const auto f = parse_flags(argc, argv, 3);
    return f.count("float") ? solve<float>(argv[2], f) : solve<double>(argv[2], f);
  }
  if (mode == "streaming") {
    const auto f = parse_flags(argc, argv, 2);
    return f.count("float") ? streaming_impl<float>(f) : streaming_impl<double>(f);
  }
  std::cerr << "unknown mode " << mode << "\n";
  return 2;
}
