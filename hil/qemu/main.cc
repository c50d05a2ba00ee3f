// rapl-hil-qemu-check: checks the results hil/qemu/run brought out of the VM (docs/hil.md, "Real
// kernel: qemu"): per scenario, candump's capture of vcan0 against rapl-arm's own frame log
// (hil/qemu/capture_check.h), and the scenario's outcome.
//
//   rapl-hil-qemu-check <results dir> [--min-scenarios 10] [--strict-timing]
//
// Exit 0 when every bus check passed and every scenario passed, or failed only on the timing
// expectations that TCG emulation on a shared 2-core host cannot hold (docs/hil.md); with
// --strict-timing (or RAPL_QEMU_STRICT_TIMING=1) those fail too.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hil/qemu/capture_check.h"
#include "hil/qemu/verdict.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A log cut by SIGKILL (a scenario timeout) may end in half a line: parse the whole lines.
bool load_log(const fs::path& p, rapl::can::CandumpLog* log, bool* truncated, std::string* error) {
  std::string text = slurp(p);
  *truncated = !text.empty() && text.back() != '\n';
  if (*truncated) text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
  if (text.empty()) {
    *error = p.string() + ": empty or unreadable";
    return false;
  }
  return log->parse(text, p.string(), error);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapl-hil-qemu-check: bus capture vs runtime log, per scenario, from hil/qemu/run"};
  std::string dir;
  int min_scenarios = 1;
  bool strict = std::getenv("RAPL_QEMU_STRICT_TIMING") && std::string(std::getenv("RAPL_QEMU_STRICT_TIMING")) == "1";
  app.add_option("results", dir, "the --out directory of hil/qemu/run")->required();
  app.add_option("--min-scenarios", min_scenarios, "fail unless at least this many scenarios ran");
  app.add_flag("--strict-timing", strict, "timing-only scenario failures fail too");
  CLI11_PARSE(app, argc, argv);

  std::vector<fs::path> scenarios;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && fs::exists(e.path() / "runner.out")) scenarios.push_back(e.path());
  if (ec) {
    std::fprintf(stderr, "rapl-hil-qemu-check: %s: %s\n", dir.c_str(), ec.message().c_str());
    return 2;
  }
  std::sort(scenarios.begin(), scenarios.end());
  int passed = 0, timing = 0, skipped = 0, failed = 0, bus_ok = 0, bus_failed = 0;
  for (const fs::path& sd : scenarios) {
    const std::string name = sd.filename().string();
    const std::string out = slurp(sd / "runner.out");
    if (out.find("PASS " + name + " (skipped)") != std::string::npos) {
      std::printf("SKIP %s (not applicable on SocketCAN)\n", name.c_str());
      ++skipped;
      continue;
    }
    // The runtime log and report rapl-hil-scenario kept (--keep-logs).
    fs::path own, report_path;
    for (const auto& e : fs::directory_iterator(sd)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("rapl-hil-", 0) != 0) continue;
      if (e.path().extension() == ".candump") own = e.path();
      if (e.path().extension() == ".report") report_path = e.path();
    }
    const std::string report = report_path.empty() ? "" : slurp(report_path);
    // 1. The bus.
    bool bus_pass = false;
    std::string error;
    rapl::can::CandumpLog capture, runtime;
    bool cut = false, own_cut = false;
    if (!load_log(sd / "bus.candump", &capture, &cut, &error) || cut) {
      std::printf("  bus FAIL: the candump capture does not parse: %s\n", cut ? "last line cut" : error.c_str());
    } else if (own.empty() || !load_log(own, &runtime, &own_cut, &error)) {
      std::printf("  bus: no runtime log: %s\n", own.empty() ? "rapl-hil-*.candump missing" : error.c_str());
    } else {
      rapl::hil::CaptureCheckOptions o;
      o.allowed_missing = std::strtoull(rapl::hil::report_value(report, "rx_overflows").c_str(), nullptr, 10);
      o.runtime_log_cut = own_cut || report.empty();
      const rapl::hil::CaptureCheck r = rapl::hil::check_capture(capture, runtime, o);
      bus_pass = r.ok;
      std::printf("  bus %s: %s%s\n", r.ok ? "ok" : "FAIL", rapl::hil::format_summary(r).c_str(),
                  own_cut ? " (runtime log cut at the timeout: last partial line ignored)" : "");
      for (const auto& e : r.errors) std::printf("    %s\n", e.c_str());
      if (r.error_count > r.errors.size()) std::printf("    ... %zu errors in all\n", r.error_count);
    }
    (bus_pass ? bus_ok : bus_failed)++;
    // 2. The scenario's own verdict (rapl-hil-scenario's output).
    std::vector<std::string> failed_keys;
    std::istringstream lines(out);
    std::string line;
    bool timed_out = false;
    while (std::getline(lines, line)) {
      if (line.rfind("  FAIL timeout", 0) == 0) timed_out = true;
      else if (line.rfind("  FAIL ", 0) == 0) {
        std::istringstream w(line.substr(7));
        std::string key;
        w >> key;
        failed_keys.push_back(key);
      }
    }
    const bool scenario_pass = out.find("\nPASS " + name + "\n") != std::string::npos || out.rfind("PASS " + name + "\n", 0) == 0;
    const std::string causes = rapl::hil::report_value(report, "causes");
    const std::string arm_log = [&] {
      for (const auto& e : fs::directory_iterator(sd))
        if (e.path().string().size() > 8 && e.path().string().rfind(".arm.log") == e.path().string().size() - 8)
          return slurp(e.path());
      return std::string();
    }();
    // Timing only: every failed expectation is a timing one (hil/qemu/verdict.h) and rapl-arm saw
    // the emulated machine fall behind real time in a way the scenario did not cause.
    const bool timing_only = !scenario_pass && rapl::hil::timing_only_failure(failed_keys, timed_out, report, arm_log, out);
    std::string verdict;
    if (scenario_pass) {
      verdict = "PASS";
      ++passed;
    } else if (timing_only && !strict) {
      verdict = "PASS";
      ++timing;
    } else {
      verdict = "FAIL";
      ++failed;
    }
    if (!bus_pass) verdict = "FAIL";
    std::printf("%s %s", verdict.c_str(), name.c_str());
    if (!scenario_pass) {
      std::printf(" (scenario failed on:");
      for (const auto& k : failed_keys) std::printf(" %s", k.c_str());
      if (timed_out) std::printf(" timeout");
      std::printf("; causes %s%s)", causes.empty() ? "none" : causes.c_str(),
                  timing_only ? "; timing only: rapl-arm saw emulation stalls" : "");
    }
    std::printf("\n");
    if (!scenario_pass && !timing_only) std::printf("---- %s/runner.out ----\n%s", sd.c_str(), out.c_str());
  }
  const int ran = passed + timing + failed;
  std::printf("qemu: %d scenarios on SocketCAN vcan0 (+%d skipped): %d passed, %d passed but for emulation timing, "
              "%d failed; bus capture checks: %d ok, %d failed\n",
              ran, skipped, passed, timing, failed, bus_ok, bus_failed);
  if (ran < min_scenarios) {
    std::printf("qemu: only %d scenarios ran, %d expected\n", ran, min_scenarios);
    return 1;
  }
  return failed == 0 && bus_failed == 0 ? 0 : 1;
}
