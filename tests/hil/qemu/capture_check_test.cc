// The capture check of the qemu HIL run (hil/qemu/capture_check.h) on hand-made logs: a correct
// pair passes, and each way the bus or the runtime log can be wrong is caught.
#include "hil/qemu/capture_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace rapl::hil {
namespace {

struct Line {
  std::int64_t bus_us;      // timestamp in the capture (kernel)
  std::int64_t logged_us;   // timestamp in the runtime log (master frames: before sending)
  std::string frame;        // candump notation
  bool master;
};

std::string line(std::int64_t us, const std::string& frame) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%lld.%06lld) vcan0 %s\n", static_cast<long long>(us / 1000000),
                static_cast<long long>(us % 1000000), frame.c_str());
  return buf;
}

// A boot (NMT, boot-up, one SDO exchange) and three CSP cycles, in bus order.
std::vector<Line> session() {
  std::vector<Line> v;
  std::int64_t t = 1700000000000000;
  auto m = [&](const std::string& f) { v.push_back({t += 100, t - 7, f, true}); };
  auto d = [&](const std::string& f) { t += 100; v.push_back({t, t, f, false}); };
  m("000#8201");
  d("701#00");
  m("601#4000100000000000");
  d("581#4300100092010200");
  m("000#0101");
  d("701#05");
  for (int c = 0; c < 3; ++c) {
    m("201#0F0008");
    m("301#00000000000000" + std::string(c == 1 ? "01" : "00"));
    m("080#");
    d("181#270608");
    d("281#0000000000000000");
  }
  m("77F#05");
  return v;
}

std::string capture_text(const std::vector<Line>& v) {
  std::string s;
  for (const Line& l : v) s += line(l.bus_us, l.frame);
  return s;
}
std::string runtime_text(const std::vector<Line>& v) {
  std::string s;
  for (const Line& l : v) s += line(l.logged_us, l.frame);
  return s;
}

CaptureCheck run(const std::string& capture, const std::string& runtime, CaptureCheckOptions o = {}) {
  can::CandumpLog c, r;
  std::string error;
  EXPECT_TRUE(c.parse(capture, "capture", &error)) << error;
  EXPECT_TRUE(r.parse(runtime, "runtime", &error)) << error;
  return check_capture(c, r, o);
}

std::string errors(const CaptureCheck& r) {
  std::string s;
  for (const auto& e : r.errors) s += e + "\n";
  return s;
}

TEST(CaptureCheck, SameBusPasses) {
  const auto v = session();
  const CaptureCheck r = run(capture_text(v), runtime_text(v));
  EXPECT_TRUE(r.ok) << errors(r);
  EXPECT_EQ(r.capture_frames, v.size());
  EXPECT_EQ(r.master_frames, 13u);
  EXPECT_EQ(r.drive_frames_matched, 9u);
  EXPECT_EQ(r.nmt, 2u);
  EXPECT_EQ(r.sync, 3u);
  EXPECT_EQ(r.sdo_requests, 1u);
  EXPECT_EQ(r.sdo_responses, 1u);
  EXPECT_EQ(r.heartbeat, 3u);
  EXPECT_EQ(r.max_send_to_bus_us, 7);
  EXPECT_EQ(r.sync_jitter.intervals, 2u);
  EXPECT_EQ(r.decode.malformed + r.decode.wrong_dlc + r.decode.unexpected_cob_id, 0u);
}

TEST(CaptureCheck, ReceivedFramesMayBeLoggedLate) {
  auto v = session();
  const std::string capture = capture_text(v);
  // The TPDOs of the first cycle read only after the next cycle's RPDOs were sent.
  std::vector<Line> logged = v;
  auto it = logged.begin() + 9;  // 181 of cycle 0, then 281, then cycle 1's 201, 301
  std::rotate(it, it + 2, it + 4);
  const CaptureCheck r = run(capture, runtime_text(logged));
  EXPECT_TRUE(r.ok) << errors(r);
  EXPECT_EQ(r.max_lateness_frames, 2);
}

