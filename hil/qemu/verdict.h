// Scenario verdicts under emulation (docs/hil.md, "Scenario verdicts under emulation"): which
// failed expectations of a scenario run in qemu are a matter of the emulated machine's speed
// rather than of protocol or safety logic.
#pragma once

#include <string>
#include <vector>

namespace rapl::hil {

/// The value of `key=` in a rapl-arm report (key=value lines); "" when absent.
std::string report_value(const std::string& report, const std::string& key);

/// True when rapl-arm saw the emulated machine fail to keep real time: its loop fell >= 20 ms
/// behind its SYNC schedule (`schedule_lag_us_max`; a stall, or a steady shortfall of CPU) or woke
/// >= 20 ms late once (`period_jitter_us_max`), or its log shows a heartbeat-lost / pdo-timeout /
/// following-error reaction the scenario did not inject (scenario_out has no "contains <cause>").
bool emulation_stall(const std::string& report, const std::string& arm_log, const std::string& scenario_out);

/// True when a failed scenario failed on timing only: it failed at least one expectation, every
/// failed expectation is one of quick_stops, max_tracking_error_rad, boot_ms, log_sync, log_tpdo,
/// causes, recoveries (after a timeout, which leaves no report, any key), and emulation_stall holds.
bool timing_only_failure(const std::vector<std::string>& failed_keys, bool timed_out, const std::string& report,
                         const std::string& arm_log, const std::string& scenario_out);

}  // namespace rapl::hil
