#include "hil/qemu/capture_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <map>
#include <sstream>

#include "firmware/can/in_memory_bus.h"
#include "shared/can/canopen.h"
#include "shared/can/cob_id.h"

namespace rapl::hil {
namespace {

using can::CanFrame;
using can::CobFunction;

std::string describe(const CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%03X#", f.id);
  for (int i = 0; i < f.dlc && i < 8; ++i) n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
  return buf;
}

std::string at(const char* which, std::size_t index) { return std::string(which) + " line " + std::to_string(index + 1); }

class Errors {
 public:
  Errors(CaptureCheck* r, std::size_t max) : r_(r), max_(max) {}
  void add(const std::string& e) {
    ++r_->error_count;
    if (r_->errors.size() < max_) r_->errors.push_back(e);
  }

 private:
  CaptureCheck* r_;
  std::size_t max_;
};

/// The DLC a frame of this class has in the CSP mapping of ARCHITECTURE.md section 6; -1 = no
/// such frame on this bus.
int expected_dlc(CobFunction f) {
  switch (f) {
    case CobFunction::kNmt: return 2;
    case CobFunction::kSync: return 0;
    case CobFunction::kHeartbeat: return 1;
    case CobFunction::kEmcy: return 8;
    case CobFunction::kSdoRequest:
    case CobFunction::kSdoResponse: return 8;
    case CobFunction::kRpdo1:
    case CobFunction::kTpdo1: return 3;
    case CobFunction::kRpdo2:
    case CobFunction::kTpdo2: return 8;
    default: return -1;
  }
}

bool valid_nmt_command(std::uint8_t b) {
  using can::NmtCommand;
  for (NmtCommand c : {NmtCommand::kStart, NmtCommand::kStop, NmtCommand::kEnterPreOperational,
                       NmtCommand::kResetNode, NmtCommand::kResetCommunication})
    if (b == static_cast<std::uint8_t>(c)) return true;
  return false;
}

/// Counts the TPDOs CanopenMaster hands out whose length is not the CSP mapping's.
class TpdoLengthListener final : public canopen::MasterListener {
 public:
  void on_tpdo(std::uint8_t, int pdo, const CanFrame& f, std::int64_t) override {
    if ((pdo == 1 && f.dlc != 3) || (pdo == 2 && f.dlc != 8) || pdo > 2) ++wrong;
  }
  std::size_t wrong = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

void validate_capture(const can::CandumpLog& capture, const CaptureCheckOptions& o, CaptureCheck* r, Errors* err) {
  // Per node: an SDO request is outstanding (the next response must answer it).
  std::array<bool, 128> sdo_outstanding{};
  std::array<std::size_t, 128> sdo_request_line{};
  std::vector<double> sync_us;
  for (std::size_t i = 0; i < capture.entries.size(); ++i) {
    const CanFrame& f = capture.entries[i].frame;
    ++r->capture_frames;
    if (f.rtr() || f.eff() || f.err() || can::frame_error(f) != nullptr) {
      ++r->invalid;
      err->add(at("capture", i) + ": " + describe(f) + " is not a CANopen data frame (RTR, extended, error or malformed)");
      continue;
    }
    const can::CobIdParts c = can::split_cob_id(f.id);
    const int want = expected_dlc(c.function);
    if (want < 0) {
      ++r->invalid;
      err->add(at("capture", i) + ": " + describe(f) + ": COB-ID outside the CSP connection set");
      continue;
    }
    if (f.dlc != want) {
      // The drives' may be corrupted on purpose (fault injection): compared with the runtime
      // log's own count. The master's never.
      ++r->invalid;
      if (is_master_frame(f, o.master_node))
        err->add(at("capture", i) + ": " + describe(f) + ": the master sent a " + can::to_string(c.function) +
                 " with DLC " + std::to_string(f.dlc) + " (expected " + std::to_string(want) + ")");
      continue;
    }
    switch (c.function) {
      case CobFunction::kNmt:
        ++r->nmt;
        if (!valid_nmt_command(f.data[0]) || f.data[1] > can::kMaxNodeId)
          err->add(at("capture", i) + ": " + describe(f) + ": bad NMT command or node");
        break;
      case CobFunction::kSync:
        ++r->sync;
        sync_us.push_back(static_cast<double>(f.timestamp_us));
        break;
      case CobFunction::kHeartbeat:
        ++r->heartbeat;
        if (!can::is_nmt_state(f.data[0])) err->add(at("capture", i) + ": " + describe(f) + ": bad heartbeat state");
        break;
      case CobFunction::kEmcy: ++r->emcy; break;
      case CobFunction::kSdoRequest: {
        ++r->sdo_requests;
        const bool abort = (f.data[0] >> 5) == can::sdo::kCsAbort;
        if (sdo_outstanding[c.node] && !abort)
          err->add(at("capture", i) + ": " + describe(f) + ": SDO request to node " + std::to_string(c.node) +
                   " while the one of " + at("capture", sdo_request_line[c.node]) + " is unanswered");
        sdo_outstanding[c.node] = !abort;
        sdo_request_line[c.node] = i;
        break;
      }
      case CobFunction::kSdoResponse:
        ++r->sdo_responses;
        if (!sdo_outstanding[c.node])
          err->add(at("capture", i) + ": " + describe(f) + ": SDO response from node " + std::to_string(c.node) +
                   " without a request");
        sdo_outstanding[c.node] = false;
        break;
      case CobFunction::kRpdo1:
      case CobFunction::kRpdo2: ++r->rpdo; break;
      case CobFunction::kTpdo1:
      case CobFunction::kTpdo2: ++r->tpdo; break;
      default: break;
    }
  }
  // SYNC period jitter as the kernel timestamped the frames (candump's receive time).
  std::vector<double> intervals;
  for (std::size_t i = 1; i < sync_us.size(); ++i) intervals.push_back(sync_us[i] - sync_us[i - 1]);
  if (!intervals.empty()) {
    SyncJitter& j = r->sync_jitter;
    j.intervals = intervals.size();
    j.period_us = percentile(intervals, 0.5);
    std::vector<double> dev;
    for (double x : intervals) dev.push_back(std::fabs(x - j.period_us));
    j.p50_us = percentile(dev, 0.5);
    j.p99_us = percentile(dev, 0.99);
    j.max_us = *std::max_element(dev.begin(), dev.end());
  }
}

/// The drives' frames through the firmware's own CANopen decoding (CanopenMaster on an
/// in-memory bus, every node that sent a heartbeat registered).
void decode_with_master(const can::CandumpLog& capture, const CaptureCheckOptions& o, CaptureCheck* r, Errors* err) {
  can::InMemoryBus bus([] { return std::int64_t{0}; });
  auto feeder = bus.attach(1 << 16);
  auto master_end = bus.attach(1 << 16);
  canopen::MasterConfig mc;
  mc.node_id = o.master_node;
  mc.heartbeat_period_us = 0;
  mc.max_frames_per_call = 1 << 16;
  canopen::CanopenMaster master(*master_end, mc);
  TpdoLengthListener listener;
  master.set_listener(&listener);
  std::array<bool, 128> added{};
  for (const auto& e : capture.entries) {
    const can::CobIdParts c = can::split_cob_id(e.frame.id);
    if (c.function == CobFunction::kHeartbeat && c.node != o.master_node && !added[c.node]) {
      added[c.node] = master.add_node(c.node, 1000000000);
    }
  }
  std::size_t fed = 0;
  for (const auto& e : capture.entries) {
    if (is_master_frame(e.frame, o.master_node)) continue;
    const can::CobIdParts c = can::split_cob_id(e.frame.id);
    // SDO responses are the SDO client's business (checked against requests above).
    if (c.function == CobFunction::kSdoResponse) continue;
    if (expected_dlc(c.function) >= 0 && e.frame.dlc != expected_dlc(c.function)) continue;  // counted as invalid
    feeder->send(e.frame);
    if (++fed % 4096 == 0) master.process_rx(0);
  }
  master.process_rx(0);
  r->decode = master.counters();
  r->tpdo_wrong_length = listener.wrong;
  const auto& d = r->decode;
  if (d.malformed || d.wrong_dlc || d.unexpected_cob_id || d.bad_heartbeat_state || d.rx_overflows || listener.wrong)
    err->add("CanopenMaster decoding of the capture's drive frames: malformed " + std::to_string(d.malformed) +
             ", wrong_dlc " + std::to_string(d.wrong_dlc) + ", unexpected_cob_id " + std::to_string(d.unexpected_cob_id) +
             ", bad_heartbeat_state " + std::to_string(d.bad_heartbeat_state) + ", tpdo_wrong_length " +
             std::to_string(listener.wrong) + ", rx_overflows " + std::to_string(d.rx_overflows));
}

void compare(const can::CandumpLog& capture, const can::CandumpLog& runtime, const CaptureCheckOptions& o, CaptureCheck* r,
             Errors* err) {
  const auto& C = capture.entries;
  const auto& A = runtime.entries;
  r->runtime_frames = A.size();
  if (A.empty()) {
    err->add("the runtime log is empty");
    return;
  }
  // Master frames: the same sequence.
  std::vector<std::size_t> cm, am;
  for (std::size_t i = 0; i < C.size(); ++i)
    if (is_master_frame(C[i].frame, o.master_node)) cm.push_back(i);
  for (std::size_t i = 0; i < A.size(); ++i)
    if (is_master_frame(A[i].frame, o.master_node)) am.push_back(i);
  for (const auto& e : A) {
    const can::CobIdParts c = can::split_cob_id(e.frame.id);
    if (e.frame.rtr() || e.frame.eff() || e.frame.err() || expected_dlc(c.function) < 0 ||
        e.frame.dlc != expected_dlc(c.function))
      ++r->runtime_invalid;
  }
  if (r->runtime_invalid != r->invalid)
    err->add("frames with a wrong DLC or id: " + std::to_string(r->invalid) + " in the capture, " +
             std::to_string(r->runtime_invalid) + " in the runtime log");
  if (cm.size() != am.size() && !o.runtime_log_cut)
    err->add("master frames: " + std::to_string(cm.size()) + " in the capture, " + std::to_string(am.size()) +
             " in the runtime log");
  // Position in the capture of each runtime entry. Master frames are aligned in order; after a
  // difference the next 64 capture frames are searched, so one lost frame is one error.
  std::vector<std::size_t> cpos(A.size(), SIZE_MAX);
  std::size_t jm = 0;
  auto same = [&](std::size_t k, std::size_t x) {  // runtime master k vs capture master x
    if (k >= am.size() || x >= cm.size()) return k >= am.size() && x >= cm.size();
    return can::same_content(A[am[k]].frame, C[cm[x]].frame);
  };
  // Two frames in a row must agree to resynchronise (SYNC frames are all alike).
  auto agree = [&](std::size_t k, std::size_t x) { return same(k, x) && same(k + 1, x + 1); };
  constexpr std::size_t kWindow = 64;
  for (std::size_t k = 0; k < am.size();) {
    if (!same(k, jm)) {
      std::size_t extra = 0, lost = 0;  // capture frames not logged / logged frames not on the bus
      while (extra < kWindow && jm + extra < cm.size() && !agree(k, jm + extra)) ++extra;
      while (lost < kWindow && k + lost < am.size() && !agree(k + lost, jm)) ++lost;
      const bool have_extra = extra < kWindow && jm + extra < cm.size();
      const bool have_lost = lost < kWindow && k + lost < am.size();
      if (have_extra && (!have_lost || extra <= lost)) {
        for (std::size_t y = jm; y < jm + extra; ++y)
          err->add(at("capture", cm[y]) + " " + describe(C[cm[y]].frame) + " is on the bus but not in the runtime log");
        jm += extra;
      } else {
        const std::size_t n = have_lost ? lost : 1;
        for (std::size_t y = k; y < k + n; ++y)
          err->add(at("runtime", am[y]) + " " + describe(A[am[y]].frame) +
                   " was sent (logged) but is not on the bus (capture after " +
                   (jm < cm.size() ? at("capture", cm[jm]) : std::string("its end")) + ")");
        k += n;
        continue;
      }
    }
    if (jm >= cm.size() || !same(k, jm)) {
      err->add(at("runtime", am[k]) + " " + describe(A[am[k]].frame) + " was sent (logged) but is not on the bus");
      ++k;
      continue;
    }
    const auto& a = A[am[k]].frame;
    const auto& c = C[cm[jm]].frame;
    ++r->master_frames;
    cpos[am[k]] = cm[jm];
    const std::int64_t lag = c.timestamp_us - a.timestamp_us;
    if (lag < 0)
      err->add(at("capture", cm[jm]) + " " + describe(c) + " is on the bus " + std::to_string(-lag) +
               " us before the firmware logged sending it (" + at("runtime", am[k]) + ")");
    r->max_send_to_bus_us = std::max(r->max_send_to_bus_us, lag);
    ++jm;
    ++k;
  }
  if (!o.runtime_log_cut)
    for (std::size_t y = jm; y < cm.size(); ++y)
      err->add(at("capture", cm[y]) + " " + describe(C[cm[y]].frame) + " is on the bus but not in the runtime log");
  // Drive frames: the runtime's, in order, are the capture's within the runtime's window.
  std::vector<std::size_t> cd;
  for (std::size_t i = 0; i < C.size(); ++i)
    if (!is_master_frame(C[i].frame, o.master_node)) cd.push_back(i);
  const std::int64_t first_ts = A.front().frame.timestamp_us;
  // (kernel receive timestamp, id) -> ranks in cd: the timestamp is stamped once per frame and
  // delivered to every socket, so it identifies the frame.
  std::map<std::pair<std::int64_t, std::uint32_t>, std::vector<std::size_t>> index;
  for (std::size_t k = 0; k < cd.size(); ++k) index[{C[cd[k]].frame.timestamp_us, C[cd[k]].frame.id}].push_back(k);
  std::size_t j = 0;  // next candidate in cd
  bool started = false;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (is_master_frame(A[i].frame, o.master_node)) continue;
    const CanFrame& a = A[i].frame;
    std::size_t k = cd.size();
    bool earlier = false;
    const auto hit = index.find({a.timestamp_us, a.id});
    if (hit != index.end())
      for (std::size_t x : hit->second) {
        if (!can::same_content(C[cd[x]].frame, a)) continue;
        if (x >= j) {
          k = x;
          break;
        }
        earlier = true;
      }
    if (k >= cd.size()) {
      err->add(at("runtime", i) + " " + describe(a) + " (received at " + std::to_string(a.timestamp_us) + " us) is " +
               (earlier ? "out of order against the capture" : "not in the capture") + " (expected after " +
               (j < cd.size() ? at("capture", cd[j]) : std::string("its end")) + ")");
      continue;
    }
    if (!started) {
      started = true;
      for (std::size_t s = 0; s < k; ++s) {
        if (C[cd[s]].frame.timestamp_us >= first_ts)
          err->add(at("capture", cd[s]) + " " + describe(C[cd[s]].frame) +
                   " was on the bus after the runtime log starts but is not in it");
        ++r->leading_frames;
      }
    } else {
      r->drive_frames_missing += k - j;
      for (std::size_t s = j; s < k && s < j + 3; ++s)
        if (r->drive_frames_missing > o.allowed_missing)
          err->add(at("capture", cd[s]) + " " + describe(C[cd[s]].frame) + " is missing from the runtime log");
    }
    cpos[i] = cd[k];
    ++r->drive_frames_matched;
    j = k + 1;
  }
  if (!started) r->leading_frames = cd.size(), j = cd.size();
  // After the firmware's last read it logs nothing more; those frames are outside what it saw.
  r->trailing_frames = cd.size() - j;
  if (r->drive_frames_missing > o.allowed_missing)
    err->add(std::to_string(r->drive_frames_missing) + " drive frames missing from the runtime log (allowed: " +
             std::to_string(o.allowed_missing) + ", its reported receive overflows)");
  // Interleaving: the firmware cannot log a received frame before a frame it sent that preceded
  // it on the bus (it sends after it has read); it may log it later (read in the next cycle).
  std::vector<std::size_t> masters_before(C.size() + 1, 0);
  for (std::size_t i = 0; i < C.size(); ++i)
    masters_before[i + 1] = masters_before[i] + (is_master_frame(C[i].frame, o.master_node) ? 1 : 0);
  std::size_t masters_logged = 0, max_drive_cpos = 0, max_drive_a = 0;
  bool any_drive = false;
  int order_errors = 0, late_errors = 0;
  std::int64_t last_drive_ts = INT64_MIN;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (cpos[i] == SIZE_MAX) continue;
    if (is_master_frame(A[i].frame, o.master_node)) {
      if (any_drive && cpos[i] < max_drive_cpos && order_errors++ < 3)
        err->add(at("runtime", max_drive_a) + " " + describe(A[max_drive_a].frame) + " is logged as received before " +
                 at("runtime", i) + " " + describe(A[i].frame) + " was sent, but on the bus it came after it (" +
                 at("capture", max_drive_cpos) + " after " + at("capture", cpos[i]) + ")");
      ++masters_logged;
      continue;
    }
    if (A[i].frame.timestamp_us < last_drive_ts && order_errors++ < 3)
      err->add(at("runtime", i) + " " + describe(A[i].frame) + " was received out of bus (timestamp) order");
    last_drive_ts = std::max(last_drive_ts, A[i].frame.timestamp_us);
    if (!any_drive || cpos[i] > max_drive_cpos) max_drive_cpos = cpos[i], max_drive_a = i;
    any_drive = true;
    const long late = static_cast<long>(masters_logged) - static_cast<long>(masters_before[cpos[i]]);
    r->max_lateness_frames = std::max<int>(r->max_lateness_frames, static_cast<int>(std::max(0L, late)));
    if (late > o.max_lateness_frames && late_errors++ < 3)
      err->add(at("runtime", i) + " " + describe(A[i].frame) + " is logged " + std::to_string(late) +
               " sent frames after it was on the bus (" + at("capture", cpos[i]) + ")");
  }
}

}  // namespace

