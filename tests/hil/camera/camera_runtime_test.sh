#!/usr/bin/env bash
# rapl-hil-camera feeding rapl-runtime end to end (docs/hil.md "Camera", docs/runtime.md): the
# runtime reads 3 seeded episodes from the camera's socket with a small artifact
# (make_runtime_test_files), prints every frame in order with a finite reward and its GT, one line
# per episode with the demo, Spearman's rho and drop counts, and a summary; both exit 0; the same
# seed gives the same output. Then the failures: no camera, an unknown source kind, a camera
# killed mid-stream (exit 1, the reader's message), and TCP.
#   camera_runtime_test.sh <rapl-hil-camera> <rapl-runtime> <make_runtime_test_files>
set -uo pipefail
CAM=$1
RT=$2
MAKE=$3
WORK=$(mktemp -d)
cam_pid=
trap '[ -n "$cam_pid" ] && kill $cam_pid 2>/dev/null; rm -rf "$WORK"' EXIT
source "$(dirname "$0")/../../support/checks.sh"

"$MAKE" "$WORK" || { echo "FAIL: could not write the test files"; exit 1; }
ART="$WORK/robot.rapl"   # 32x32 encoder, 3 demos, max 30 frames

# run_pair NAME SEED [runtime options...]: camera (3 episodes x 20 frames, no pacing, blocking) and
# runtime; outputs in $WORK/NAME.{cam,rt,err}, exit codes in cam_rc / rt_rc.
run_pair() {
  local name=$1 seed=$2; shift 2
  "$CAM" --listen "$WORK/$name.sock" --episodes 3 --length 20 --seed "$seed" --fps 0 --when-slow block \
    --accept-timeout-s 60 >"$WORK/$name.cam" 2>&1 &
  cam_pid=$!
  # --queue-frames 64 > 60 frames: nothing is dropped, so every frame must arrive.
  "$RT" reward --artifact "$ART" --source "hil:$WORK/$name.sock" --queue-frames 64 "$@" >"$WORK/$name.rt" 2>"$WORK/$name.err"
  rt_rc=$?
  wait $cam_pid; cam_rc=$?
  cam_pid=
}

# JSON lines: frames in order, finite rewards, per-episode results, summary.
run_pair json 7 --json
[ $rt_rc -eq 0 ] && pass "runtime exits 0" || fail "runtime exit $rt_rc: $(cat "$WORK/json.err")"
[ $cam_rc -eq 0 ] && pass "camera exits 0" || fail "camera exit $cam_rc: $(cat "$WORK/json.cam")"
grep -q "3 episodes, 60 frames rendered, 60 sent, 0 dropped" "$WORK/json.cam" && pass "camera summary" \
  || fail "camera summary: $(cat "$WORK/json.cam")"
python3 - "$WORK/json.rt" <<'PY' && pass "frames and episodes in order, rewards finite, rho per episode" || fail "JSON checks: $(head -c 3000 "$WORK/json.rt")"
import json, math, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
frames = [l for l in lines if l["type"] == "frame"]
episodes = [l for l in lines if l["type"] == "episode"]
summary = [l for l in lines if l["type"] == "summary"]
assert len(frames) == 60 and len(episodes) == 3 and len(summary) == 1, (len(frames), len(episodes), len(summary))
assert [f["frame"] for f in frames] == list(range(60)), "camera indices 0..59 in order"
assert [f["episode"] for f in frames] == [k for k in range(3) for _ in range(20)]
assert all(f["status"] == "ok" and math.isfinite(f["reward"]) for f in frames)
assert [f["index"] for f in frames] == list(range(20)) * 3, "the pipeline restarts every episode"
assert all(isinstance(f["gt_reward"], float) and math.isfinite(f["gt_reward"]) for f in frames), "GT side channel"
assert all(abs(f["reward"] - (10 * f["ot_reward"] + 20)) < 1e-6 for f in frames)
for k, e in enumerate(episodes):
    assert e["episode"] == k and e["id"].startswith("ep-%04d " % k), e
    assert e["complete"] and e["frames_read"] == 20 and e["frames_rewarded"] == 20 and e["frames_refused"] == 0, e
    assert 0 <= e["closest_demo"] < 3, e
    assert e["spearman_final"] is None or -1 <= e["spearman_final"] <= 1, e
    assert e["frames_rendered"] == 20 and e["dropped_at_camera"] == 0 and e["dropped_in_queue"] == 0, e