TEST(CaptureCheck, ReceivedBeforeItWasOnTheBusFails) {
  auto v = session();
  std::vector<Line> logged = v;
  std::swap(logged[8], logged[9]);  // SYNC of cycle 0 logged after the TPDO it caused
  const CaptureCheck r = run(capture_text(v), runtime_text(logged));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("came after it"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, MasterFrameMissingFromTheBusFails) {
  auto v = session();
  std::vector<Line> bus = v;
  bus.erase(bus.begin() + 12);  // 301 of cycle 1
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("301#0000000000000001 was sent (logged) but is not on the bus"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, MasterFramesInAnotherOrderFail) {
  auto v = session();
  std::vector<Line> bus = v;
  std::swap(bus[6].frame, bus[7].frame);  // RPDO1 and RPDO2 of cycle 0 swapped on the bus
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_FALSE(r.ok);
}

TEST(CaptureCheck, DifferentPayloadFails) {
  auto v = session();
  std::vector<Line> bus = v;
  bus[11].frame = "301#00000000000000FF";
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_FALSE(r.ok);
}

TEST(CaptureCheck, DriveFrameTheFirmwareDidNotLogFails) {
  auto v = session();
  std::vector<Line> logged = v;
  logged.erase(logged.begin() + 14);  // the TPDO1 of cycle 1
  EXPECT_FALSE(run(capture_text(v), runtime_text(logged)).ok);
  CaptureCheckOptions reported_overflow;
  reported_overflow.allowed_missing = 1;  // rapl-arm reported one receive overflow
  const CaptureCheck r = run(capture_text(v), runtime_text(logged), reported_overflow);
  EXPECT_TRUE(r.ok) << errors(r);
  EXPECT_EQ(r.drive_frames_missing, 1u);
}

TEST(CaptureCheck, ReceiveTimestampMustBeTheKernels) {
  auto v = session();
  std::vector<Line> logged = v;
  logged[14].logged_us += 1;  // a TPDO1 with a timestamp the kernel did not give
  EXPECT_FALSE(run(capture_text(v), runtime_text(logged)).ok);
}

TEST(CaptureCheck, MasterFrameOnTheBusBeforeItWasSentFails) {
  auto v = session();
  std::vector<Line> logged = v;
  logged[6].logged_us = v[6].bus_us + 1;
  const CaptureCheck r = run(capture_text(v), runtime_text(logged));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("before the firmware logged sending it"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, WrongDlcFromTheMasterFailsEvenIfLogged) {
  auto v = session();
  v[8].frame = "080#00";  // a SYNC with a payload, in both logs
  const CaptureCheck r = run(capture_text(v), runtime_text(v));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("the master sent a SYNC with DLC 1"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, CorruptedDriveFramesCountButMustMatch) {
  auto v = session();
  v[9].frame = "181#2706";  // a TPDO1 cut short by fault injection, seen by both
  const CaptureCheck ok = run(capture_text(v), runtime_text(v));
  EXPECT_TRUE(ok.ok) << errors(ok);
  EXPECT_EQ(ok.invalid, 1u);
  std::vector<Line> logged = v;
  logged[9].frame = "181#270608";
  EXPECT_FALSE(run(capture_text(v), runtime_text(logged)).ok);
}

TEST(CaptureCheck, IdOutsideTheConnectionSetFails) {
  auto v = session();
  std::vector<Line> bus = v;
  bus.insert(bus.begin() + 10, Line{bus[9].bus_us + 1, 0, "001#00", false});
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("COB-ID outside the CSP connection set"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, SdoResponseWithoutRequestFails) {
  auto v = session();
  v.insert(v.begin() + 4, Line{v[3].bus_us + 1, v[3].bus_us + 1, "582#4300100092010200", false});
  const CaptureCheck r = run(capture_text(v), runtime_text(v));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("SDO response from node 2 without a request"), std::string::npos) << errors(r);
}

TEST(CaptureCheck, BadHeartbeatStateFails) {
  auto v = session();
  v[5].frame = "701#03";
  const CaptureCheck r = run(capture_text(v), runtime_text(v));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(errors(r).find("bad heartbeat state"), std::string::npos) << errors(r);
  EXPECT_EQ(r.decode.bad_heartbeat_state, 1u);
}

TEST(CaptureCheck, CaptureInKernelTimestampOrder) {
  // With several CPUs candump's queue may hold two frames out of stamp order: bus order is the
  // stamp order.
  auto v = session();
  std::vector<Line> bus = v;
  std::swap(bus[2], bus[3]);  // the SDO response queued before its request
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_TRUE(r.ok) << errors(r);
  EXPECT_EQ(r.capture_reordered, 2u);
}

TEST(CaptureCheck, FramesBeforeTheFirmwareStartedAreOutsideItsView) {
  auto v = session();
  std::vector<Line> bus = v;
  bus.insert(bus.begin(), Line{v[0].bus_us - 500, 0, "701#00", false});  // a boot-up before rapl-arm ran
  const CaptureCheck r = run(capture_text(bus), runtime_text(v));
  EXPECT_TRUE(r.ok) << errors(r);
  EXPECT_EQ(r.leading_frames, 1u);
}

TEST(CaptureCheck, KilledFirmwareLosesItsLogsEnd) {
  auto v = session();
  std::vector<Line> logged(v.begin(), v.begin() + 12);
  EXPECT_FALSE(run(capture_text(v), runtime_text(logged)).ok);
  CaptureCheckOptions cut;
  cut.runtime_log_cut = true;
  EXPECT_TRUE(run(capture_text(v), runtime_text(logged), cut).ok);
}

}  // namespace
}  // namespace rapl::hil
