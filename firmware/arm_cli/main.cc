// rapl-arm: runs the CiA 402 arm driver on a CAN bus in real time: boot, configure, enable,
// follow a smooth trajectory, react to faults (quick stop) and optionally recover; prints a
// key=value report (used by the HIL scenario suite, docs/hil.md).
#include <CLI/CLI.hpp>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "firmware/can/candump_log.h"
#include "firmware/can/transport_factory.h"
#include "firmware/cia402/cia402_arm.h"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::int64_t mono_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
std::int64_t thread_cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
void sleep_until_us(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000), static_cast<long>(t % 1000000) * 1000};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !g_stop) {
  }
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

struct Report {
  std::ostringstream out;
  template <typename T>
  void kv(const char* k, const T& v) {
    out << k << "=" << v << "\n";
  }
};

void print_event(const rapl::cia402::SafetyEvent& e, void* ctx) {
  // The safety log is printed as it happens (stderr), with its cause.
  (void)ctx;
  std::fprintf(stderr, "rapl-arm: safety: %s\n", rapl::cia402::format_event(e).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rapl;
  CLI::App app{"rapl-arm: CiA 402 arm driver over CANopen, real time"};
  std::string bus_spec, candump, report_path;
  int joints = 7, first_node = 1;
  std::int64_t period_us = 4000;
  double duration_s = 3, amplitude = 0.3, frequency = 0.5, settle_s = 0.5;
  double pos_limit = 2.5, vel_limit = 2.0, acc_limit = 20.0, ferr = 0.05;
  double planner_pause_at = -1, planner_pause = 0, watchdog_pause_at = -1, watchdog_pause = 0;
  int watchdog_ms = 0, pdo_missed = 5;
  bool recover = false;
  app.add_option("--bus", bus_spec, "vbus:<socket path> or socketcan:<interface>")->required();
  app.add_option("--joints", joints)->check(CLI::Range(1, 32));
  app.add_option("--first-node", first_node)->check(CLI::Range(1, 126));
  app.add_option("--period-us", period_us, "SYNC period")->check(CLI::Range(250, 100000));
  app.add_option("--duration-s", duration_s, "time to run once active");
  app.add_option("--amplitude-rad", amplitude, "trajectory: q0 + A (1 - cos(2 pi f t))");
  app.add_option("--frequency-hz", frequency);
  app.add_option("--settle-s", settle_s, "tracking error is not measured this long after (re-)enabling");
  app.add_option("--position-limit-rad", pos_limit);
  app.add_option("--velocity-limit-rad-s", vel_limit);
  app.add_option("--acceleration-limit-rad-s2", acc_limit);
  app.add_option("--following-error-rad", ferr);
  app.add_option("--watchdog-ms", watchdog_ms, "host watchdog timeout (0 = off)");
  app.add_option("--pdo-missed-cycles", pdo_missed, "consecutive cycles without TPDO2 before a fault");
  app.add_option("--planner-pause-at-s", planner_pause_at, "stop sending commands at this time (stale stream)");
  app.add_option("--planner-pause-s", planner_pause);
  app.add_option("--watchdog-pause-at-s", watchdog_pause_at, "stop kicking the watchdog at this time");
  app.add_option("--watchdog-pause-s", watchdog_pause);
  app.add_flag("--recover", recover, "run the recovery procedure after a quick stop once the cause is gone");
  app.add_option("--candump", candump, "log every frame in candump -L format");
  app.add_option("--report", report_path, "also write the report to this file");
  CLI11_PARSE(app, argc, argv);

  std::string error;
  auto transport = can::open_transport(bus_spec, {}, &error);
  if (!transport) {
    std::cerr << "rapl-arm: " << error << "\n";
    return 2;
  }
  can::CanTransport* bus = transport.get();
  std::unique_ptr<can::CandumpLogger> logger;
  if (!candump.empty()) {
    const auto colon = bus_spec.find(':');
    std::string iface = bus_spec.rfind("socketcan:", 0) == 0 ? bus_spec.substr(colon + 1) : "vbus0";
    logger = std::make_unique<can::CandumpLogger>(*bus, iface);
    if (!logger->open(candump, &error)) {
      std::cerr << "rapl-arm: " << error << "\n";
      return 2;
    }
    bus = logger.get();
  }

  cia402::ArmConfig config;
  config.sync_period_us = period_us;
  config.watchdog_timeout_us = watchdog_ms * 1000;
  config.pdo_missed_cycles_max = pdo_missed;
  for (int j = 0; j < joints; ++j) {
    cia402::JointConfig jc;
    jc.node = static_cast<std::uint8_t>(first_node + j);
    jc.limits = cia402::JointLimits{-pos_limit, pos_limit, vel_limit, acc_limit, ferr};
    config.joints.push_back(jc);
  }
  cia402::Cia402Arm arm(*bus, config);
  arm.set_event_sink(&print_event, nullptr);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  Report rep;
  const std::int64_t t_start = mono_us();
  if (!arm.configure(t_start, &error)) {
    std::cerr << "rapl-arm: " << error << "\n";
    return 2;
  }
  std::vector<double> q0(joints, 0.0), intervals_us, cpu_us;
  intervals_us.reserve(1 << 16);
  cpu_us.reserve(1 << 16);
  std::int64_t next = t_start, last_wake = 0, t_active = -1, t_enabled_since = -1, boot_us = -1;
  std::int64_t max_lag = 0;  // how far the loop fell behind its SYNC schedule (a machine too slow or stalled)
  double max_tracking = 0, max_following = 0;
  int quick_stops = 0, recoveries = 0;
  std::uint64_t worst_latency = 0;
  std::size_t events_seen = 0;
  bool was_quick_stop = false;
  bool failed = false;
  for (std::uint64_t k = 0; !g_stop; ++k) {
    next += period_us;
    sleep_until_us(next);
    const std::int64_t now = mono_us();
    max_lag = std::max(max_lag, now - next);
    if (last_wake > 0 && arm.lifecycle() == cia402::Lifecycle::kActive) intervals_us.push_back(static_cast<double>(now - last_wake));
    last_wake = now;
    const std::int64_t cpu0 = thread_cpu_ns();
    const double t = t_active < 0 ? 0 : (now - t_active) * 1e-6;
    const bool kick = !(watchdog_pause_at >= 0 && t >= watchdog_pause_at && t < watchdog_pause_at + watchdog_pause);
    if (kick) arm.kick_watchdog(now);
    const cia402::ReturnType r = arm.read(now);
    if (r == cia402::ReturnType::kDeactivate) {
      failed = true;
      break;
    }
    const cia402::Lifecycle lc = arm.lifecycle();
    if (lc == cia402::Lifecycle::kInactive && t_active < 0) {
      boot_us = now - t_start;
      arm.activate(now);
    }
    if (lc == cia402::Lifecycle::kActive) {
      if (t_active < 0) {
        t_active = now;
        for (int j = 0; j < joints; ++j) q0[j] = arm.position_rad(j);
      }
      if (t_enabled_since < 0) t_enabled_since = now;
      const double tp = (now - t_active) * 1e-6 - period_us * 1e-6;  // what the drives were sent last cycle
      if ((now - t_enabled_since) * 1e-6 > settle_s) {
        for (int j = 0; j < joints; ++j) {
          const double want = q0[j] + amplitude * (1 - std::cos(2 * M_PI * frequency * tp));
          max_tracking = std::max(max_tracking, std::fabs(arm.position_rad(j) - want));
          max_following = std::max(max_following, std::fabs(arm.position_rad(j) - arm.commanded_rad(j)));
        }
      }
      const double tc = (now - t_active) * 1e-6;
      const bool paused = planner_pause_at >= 0 && tc >= planner_pause_at && tc < planner_pause_at + planner_pause;
      if (!paused)
        for (int j = 0; j < joints; ++j)
          arm.set_command(j, q0[j] + amplitude * (1 - std::cos(2 * M_PI * frequency * tc)), now);
    } else {
      t_enabled_since = -1;
    }
    if (lc == cia402::Lifecycle::kQuickStop) {
      if (!was_quick_stop) ++quick_stops;
      if (recover && k % 10 == 0) {
        std::string why;
        if (arm.request_recovery(now, &why)) ++recoveries;
      }
    }
    was_quick_stop = lc == cia402::Lifecycle::kQuickStop;
    arm.write(now);
    if (arm.quick_stop_sent_cycle() > arm.fault_cycle())
      worst_latency = std::max<std::uint64_t>(worst_latency, arm.quick_stop_sent_cycle() - arm.fault_cycle());
    if (arm.lifecycle() == cia402::Lifecycle::kActive || lc == cia402::Lifecycle::kActive)
      cpu_us.push_back((thread_cpu_ns() - cpu0) * 1e-3);
    if (t_active >= 0 && (now - t_active) * 1e-6 >= duration_s) break;
    if (t_active < 0 && now - t_start > 20000000) {
      failed = true;
      break;
    }
    events_seen = arm.events_total();
  }
  (void)events_seen;
  if (!failed) {
    arm.deactivate(mono_us());
    for (int i = 0; i < 5; ++i) {
      next += period_us;
      sleep_until_us(next);
      arm.read(mono_us());
      arm.write(mono_us());
    }
  }
  if (logger) logger->flush();

  std::vector<double> jitter;
  for (double iv : intervals_us) jitter.push_back(std::fabs(iv - static_cast<double>(period_us)));
  rep.kv("booted", boot_us >= 0 ? 1 : 0);
  rep.kv("boot_ms", boot_us / 1000);
  rep.kv("enabled", t_active >= 0 ? 1 : 0);
  rep.kv("final_lifecycle", cia402::to_string(arm.lifecycle()));
  rep.kv("error", failed ? arm.error_message() : std::string(""));
  rep.kv("cycles", arm.cycles());
  rep.kv("max_tracking_error_rad", max_tracking);
  rep.kv("max_following_error_rad", max_following);
  rep.kv("quick_stops", quick_stops);
  rep.kv("quick_stop_latency_cycles", worst_latency);
  rep.kv("recoveries", recoveries);
  std::string causes;
  for (std::size_t i = 0; i < arm.event_count(); ++i) {
    if (!causes.empty()) causes += ",";
    causes += cia402::to_string(arm.event(i).cause);
  }
  rep.kv("causes", causes);
  rep.kv("period_jitter_us_p50", percentile(jitter, 0.5));
  rep.kv("period_jitter_us_p99", percentile(jitter, 0.99));
  rep.kv("period_jitter_us_max", jitter.empty() ? 0 : *std::max_element(jitter.begin(), jitter.end()));
  rep.kv("schedule_lag_us_max", max_lag);
  rep.kv("cpu_us_per_cycle_p50", percentile(cpu_us, 0.5));
  rep.kv("cpu_us_per_cycle_p99", percentile(cpu_us, 0.99));
  const auto& c = arm.bus_counters();
  rep.kv("frames_received", c.frames_received);
  rep.kv("malformed", c.malformed);
  rep.kv("wrong_dlc", c.wrong_dlc + arm.pdo_wrong_dlc());
  rep.kv("unexpected_cob_id", c.unexpected_cob_id);
  rep.kv("rx_overflows", c.rx_overflows);
  rep.kv("tx_failures", c.tx_failures);
  std::cout << rep.out.str();
  if (!report_path.empty()) std::ofstream(report_path) << rep.out.str();
  return failed ? 1 : 0;
}
