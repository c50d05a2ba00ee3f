#pragma once
/// @file
/// Checks a bus capture taken by a peer the project did not write (can-utils' `candump -L` on
/// vcan0 inside qemu, hil/qemu/run) against the firmware's own frame log (rapl-arm --candump):
///
/// 1. the capture is valid CANopen (ARCHITECTURE.md section 6): every line parses, no RTR /
///    extended / error frames, every COB-ID in the predefined set with the DLC of its class (CSP
///    mapping), NMT commands and heartbeat states valid, every SDO response answers an
///    outstanding request of that node; the drives' frames are also run through the firmware's
///    CanopenMaster decoding (no malformed, unexpected or bad-heartbeat frames);
/// 2. the master's frames (NMT, SYNC, RPDOs, SDO requests, its heartbeat) are the same, in the
///    same order, in both, and each reached the bus no earlier than the firmware logged it;
/// 3. the drives' frames the firmware logged are, in bus order and with the same kernel receive
///    timestamp, the capture's drive frames from the firmware's first to last log entry (frames
///    before its socket existed, or after it stopped reading, are outside what it can see;
///    missing ones only up to the receive overflows it reported);
/// 4. the interleaving agrees: the firmware never logged a received frame before a frame it sent
///    that preceded it on the bus, and logged it at most max_lateness_frames master frames late.
///
/// Bus order is the capture sorted by kernel timestamp (see check_capture()).
///
/// Usage:
///   rapl::can::CandumpLog bus, own;   // load() both
///   rapl::hil::CaptureCheck r = rapl::hil::check_capture(bus, own, {});
///   if (!r.ok) for (auto& e : r.errors) std::puts(e.c_str());
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/can/candump_log.h"
#include "firmware/canopen/canopen_master.h"

namespace rapl::hil {

struct CaptureCheckOptions {
  std::uint8_t master_node = 127;        ///< the firmware's node id (its heartbeat 0x700 + id)
  std::uint64_t allowed_missing = 0;     ///< drive frames the firmware may lack (its rx_overflows)
  int max_lateness_frames = 64;          ///< bound on how late a received frame may be logged
  /// The firmware was killed (its buffered log lost its end): capture frames after the runtime
  /// log's last frame are not errors.
  bool runtime_log_cut = false;
  std::size_t max_errors = 20;           ///< errors kept (the count goes on)
};

/// SYNC interval statistics from the capture's timestamps (kernel receive time of candump).
struct SyncJitter {
  std::size_t intervals = 0;
  double period_us = 0;    ///< median interval
  double p50_us = 0, p99_us = 0, max_us = 0;  ///< of |interval - period|
};

struct CaptureCheck {
  bool ok = false;
  std::vector<std::string> errors;       ///< first max_errors problems, with line numbers
  std::size_t error_count = 0;
  // The capture, by class.
  std::size_t capture_frames = 0, nmt = 0, sync = 0, heartbeat = 0, emcy = 0, sdo_requests = 0,
              sdo_responses = 0, rpdo = 0, tpdo = 0, invalid = 0;
  std::size_t capture_reordered = 0;     ///< lines candump received out of kernel timestamp order
  std::size_t runtime_frames = 0, runtime_invalid = 0;
  // The comparison.
  std::size_t master_frames = 0;         ///< in both, equal
  std::size_t drive_frames_matched = 0;  ///< runtime drive frames found in the capture
  std::size_t drive_frames_missing = 0;  ///< capture drive frames inside the window not in the runtime log
  std::size_t leading_frames = 0;        ///< capture drive frames before the runtime log starts
  std::size_t trailing_frames = 0;       ///< capture drive frames after the runtime log ends
  int max_lateness_frames = 0;
  std::int64_t max_send_to_bus_us = 0;   ///< firmware log stamp to capture timestamp, master frames
  canopen::MasterCounters decode;        ///< the drives' frames through CanopenMaster
  std::size_t tpdo_wrong_length = 0;
  SyncJitter sync_jitter;
};

/// Runs every check above.
CaptureCheck check_capture(const can::CandumpLog& capture, const can::CandumpLog& runtime,
                           const CaptureCheckOptions& options);

/// True for the frames the CANopen master sends: NMT, SYNC, RPDO1-4, SDO requests, and the
/// heartbeat of master_node.
bool is_master_frame(const can::CanFrame& f, std::uint8_t master_node);

/// One line: counts, matches, lateness, jitter.
std::string format_summary(const CaptureCheck& r);

}  // namespace rapl::hil
