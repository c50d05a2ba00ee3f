// SYNC jitter and CPU per cycle of the CiA 402 arm driver with 7 simulated drives.
//
// BM_SyncJitterVbus/<period_us>/<cycles>: the userspace virtual bus daemon, the drives and the
//   master each on their own thread (as the three processes of the HIL suite), the master on
//   clock_nanosleep(TIMER_ABSTIME). An observer client records when the daemon ordered each SYNC;
//   jitter = |interval - period|. CPU = thread CPU time of the master's read() + write().
// BM_SyncJitterSocketCan/<period_us>/<cycles>: the same with three SocketCAN sockets on vcan0
//   (inside qemu: hil/qemu/run --bench); SYNC stamped by the kernel.
// BM_ArmCycleInMemory: CPU of one read() + write() with the in-memory bus (no scheduling noise).
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <thread>
#include <vector>

#include "firmware/can/in_memory_bus.h"
#include "firmware/can/socketcan_transport.h"
#include "firmware/can/virtual_bus_server.h"
#include "firmware/can/virtual_bus_transport.h"
#include "firmware/cia402/cia402_arm.h"
#include "hil/drives/drive_bus.h"

namespace {

using namespace rapl;

std::int64_t mono_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
std::int64_t wall_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
std::int64_t thread_cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

cia402::ArmConfig arm_config(std::int64_t period_us) {
  cia402::ArmConfig c;
  c.sync_period_us = period_us;
  c.pdo_missed_cycles_max = 1000;  // measure, do not react to scheduling stalls
  c.command_timeout_us = 0;
  for (int j = 0; j < 7; ++j) {
    cia402::JointConfig jc;
    jc.node = static_cast<std::uint8_t>(j + 1);
    jc.limits = cia402::JointLimits{-2.5, 2.5, 2.0, 20.0, 1.0};
    c.joints.push_back(jc);
  }
  return c;
}

std::vector<hil::SimulatedDriveConfig> drive_configs() {
  std::vector<hil::SimulatedDriveConfig> v;
  for (int j = 0; j < 7; ++j) {
    hil::SimulatedDriveConfig d;
    d.node = static_cast<std::uint8_t>(j + 1);
    v.push_back(d);
  }
  return v;
}

// Drives on one thread, an observer of SYNC on another, the master on this one at
// clock_nanosleep(TIMER_ABSTIME); SYNC jitter from the observer's receive timestamps.
void measure_sync_jitter(benchmark::State& state, can::CanTransport& master_bus, can::CanTransport& drive_bus,
                         can::CanTransport& observer, std::uint64_t (*frames_dropped)(void*), void* ctx) {
  const std::int64_t period_us = state.range(0);
  const int cycles = static_cast<int>(state.range(1));
  std::atomic<bool> stop{false};
  std::thread drives_thread([&] {
    hil::DriveBus drives(drive_bus, drive_configs(), 1);
    drives.power_on(mono_us());
    while (!stop) drives.pump(mono_us(), 500, &mono_us);
  });
  std::vector<double> sync_us;
  sync_us.reserve(cycles + 16);
  std::thread observer_thread([&] {
    can::RxItem item;
    while (!stop)
      if (observer.receive(item, 10000) == can::RxStatus::kFrame && item.frame.id == 0x080)
        sync_us.push_back(static_cast<double>(item.frame.timestamp_us));
  });

  std::string error;
  cia402::Cia402Arm arm(master_bus, arm_config(period_us));
  arm.configure(mono_us(), &error);
  std::vector<double> cpu_us;
  cpu_us.reserve(cycles);
  std::int64_t next = mono_us();
  int measured = 0;
  std::int64_t t_started = -1;
  while (measured < cycles) {
    next += period_us;
    timespec ts{static_cast<time_t>(next / 1000000), static_cast<long>(next % 1000000) * 1000};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const std::int64_t now = mono_us();
    const std::int64_t c0 = thread_cpu_ns();
    arm.read(now);
    if (arm.lifecycle() == cia402::Lifecycle::kInactive) arm.activate(now);
    if (arm.lifecycle() == cia402::Lifecycle::kActive) {
      if (t_started < 0) t_started = now;
      for (std::size_t j = 0; j < 7; ++j) arm.set_command(j, 0.1 * std::sin(measured * 0.01), now);
    }
    arm.write(now);
    if (t_started >= 0) {
      cpu_us.push_back((thread_cpu_ns() - c0) * 1e-3);
      ++measured;
    }
    if (arm.lifecycle() == cia402::Lifecycle::kFailed) {
      state.SkipWithError(arm.error_message().c_str());
      break;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop = true;
  drives_thread.join();
  observer_thread.join();
  // SYNC intervals once the arm was active (wall-clock stamps: the observer's are CLOCK_REALTIME).
  const double wall_offset_us = static_cast<double>(wall_us() - mono_us());
  std::vector<double> jitter;
  for (std::size_t i = 1; i < sync_us.size(); ++i) {
    if (sync_us[i - 1] < t_started + wall_offset_us - 1000) continue;
    jitter.push_back(std::fabs(sync_us[i] - sync_us[i - 1] - static_cast<double>(period_us)));
  }
  state.counters["syncs"] = static_cast<double>(jitter.size());
  state.counters["jitter_p50_us"] = pct(jitter, 0.5);
  state.counters["jitter_p99_us"] = pct(jitter, 0.99);
  state.counters["jitter_max_us"] = jitter.empty() ? 0 : *std::max_element(jitter.begin(), jitter.end());
  state.counters["cpu_p50_us"] = pct(cpu_us, 0.5);
  state.counters["cpu_p99_us"] = pct(cpu_us, 0.99);
  // The daemon's drops on the virtual bus; the master socket's kernel drop count (SO_RXQ_OVFL) on SocketCAN.
  state.counters["frames_dropped"] = frames_dropped ? static_cast<double>(frames_dropped(ctx))
                                                    : static_cast<double>(arm.bus_counters().rx_overflows);
  state.counters["quick_stops"] = static_cast<double>(arm.events_total());
}

void BM_SyncJitterVbus(benchmark::State& state) {
  for (auto _ : state) {
    can::VirtualBusServer server;
    std::string error;
    const std::string path = "/tmp/rapl-bench-vbus-" + std::to_string(::getpid()) + ".sock";
    if (!server.listen(path, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    server.start();
    auto master_bus = can::VirtualBusTransport::connect(path, {}, &error);
    auto drive_bus = can::VirtualBusTransport::connect(path, {}, &error);
    can::VirtualBusOptions sync_only;
    sync_only.filters.add({0x080, 0x7FF});
    auto observer = can::VirtualBusTransport::connect(path, sync_only, &error);
    if (!master_bus || !drive_bus || !observer) {
      state.SkipWithError(error.c_str());
      return;
    }
    measure_sync_jitter(state, *master_bus, *drive_bus, *observer,
                        [](void* s) { return static_cast<can::VirtualBusServer*>(s)->frames_dropped(); }, &server);
    server.stop();
  }
}
BENCHMARK(BM_SyncJitterVbus)->Args({4000, 750})->Args({1000, 3000})->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// The same over SocketCAN (RAPL_BENCH_CAN_INTERFACE, default vcan0): three sockets on the
// interface; SYNC stamped by the kernel (SO_TIMESTAMP) as it entered the interface. Skipped
// where the kernel has no CAN (this container; run inside qemu: hil/qemu/run --bench).
void BM_SyncJitterSocketCan(benchmark::State& state) {
  const char* env = std::getenv("RAPL_BENCH_CAN_INTERFACE");
  const std::string iface = env && *env ? env : "vcan0";
  for (auto _ : state) {
    std::string error;
    can::SocketCanOptions all;
    can::SocketCanOptions sync_only;
    sync_only.filters.add({0x080, 0x7FF});
    auto master_bus = can::SocketCanTransport::open(iface, all, &error);
    auto drive_bus = master_bus ? can::SocketCanTransport::open(iface, all, &error) : nullptr;
    auto observer = drive_bus ? can::SocketCanTransport::open(iface, sync_only, &error) : nullptr;
    if (!observer) {
      state.SkipWithError(error.c_str());
      return;
    }
    measure_sync_jitter(state, *master_bus, *drive_bus, *observer, nullptr, nullptr);
  }
}
BENCHMARK(BM_SyncJitterSocketCan)->Args({4000, 750})->Args({1000, 3000})->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

std::int64_t g_now = 0;
std::int64_t sim_clock() { return g_now; }

void BM_ArmCycleInMemory(benchmark::State& state) {
  can::InMemoryBus bus(&sim_clock);
  auto m = bus.attach(), d = bus.attach();
  hil::DriveBus drives(*d, drive_configs(), 1);
  cia402::Cia402Arm arm(*m, arm_config(4000));
  std::string error;
  drives.power_on(g_now);
  arm.configure(g_now, &error);
  for (int i = 0; i < 500 && arm.lifecycle() != cia402::Lifecycle::kActive; ++i) {
    arm.read(g_now);
    if (arm.lifecycle() == cia402::Lifecycle::kInactive) arm.activate(g_now);
    arm.write(g_now);
    drives.pump(g_now += 4000);
  }
  if (arm.lifecycle() != cia402::Lifecycle::kActive) {
    state.SkipWithError("arm did not become active");
    return;
  }
  std::int64_t k = 0;
  for (auto _ : state) {
    arm.read(g_now);
    for (std::size_t j = 0; j < 7; ++j) arm.set_command(j, 0.1 * std::sin(++k * 0.01), g_now);
    arm.write(g_now);
    state.PauseTiming();
    drives.pump(g_now += 4000);
    state.ResumeTiming();
  }
  state.counters["frames_per_cycle"] = benchmark::Counter(15);
}
BENCHMARK(BM_ArmCycleInMemory)->Unit(benchmark::kMicrosecond);

}  // namespace
