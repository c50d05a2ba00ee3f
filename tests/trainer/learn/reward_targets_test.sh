#!/usr/bin/env bash
# scripts/reward-targets (the targets table of scripts/reward-benchmark) on hand-made reports:
# each verdict at and beside its threshold, counts the sweep did not run, a run without the
# variant, and the refusals of a missing or malformed report.
#   reward_targets_test.sh <scripts/reward-targets>
set -uo pipefail
TARGETS=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
source "$(dirname "$0")/../../support/checks.sh"

# report DIR "method:triplets:rho ..." writes DIR/report.json with those rows and the ceilings.
report() {
  mkdir -p "$1"
  python3 - "$1/report.json" "$2" <<'PY'
import json, sys
rows = [{"method": "ceiling:oracle-embedding-ot", "triplets": 0, "rho_mean": 0.958},
        {"method": "ceiling:linear-probe", "triplets": 0, "rho_mean": 0.594}]
for item in sys.argv[2].split():
    method, triplets, rho = item.split(":")
    rows.append({"method": method, "triplets": int(triplets), "rho_mean": float(rho)})
json.dump({"rows": rows}, open(sys.argv[1], "w"))
PY
}
O=$WORK/out
# avoid: the variant exactly at 0.6 and +0.15 (0.60 - 0.45 is 0.1499999... in floating point),
# RAPL just under both; level with RLHF at 50.
report "$O/avoid-sweep" "rapl:25:0.5994 rapl:50:0.40 rapl:150:0.5994 rapl-last-stage:25:0.60 rapl-last-stage:50:0.45
                   rapl-last-stage:150:0.60 rlhf:25:0.45 rlhf:50:0.45 rlhf:150:0.5"
# group: head-only only, and no 50 in its sweep.
report "$O/group-sweep" "rapl:25:0.70 rapl:150:0.65 rlhf:25:0.50 rlhf:150:0.6"
report "$O/avoid-to-medium-stick" "rapl:25:0.3 rapl:150:0.5 rapl-last-stage:150:0.4996 rlhf:150:0.4"
report "$O/avoid-to-gripper" "rapl:25:0.3 rapl:150:0.4 rlhf:150:0.4"
report "$O/group-to-medium-stick" "rapl:25:0.3 rapl:100:0.51 rlhf:100:0.4"
report "$O/group-to-gripper" "rapl:150:0.2 rlhf:150:0.3"

out=$("$TARGETS" "$O" 2>&1) && pass "exits 0 on complete reports" || fail "exit status: $out"
# expect_row NAME REGEX: one line of the table matches REGEX.
expect_row() {
  if grep -Eq "$2" <<< "$out"; then pass "$1"; else fail "$1: no line matches /$2/ in:
$out"; fi
}
expect_row "0.6 at 150 met at the threshold" '^\| rho >= 0\.6 at 150 triplets \| avoid-sweep \| rapl-last-stage \| 0\.600 \| \*\*yes\*\* \| 0\.958 \| 0\.594 \|$'
expect_row "0.5994 is shown as 0.599 and misses" '^\| rho >= 0\.6 at 150 triplets \| avoid-sweep \| rapl \| 0\.599 \| no \|'
expect_row "+0.15 at 25 met at the threshold" '^\| RAPL - RLHF >= \+0\.15 at 25 triplets \| avoid-sweep \| rapl-last-stage \| \+0\.150 \(0\.600 vs RLHF 0\.450\) \| \*\*yes\*\* \|'
expect_row "+0.1494 misses" '^\| RAPL - RLHF >= \+0\.15 at 25 triplets \| avoid-sweep \| rapl \| \+0\.149 \(0\.599 vs RLHF 0\.450\) \| no \|'
expect_row "level with RLHF at 50 is met" '^\| RAPL >= RLHF at 50 triplets \| avoid-sweep \| rapl-last-stage \| \+0\.000 .* \| \*\*yes\*\* \|'
expect_row "behind RLHF at 50 misses" '^\| RAPL >= RLHF at 50 triplets \| avoid-sweep \| rapl \| -0\.050 \(0\.400 vs RLHF 0\.450\) \| no \|'
expect_row "a count not in the sweep is not measured" '^\| RAPL >= RLHF at 50 triplets \| group-sweep \| rapl \| not measured \(50 not in the sweep\) \| - \|'
grep -q '| group-sweep | rapl-last-stage |' <<< "$out" && fail "a method that did not run has rows" || pass "no rows for a method that did not run"
expect_row "cross-embodiment at the largest count" '^\| cross-embodiment rho >= 0\.5 at 150 triplets \| avoid-to-medium-stick \| rapl \| 0\.500 \(RLHF 0\.400\) \| \*\*yes\*\* \|'
expect_row "cross-embodiment just under 0.5 (shown 0.500) is met as shown" '^\| cross-embodiment rho >= 0\.5 at 150 triplets \| avoid-to-medium-stick \| rapl-last-stage \| 0\.500 .* \| \*\*yes\*\* \|'
expect_row "cross-embodiment at 100 when that is the largest" '^\| cross-embodiment rho >= 0\.5 at 100 triplets \| group-to-medium-stick \| rapl \| 0\.510 \(RLHF 0\.400\) \| \*\*yes\*\* \|'
expect_row "cross-embodiment miss" '^\| cross-embodiment rho >= 0\.5 at 150 triplets \| group-to-gripper \| rapl \| 0\.200 \(RLHF 0\.300\) \| no \|'
expect_row "the count line" '^Met: 8 of the 13 measured \(target, run, method\) rows; 1 not measured\.$'

rm "$O/group-to-gripper/report.json"
expect_fail "a missing report is named" "group-to-gripper/report.json: No such file" "$TARGETS" "$O"
echo '{"rows": [' > "$O/group-to-gripper/report.json"
expect_fail "a malformed report is named" "group-to-gripper/report.json: not a rapl eval report" "$TARGETS" "$O"
expect_fail "usage" "usage" "$TARGETS"

[ "$failures" -eq 0 ] && echo "all reward-targets checks passed" || { echo "$failures failure(s)"; exit 1; }
