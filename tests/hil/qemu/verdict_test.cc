// Which failed scenarios under qemu count as emulation timing (hil/qemu/verdict.h).
#include "hil/qemu/verdict.h"

#include <gtest/gtest.h>

namespace rapl::hil {
namespace {

// The report of CI's corrupt_frames run that fell 0.5 s behind without one 20 ms late wake:
// 293 cycles in 1.7 s at a 4 ms period.
const char* kSlowReport =
    "booted=1\ncycles=293\ncauses=\nperiod_jitter_us_p50=1304\nperiod_jitter_us_max=9354\nschedule_lag_us_max=560000\n";
const char* kOnTimeReport =
    "booted=1\ncycles=420\ncauses=\nperiod_jitter_us_p50=300\nperiod_jitter_us_max=9354\nschedule_lag_us_max=9000\n";

TEST(QemuVerdict, ReportValue) {
  EXPECT_EQ(report_value(kSlowReport, "cycles"), "293");
  EXPECT_EQ(report_value(kSlowReport, "causes"), "");
  EXPECT_EQ(report_value(kSlowReport, "missing"), "");
  EXPECT_EQ(report_value("xcycles=1\ncycles=2\n", "cycles"), "2");  // whole key at line start only
}

TEST(QemuVerdict, FallingBehindTheScheduleIsAStall) {
  EXPECT_TRUE(emulation_stall(kSlowReport, "", ""));
  EXPECT_FALSE(emulation_stall(kOnTimeReport, "", ""));
  EXPECT_TRUE(timing_only_failure({"log_sync"}, false, kSlowReport, "", ""));
  EXPECT_FALSE(timing_only_failure({"log_sync"}, false, kOnTimeReport, "", ""));
}

TEST(QemuVerdict, OneLateWakeIsAStall) {
  EXPECT_TRUE(emulation_stall("period_jitter_us_max=20000\n", "", ""));
  EXPECT_FALSE(emulation_stall("period_jitter_us_max=19999\n", "", ""));
  // A report from before schedule_lag_us_max existed: only the jitter counts.
  EXPECT_FALSE(emulation_stall("period_jitter_us_max=100\n", "", ""));
}

TEST(QemuVerdict, AnUninjectedReactionIsAStallAnInjectedOneIsNot) {
  const std::string log = "t=12.345678 cycle=3001 cause=heartbeat-lost node=3 detail=0x00000000\n";
  EXPECT_TRUE(emulation_stall(kOnTimeReport, log, "  ok   quick_stops = 0\n"));
  EXPECT_FALSE(emulation_stall(kOnTimeReport, log, "  ok   causes contains heartbeat-lost recovered\n"));
}

TEST(QemuVerdict, ProtocolAndSafetyFailuresAreNeverTiming) {
  for (const char* key : {"malformed", "log_invalid", "quick_stop_latency_cycles", "wrong_dlc", "enabled"})
    EXPECT_FALSE(timing_only_failure({"log_sync", key}, false, kSlowReport, "", "")) << key;
  EXPECT_FALSE(timing_only_failure({}, false, kSlowReport, "", ""));  // failed on nothing named
  for (const char* key : {"quick_stops", "max_tracking_error_rad", "boot_ms", "log_sync", "log_tpdo", "causes",
                          "recoveries"})
    EXPECT_TRUE(timing_only_failure({key}, false, kSlowReport, "", "")) << key;
}

TEST(QemuVerdict, ATimeoutWithAStallIsTimingWhateverWentMissing) {
  EXPECT_TRUE(timing_only_failure({"malformed", "booted"}, true, kSlowReport, "", ""));
  EXPECT_FALSE(timing_only_failure({"malformed", "booted"}, true, kOnTimeReport, "", ""));
}

}  // namespace
}  // namespace rapl::hil
