#!/usr/bin/env bash
# End-to-end checks of rapl-runtime on files written by make_runtime_test_files: reward on a video
# (table and JSON lines), on an image folder, an episode longer than max_frames, bench, inspect,
# and every bad input: truncated / corrupted / wrong-magic / missing artifact, missing or cut video,
# missing camera, no or two sources, unknown ISA. Each failure must exit non-zero with a message
# naming the check or the file.
#   runtime_cli_test.sh <rapl-runtime> <make_runtime_test_files>
set -uo pipefail
RT=$1
MAKE=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
source "$(dirname "$0")/../../support/checks.sh"

# Its own expect_fail, which replaces the shared one: it also checks the exit code.
# expect_fail NAME CODE REGEX CMD...: CMD exits with CODE (any non-zero if CODE is '*') and its
# stderr matches REGEX.
expect_fail() {
  local name=$1 code=$2 regex=$3; shift 3
  local err rc
  err=$("$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq 0 ]; then fail "$name (exited 0)"; return; fi
  if [ "$code" != "*" ] && [ $rc -ne "$code" ]; then fail "$name (exit $rc, expected $code): $err"; return; fi
  if [[ "$err" =~ $regex ]]; then pass "$name"; else fail "$name: stderr was: $err"; fi
}

"$MAKE" "$WORK" || { echo "FAIL: could not write the test files"; exit 1; }

# Inspect.
out=$("$RT" inspect "$WORK/robot.rapl" 2>&1) && [[ "$out" == *"reference"* ]] && pass "inspect" || fail "inspect: $out"

# Reward on a video: a table, the black frame refused, a summary with the offline check.
out=$("$RT" reward --artifact "$WORK/robot.rapl" --video "$WORK/ep.avi" 2>&1); rc=$?
[ $rc -eq 0 ] && pass "reward --video exits 0" || fail "reward --video exit $rc: $out"
[[ "$out" == *"refused: constant_frame"* ]] && pass "black frame refused" || fail "black frame: $out"
rows=$(grep -cE '^ +[0-9]+ +[0-9.]+ +[0-9]+ .* ok$' <<<"$out")
[ "$rows" -eq 19 ] && pass "19 rewarded rows" || fail "rewarded rows: $rows"
[[ "$out" == *"summary   20 frames read, 19 rewarded, 1 refused; closest demo"* ]] && pass "summary" || fail "summary: $out"
diff=$(sed -n 's/.*OT reward = \([0-9.e+-]*\) over 19 frames/\1/p' <<<"$out")
awk -v d="$diff" 'BEGIN { exit !(d != "" && d + 0 <= 1e-4) }' && pass "streaming = offline ($diff)" || fail "offline check: '$diff'"

# JSON lines: every line parses; 20 frame lines and one summary.
out=$("$RT" reward --artifact "$WORK/robot.rapl" --video "$WORK/ep.avi" --json 2>&1); rc=$?
[ $rc -eq 0 ] && pass "reward --json exits 0" || fail "reward --json exit $rc"
if command -v python3 >/dev/null; then
  python3 -c '
import json, sys
lines = [json.loads(l) for l in sys.stdin.read().splitlines()]
frames = [l for l in lines if l["type"] == "frame"]
summary = [l for l in lines if l["type"] == "summary"]
assert len(frames) == 20 and len(summary) == 1, (len(frames), len(summary))
ok = [f for f in frames if f["status"] == "ok"]
assert len(ok) == 19 and frames[5]["status"] == "constant_frame" and "reason" in frames[5]
assert all(abs(f["reward"] - (10 * f["ot_reward"] + 20)) < 1e-6 for f in ok)
s = summary[0]
assert s["source"].startswith("video "), s["source"]
assert len(s["episode_rewards"]) == 19 and s["offline_max_abs_diff"] <= 1e-4, s
assert s["closest_demo"] == s["offline_closest_demo"] == ok[-1]["closest_demo"]
' <<<"$out" && pass "JSON lines parse and agree" || fail "JSON lines: $out"
else
  grep -q '"type":"summary"' <<<"$out" && pass "JSON summary" || fail "JSON summary"
fi

# An image folder (non-image files ignored), resized 80x60 -> 32x32.
out=$("$RT" reward --artifact "$WORK/robot.rapl" --images "$WORK/images" --fps 4 2>&1) &&
  [[ "$out" == *"summary   10 frames read, 10 rewarded, 0 refused"* ]] && pass "reward --images" || fail "reward --images: $out"

# Longer than max_frames (30): the rest is refused as over capacity, never garbage.
out=$("$RT" reward --artifact "$WORK/robot.rapl" --video "$WORK/long.avi" 2>&1)
n=$(grep -c "refused: capacity_exceeded" <<<"$out")
[ "$n" -eq 4 ] && pass "capacity exceeded reported (4 frames)" || fail "capacity: $n: $out"

# Bench: percentiles and memory.
out=$("$RT" bench --artifact "$WORK/robot.rapl" --frames 200 --warmup 10 2>&1) &&
  [[ "$out" == *"p99"* && "$out" == *"VmHWM"* && "$out" == *"total "* ]] && pass "bench" || fail "bench: $out"
out=$("$RT" bench --artifact "$WORK/robot.rapl" --frames 50 --video "$WORK/ep.avi" --json 2>&1) &&
  [[ "$out" == *'"p99"'* && "$out" == *'"peak_rss"'* && "$out" == *'"refused":'* ]] && pass "bench --video --json" || fail "bench --json: $out"

# Bad artifacts: the reader's message names the check.
expect_fail "truncated artifact" 2 "truncated.rapl: truncated: file has [0-9]+ bytes, header says" \
  "$RT" reward --artifact "$WORK/truncated.rapl" --video "$WORK/ep.avi"
expect_fail "corrupted artifact" 2 "corrupt.rapl: bad checksum: section [0-9] \(.*\) CRC32C mismatch" \
  "$RT" reward --artifact "$WORK/corrupt.rapl" --video "$WORK/ep.avi"
expect_fail "wrong magic" 2 "badmagic.rapl: bad magic" "$RT" bench --artifact "$WORK/badmagic.rapl"
expect_fail "inspect corrupted" 2 "bad checksum" "$RT" inspect "$WORK/corrupt.rapl"
expect_fail "missing artifact" 2 "io error: cannot open .*missing.rapl" "$RT" reward --artifact "$WORK/missing.rapl" --video "$WORK/ep.avi"
# Bad sources.
expect_fail "missing video" 2 "nope.avi: no such file" "$RT" reward --artifact "$WORK/robot.rapl" --video "$WORK/nope.avi"
expect_fail "cut video" 1 "cut.avi: frame [0-9]+ of 20 could not be decoded" \
  "$RT" reward --artifact "$WORK/robot.rapl" --video "$WORK/cut.avi"
expect_fail "missing camera" 2 "/dev/video-rapl-none: no such device" \
  "$RT" reward --artifact "$WORK/robot.rapl" --camera /dev/video-rapl-none
expect_fail "no source" "*" "give one frame source" "$RT" reward --artifact "$WORK/robot.rapl"
expect_fail "two sources" "*" "excludes" "$RT" reward --artifact "$WORK/robot.rapl" --video a --images b
expect_fail "unknown isa" 2 "--isa sse9 is not available" "$RT" bench --artifact "$WORK/robot.rapl" --isa sse9
expect_fail "no artifact option" "*" "artifact is required" "$RT" reward --video "$WORK/ep.avi"

if [ $failures -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "all rapl-runtime checks passed"
