// rapl-hil-scenario: runs HIL scenarios by launching the bus, the simulated drives and the
// firmware's arm driver as processes, then checks the driver's report (docs/hil.md).
//
//   rapl-hil-scenario --arm <rapl-arm> --drives <rapl-hil-arm> --vbus <rapl-hil-vbus>
//                     [--bus vbus|socketcan:vcan0] [--tags a,b] [--keep-logs] scenario.scn...
// The bus is chosen by --bus, else by RAPL_HIL_BUS, else the userspace virtual bus.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "hil/scenarios/scenario.h"

extern char** environ;

namespace {

pid_t spawn(const std::vector<std::string>& args, const std::string& out_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!out_path.empty()) {
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  }
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// Waits up to timeout_s; returns the exit status, or -1 on timeout (the process is killed).
int wait_for(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void stop(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGTERM);
  if (wait_for(pid, 3) < 0) std::fprintf(stderr, "rapl-hil-scenario: pid %d needed SIGKILL\n", pid);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapl-hil-scenario: the HIL scenario suite runner"};
  std::string arm, drives, vbus, bus, tags, work = "/tmp";
  std::vector<std::string> files;
  app.add_option("--arm", arm, "path of rapl-arm")->required();
  app.add_option("--drives", drives, "path of rapl-hil-arm")->required();
  app.add_option("--vbus", vbus, "path of rapl-hil-vbus");
  app.add_option("--bus", bus, "vbus (default) or socketcan:<interface>");
  app.add_option("--tags", tags, "run only scenarios with one of these tags (comma separated)");
  app.add_option("--work-dir", work, "where sockets, logs and reports go");
  bool keep_logs = false;
  app.add_flag("--keep-logs", keep_logs, "keep logs, report and bus log of passing scenarios too (hil/qemu/run)");
  app.add_option("scenarios", files, "scenario files")->required();
  CLI11_PARSE(app, argc, argv);
  if (bus.empty() && std::getenv("RAPL_HIL_BUS")) bus = std::getenv("RAPL_HIL_BUS");
  if (bus.empty()) bus = "vbus";
  if (bus != "vbus" && bus.rfind("socketcan:", 0) != 0) {
    std::cerr << "rapl-hil-scenario: --bus must be vbus or socketcan:<interface>\n";
    return 2;
  }
  int failures = 0, ran = 0;
  for (const std::string& file : files) {
    rapl::hil::Scenario sc;
    std::string error;
    const std::string text = slurp(file);
    if (text.empty() || !rapl::hil::parse_scenario(text, file, &sc, &error)) {
      std::cerr << "rapl-hil-scenario: " << (text.empty() ? file + ": empty or unreadable" : error) << "\n";
      ++failures;
      continue;
    }
    if (!tags.empty()) {
      bool hit = false;
      std::stringstream ts(tags);
      std::string t;
      while (std::getline(ts, t, ','))
        for (const auto& x : sc.tags) hit |= x == t;
      if (!hit) continue;
    }
    const std::string kind = bus == "vbus" ? "vbus" : "socketcan";
    if (!sc.buses.empty() && std::find(sc.buses.begin(), sc.buses.end(), kind) == sc.buses.end()) {
      ++ran;
      std::printf("[%s] not applicable on %s (buses:", sc.name.c_str(), bus.c_str());
      for (const auto& b : sc.buses) std::printf(" %s", b.c_str());
      std::printf(")\nPASS %s (skipped)\n", sc.name.c_str());
      continue;
    }
    ++ran;
    const std::string base = work + "/rapl-hil-" + sc.name + "-" + std::to_string(getpid());
    std::string spec = bus;
    pid_t vbus_pid = -1;
    if (bus == "vbus") {
      if (vbus.empty()) {
        std::cerr << "rapl-hil-scenario: --vbus is needed for the virtual bus\n";
        return 2;
      }
      spec = "vbus:" + base + ".sock";
      vbus_pid = spawn({vbus, "--socket", base + ".sock"}, base + ".vbus.log");
    }
    std::vector<std::string> dargs = {drives, "--bus", spec, "--duration-s", std::to_string(sc.timeout_s), "--verbose"};
    for (const auto& f : sc.faults) {
      dargs.push_back("--fault");
      dargs.push_back(f);
    }
    dargs.insert(dargs.end(), sc.drives_args.begin(), sc.drives_args.end());
    const pid_t drives_pid = spawn(dargs, base + ".drives.log");
    std::vector<std::string> aargs = {arm, "--bus", spec, "--report", base + ".report", "--candump", base + ".candump"};
    aargs.insert(aargs.end(), sc.arm_args.begin(), sc.arm_args.end());
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t arm_pid = spawn(aargs, base + ".arm.log");
    const int rc = arm_pid > 0 ? wait_for(arm_pid, sc.timeout_s) : -2;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stop(drives_pid);
    stop(vbus_pid);
    auto report = rapl::hil::parse_report(slurp(base + ".report"));
    // The firmware's own bus log, decoded independently as CANopen.
    rapl::hil::decode_candump_as_canopen(slurp(base + ".candump"), &report);
    bool ok = rc >= 0;
    std::printf("[%s] %s (tags:", sc.name.c_str(), spec.c_str());
    for (const auto& t : sc.tags) std::printf(" %s", t.c_str());
    std::printf(") rapl-arm exit %d after %.1f s\n", rc, secs);
    if (rc == -1) std::printf("  FAIL timeout after %.0f s\n", sc.timeout_s);
    for (const auto& e : sc.expectations) {
      std::string why;
      const bool pass = rapl::hil::check(e, report, &why);
      ok &= pass;
      std::printf("  %s %s %s %s (%s)\n", pass ? "ok  " : "FAIL", e.key.c_str(), e.op.c_str(), e.value.c_str(), why.c_str());
    }
    if (!ok) {
      ++failures;
      std::printf("  logs: %s.{arm,drives,vbus}.log, report %s.report, bus log %s.candump\n", base.c_str(), base.c_str(),
                  base.c_str());
      std::printf("---- rapl-arm output ----\n%s", slurp(base + ".arm.log").c_str());
    } else if (!keep_logs) {
      for (const char* ext : {".sock", ".vbus.log", ".drives.log", ".arm.log", ".report", ".candump"})
        std::remove((base + ext).c_str());
    }
    std::printf("%s %s\n", ok ? "PASS" : "FAIL", sc.name.c_str());
    std::fflush(stdout);
  }
  if (ran == 0) {
    std::printf("no scenario matched\n");
    return 2;
  }
  return failures == 0 ? 0 : 1;
}
