#!/usr/bin/env bash
# ctest hil_qemu_camera: hil/qemu/run --camera-job (the kernel's vivid V4L2 test driver in qemu,
# read by rapl-runtime's V4L2 frame source through OpenCV), then checks what came out: the exit
# code, 30 frames in order, each rewarded with a finite reward, a consistent summary, the device
# named in the output, the format the V4L2 core logged, and that /dev/video9 (no such device)
# fails naming the device. See docs/hil.md, "Real kernel: qemu".
#   run_qemu_camera.sh <hil/qemu/run> <build dir> <make_runtime_test_files> <results dir>
set -uo pipefail
run=$1 build=$2 make_files=$3 out=$4
frames=30
source "$(dirname "$0")/../../support/checks.sh"
command -v python3 >/dev/null || { echo "FAIL: python3 is needed to check the JSON lines"; exit 1; }

# The artifact: the runtime tests' synthetic one (32x32x3 encoder, 3 demos, max 30 frames).
files="$out.files"
rm -rf "$files"
"$make_files" "$files" >/dev/null || { echo "FAIL: make_runtime_test_files $files"; exit 1; }

t0=$(date +%s)
"$run" --build-dir "$build" --out "$out" --timeout 200 --camera-job "$files/robot.rapl" --camera-frames "$frames"
rc=$?
echo "hil_qemu_camera: hil/qemu/run exit $rc after $(( $(date +%s) - t0 )) s"
[ "$rc" -eq 3 ] || [ "$rc" -eq 2 ] && { echo "FAIL: no results from the VM (exit $rc)"; exit 1; }
cam="$out/camera"

# 1. rapl-runtime reward --camera /dev/video0 --json: exit 0, nothing on stderr but warnings.
status=$(cat "$cam/reward.status" 2>/dev/null)
[ "$status" = 0 ] && [ "$rc" -eq 0 ] && pass "reward --camera /dev/video0 exits 0" ||
  fail "reward --camera /dev/video0 exit '$status' (job $rc): $(cat "$cam/reward.err" 2>/dev/null)"

# 2. The JSON lines: $frames frames in order, each ok with finite numbers; the summary agrees.
python3 - "$cam/reward.jsonl" "$frames" <<'EOF' && pass "$frames frames in order, each rewarded, summary consistent" || fail "JSON lines (above)"
import json, math, sys
path, n = sys.argv[1], int(sys.argv[2])
lines = [json.loads(l) for l in open(path) if l.strip()]
frames = [l for l in lines if l["type"] == "frame"]
summary = [l for l in lines if l["type"] == "summary"]
assert len(frames) == n and len(summary) == 1, f"{len(frames)} frame lines, {len(summary)} summaries"
assert lines[-1]["type"] == "summary", "the summary is not last"
finite = lambda v: isinstance(v, (int, float)) and math.isfinite(v)
t_prev = -1.0
for k, f in enumerate(frames):
    assert f["frame"] == k and f.get("index") == k, f"frame {k}: source index {f['frame']}, episode index {f.get('index')}"
    assert f["status"] == "ok", f"frame {k} refused: {f['status']} ({f.get('reason')})"
    for key in ("reward", "ot_reward", "total_cost"):
        assert finite(f[key]), f"frame {k}: {key} = {f[key]}"
    assert abs(f["reward"] - (10 * f["ot_reward"] + 20)) < 1e-6, f"frame {k}: reward is not 10 * ot + 20"
    assert 0 <= f["closest_demo"] < 3, f"frame {k}: closest demo {f['closest_demo']}"
    assert finite(f["t_s"]) and f["t_s"] >= t_prev, f"frame {k}: timestamp {f['t_s']} after {t_prev}"
    t_prev = f["t_s"]
s = summary[0]
assert s["frames_read"] == n and s["frames_rewarded"] == n and s["frames_refused"] == 0, s
assert s["source_error"] is None, s["source_error"]
assert s["source"].startswith("camera /dev/video0"), s["source"]
assert len(s["episode_rewards"]) == n and all(finite(v) for v in s["episode_rewards"]), s["episode_rewards"]
assert s["closest_demo"] == s["offline_closest_demo"] == frames[-1]["closest_demo"], s
assert finite(s["offline_max_abs_diff"]) and s["offline_max_abs_diff"] <= 1e-4, s["offline_max_abs_diff"]
# vivid's test pattern carries a moving time / frame-counter overlay: the frames are not all one image.
assert len({round(f["ot_reward"], 6) for f in frames}) > 1, "every frame gave the same reward"
print(f"{n} frames, t_s 0..{t_prev:.3f} s, mean reward {s['mean_reward']:.5f}, "
      f"streaming vs offline {s['offline_max_abs_diff']:.2e}")
EOF

# 3. The device: vivid's capture node, and the table's source line names it with its size.
grep -q '^/dev/video0: vivid-000-vid-cap' "$cam/devices.txt" 2>/dev/null && pass "/dev/video0 is vivid's capture node" ||
  fail "devices: $(cat "$cam/devices.txt" 2>/dev/null)"
src=$(grep '^source' "$cam/table.out" 2>/dev/null)
[ "$(cat "$cam/table.status" 2>/dev/null)" = 0 ] && [[ "$src" =~ camera\ /dev/video0\ \(V4L2,\ [0-9]+x[0-9]+\) ]] &&
  pass "table run: $src" || fail "table run: exit $(cat "$cam/table.status" 2>/dev/null): $(cat "$cam/table.out" 2>/dev/null)"
rows=$(grep -cE '^ +[0-9]+ +[0-9.]+ +[0-9]+ .* ok$' "$cam/table.out" 2>/dev/null)
[ "$rows" -eq 3 ] && pass "table run: 3 rewarded rows" || fail "table run: $rows rewarded rows"

# 4. What OpenCV negotiated, as the kernel's V4L2 core logged it (VIDIOC_S_FMT).
fmt=$(grep -m1 'VIDIOC_S_FMT' "$cam/v4l2-ioctls.log" 2>/dev/null | sed 's/.*VIDIOC_S_FMT: //')
[ -n "$fmt" ] && pass "negotiated: $fmt" || fail "no VIDIOC_S_FMT in the guest's dmesg"

# 5. No such device: a non-zero exit and a message naming /dev/video9.
mstatus=$(cat "$cam/missing.status" 2>/dev/null)
merr=$(cat "$cam/missing.err" 2>/dev/null)
[ -n "$mstatus" ] && [ "$mstatus" != 0 ] && [[ "$merr" == *"/dev/video9: no such device"* ]] &&
  pass "/dev/video9: exit $mstatus, $merr" || fail "/dev/video9: exit '$mstatus': $merr"

[ "$failures" -eq 0 ] && echo "hil_qemu_camera: all checks passed" || echo "hil_qemu_camera: $failures failed"
exit $((failures > 0))