assert sum(e["spearman_final"] is not None for e in episodes) >= 2, "rho is defined unless the GT is constant"
s = summary[0]
assert s["episodes"] == 3 and s["frames_read"] == 60 and s["camera_ended"] and s["source_error"] is None, s
assert s["dropped_at_camera"] == 0 and s["dropped_in_queue"] == 0, s
PY

# Deterministic by seed: the same seed gives the same frames, rewards and GT; another seed differs.
strip() { python3 -c '
import json, sys
for l in open(sys.argv[1]):
    j = json.loads(l)
    if j["type"] == "frame": j.pop("latency_us")
    if j["type"] == "summary": j.pop("memory_bytes")
    print(json.dumps(j))' "$1"; }
run_pair again 7 --json
[ $rt_rc -eq 0 ] && [ $cam_rc -eq 0 ] && diff <(strip "$WORK/json.rt") <(strip "$WORK/again.rt") >/dev/null \
  && pass "same seed, same output" || fail "seed 7 twice differs (rt $rt_rc, cam $cam_rc)"
run_pair other 8 --json
! diff <(strip "$WORK/json.rt") <(strip "$WORK/other.rt") >/dev/null && pass "another seed differs" || fail "seed 8 = seed 7"

# The table: per-frame rows, one line per episode with demo, rho and drops, the summary.
run_pair table 7
out=$(cat "$WORK/table.rt")
[ $rt_rc -eq 0 ] && pass "table exits 0" || fail "table exit $rt_rc"
rows=$(grep -cE '^ +[0-2] +[0-9]+ +[0-9.]+ +[0-9]+ .* ok$' <<<"$out")
[ "$rows" -eq 60 ] && pass "60 frame rows" || fail "frame rows: $rows"
eps=$(grep -cE '^episode [0-2] "ep-000[0-2] [a-z-]+": 20 frames read, 20 rewarded, 0 refused; closest demo [0-2] .*spearman rho vs GT: final .*20 rendered, dropped 0 at camera, 0 in runtime queue$' <<<"$out")
[ "$eps" -eq 3 ] && pass "3 episode lines" || fail "episode lines: $eps: $out"
[[ "$out" == *"summary   3 episodes, 60 frames read, 60 rewarded, 0 refused; dropped 0 at camera, 0 in runtime queue"* ]] \
  && pass "summary line" || fail "summary: $out"

# No camera: exit 2 naming the socket.
err=$("$RT" reward --artifact "$ART" --source "hil:$WORK/none.sock" 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] && [[ "$err" == *"none.sock: cannot connect"*"is rapl-hil-camera running?"* ]] && pass "no camera: exit 2" \
  || fail "no camera: exit $rc: $err"
# An unknown source kind: a usage error naming the valid ones.
err=$("$RT" reward --artifact "$ART" --source "rtsp://cam" 2>&1 >/dev/null); rc=$?
[ $rc -ne 0 ] && [[ "$err" == *"expected hil:<socket path>"* ]] && pass "unknown source kind refused" || fail "source kind: $rc $err"
err=$("$RT" reward --artifact "$ART" --source "hil:$WORK/x.sock" --video "$WORK/ep.avi" 2>&1 >/dev/null); rc=$?
[ $rc -ne 0 ] && pass "two sources refused" || fail "two sources: exit 0"

# The camera killed mid-stream: what arrived is reported, then exit 1 with the reader's message.
"$CAM" --listen "$WORK/kill.sock" --episodes 5 --length 50 --fps 20 --accept-timeout-s 60 >/dev/null 2>&1 &
cam_pid=$!
"$RT" reward --artifact "$ART" --source "hil:$WORK/kill.sock" --json >"$WORK/kill.rt" 2>"$WORK/kill.err" &
rt_pid=$!
for _ in $(seq 600); do [ "$(grep -c '"type":"frame"' "$WORK/kill.rt")" -ge 5 ] && break; sleep 0.05; done  # hang guard
kill -9 $cam_pid; wait $cam_pid 2>/dev/null; cam_pid=
wait $rt_pid; rc=$?
[ $rc -eq 1 ] && grep -qE "without end-of-stream|truncated|connection reset" "$WORK/kill.err" \
  && pass "camera killed: exit 1 with the reader's message" || fail "camera killed: exit $rc: $(cat "$WORK/kill.err")"
grep -q '"type":"summary"' "$WORK/kill.rt" && pass "camera killed: summary still printed" || fail "no summary after kill"

# TCP on a port the camera picks (port 0), read from its first line.
"$CAM" --listen tcp:127.0.0.1:0 --episodes 1 --length 10 --fps 0 --when-slow block --accept-timeout-s 60 >"$WORK/tcp.cam" 2>&1 &
cam_pid=$!
for _ in $(seq 600); do grep -q "listening on tcp:" "$WORK/tcp.cam" && break; sleep 0.05; done  # hang guard
port=$(sed -n 's/.*listening on tcp:127.0.0.1:\([0-9]*\):.*/\1/p' "$WORK/tcp.cam")
out=$("$RT" reward --artifact "$ART" --source "hil:tcp:127.0.0.1:$port" --queue-frames 64 2>&1); rc=$?
wait $cam_pid; cam_rc=$?; cam_pid=
[ $rc -eq 0 ] && [ $cam_rc -eq 0 ] && [[ "$out" == *"summary   1 episodes, 10 frames read"* ]] && pass "TCP" \
  || fail "TCP (port '$port', rt $rc, cam $cam_rc): $out"

# Without the GT side channel: rewards still, no rho, said so.
"$CAM" --listen "$WORK/nogt.sock" --episodes 1 --length 8 --fps 0 --when-slow block --no-gt --accept-timeout-s 60 >/dev/null 2>&1 &
cam_pid=$!
out=$("$RT" reward --artifact "$ART" --source "hil:$WORK/nogt.sock" --queue-frames 64 2>&1); rc=$?
wait $cam_pid; cam_rc=$?; cam_pid=
[ $rc -eq 0 ] && [ $cam_rc -eq 0 ] && [[ "$out" == *'"ep-0000 '*'8 rewarded, 0 refused;'*'; no GT side channel; 8 rendered'* ]] \
  && pass "--no-gt: no rho, said so" || fail "--no-gt (rt $rc, cam $cam_rc): $out"

# --max-frames stops mid-episode: exit 0, the cut episode's drop counts are not claimed; the camera
# sees its reader go (exit 1).
"$CAM" --listen "$WORK/max.sock" --episodes 2 --length 20 --fps 0 --when-slow block --accept-timeout-s 60 >"$WORK/max.cam" 2>&1 &
cam_pid=$!
out=$("$RT" reward --artifact "$ART" --source "hil:$WORK/max.sock" --queue-frames 64 --max-frames 25 2>&1); rc=$?
wait $cam_pid; cam_rc=$?; cam_pid=
[ $rc -eq 0 ] && [[ "$out" == *'episode 1 "ep-0001 '*'5 frames read'*'drop counts unknown (episode cut short)'* ]] \
  && [[ "$out" == *"summary   2 episodes, 25 frames read"* ]] && pass "--max-frames" \
  || fail "--max-frames (rt $rc): $out"
[ $cam_rc -eq 1 ] && grep -q "reader disconnected" "$WORK/max.cam" && pass "camera: reader gone, exit 1" \
  || fail "camera after --max-frames: exit $cam_rc: $(cat "$WORK/max.cam")"

echo "$failures failure(s)"
[ $failures -eq 0 ]