bool is_master_frame(const can::CanFrame& f, std::uint8_t master_node) {
  const can::CobIdParts c = can::split_cob_id(f.id);
  switch (c.function) {
    case CobFunction::kNmt:
    case CobFunction::kSync:
    case CobFunction::kRpdo1:
    case CobFunction::kRpdo2:
    case CobFunction::kRpdo3:
    case CobFunction::kRpdo4:
    case CobFunction::kSdoRequest: return true;
    case CobFunction::kHeartbeat: return c.node == master_node;
    default: return false;
  }
}

CaptureCheck check_capture(const can::CandumpLog& capture, const can::CandumpLog& runtime,
                           const CaptureCheckOptions& options) {
  CaptureCheck r;
  Errors err(&r, options.max_errors);
  if (capture.entries.empty()) err.add("the capture is empty");
  // Bus order is the kernel's timestamp order: vcan stamps a frame once, as it enters the
  // interface, and hands the same stamp to every socket; with several CPUs the sockets' queues
  // may see two frames in different orders (line numbers below are of the sorted capture).
  can::CandumpLog bus = capture;
  std::stable_sort(bus.entries.begin(), bus.entries.end(),
                   [](const auto& a, const auto& b) { return a.frame.timestamp_us < b.frame.timestamp_us; });
  for (std::size_t i = 0; i < capture.entries.size(); ++i)
    if (capture.entries[i].frame.timestamp_us != bus.entries[i].frame.timestamp_us) ++r.capture_reordered;
  validate_capture(bus, options, &r, &err);
  decode_with_master(bus, options, &r, &err);
  compare(bus, runtime, options, &r, &err);
  r.ok = r.error_count == 0;
  return r;
}

std::string format_summary(const CaptureCheck& r) {
  std::ostringstream s;
  s << "capture " << r.capture_frames << " frames (" << r.capture_reordered << " out of timestamp order; NMT " << r.nmt << ", SYNC " << r.sync << ", heartbeat " << r.heartbeat
    << ", EMCY " << r.emcy << ", SDO " << r.sdo_requests << "/" << r.sdo_responses << ", RPDO " << r.rpdo << ", TPDO "
    << r.tpdo << ", wrong DLC/id " << r.invalid << "); runtime log " << r.runtime_frames << "; same: " << r.master_frames
    << " master + " << r.drive_frames_matched << " drive frames (missing " << r.drive_frames_missing << ", before "
    << r.leading_frames << ", after " << r.trailing_frames << "); logged late by <= " << r.max_lateness_frames
    << " frames; send->bus <= " << r.max_send_to_bus_us << " us; SYNC period " << r.sync_jitter.period_us
    << " us, jitter p50/p99/max " << r.sync_jitter.p50_us << "/" << r.sync_jitter.p99_us << "/" << r.sync_jitter.max_us
    << " us";
  return s.str();
}

}  // namespace rapl::hil
