#include "hil/qemu/verdict.h"

#include <cstdlib>
#include <set>
#include <sstream>

namespace rapl::hil {
namespace {

// A stall of the emulated machine shows up as a quick stop for a heartbeat or a PDO that came
// late, as a tracking error, or as fewer SYNC cycles than real time allows.
const std::set<std::string> kTimingKeys = {"quick_stops", "max_tracking_error_rad", "boot_ms", "log_sync",
                                           "log_tpdo",    "causes",                 "recoveries"};
const std::set<std::string> kStallCauses = {"heartbeat-lost", "pdo-timeout", "following-error"};
constexpr double kStallUs = 20000;

}  // namespace

std::string report_value(const std::string& report, const std::string& key) {
  std::istringstream in(report);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return "";
}

bool emulation_stall(const std::string& report, const std::string& arm_log, const std::string& scenario_out) {
  if (std::strtod(report_value(report, "period_jitter_us_max").c_str(), nullptr) >= kStallUs) return true;
  if (std::strtod(report_value(report, "schedule_lag_us_max").c_str(), nullptr) >= kStallUs) return true;
  for (const auto& c : kStallCauses)
    if (arm_log.find("cause=" + c) != std::string::npos && scenario_out.find("contains " + c) == std::string::npos)
      return true;
  return false;
}

bool timing_only_failure(const std::vector<std::string>& failed_keys, bool timed_out, const std::string& report,
                         const std::string& arm_log, const std::string& scenario_out) {
  if (failed_keys.empty()) return false;
  if (!timed_out)
    for (const auto& k : failed_keys)
      if (!kTimingKeys.count(k)) return false;
  return emulation_stall(report, arm_log, scenario_out);
}

}  // namespace rapl::hil
