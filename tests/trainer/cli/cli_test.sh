#!/usr/bin/env bash
# End-to-end checks of the rapl command's data and preference tools, including every bad-input
# case of issue 2: each must fail with a message naming the file/line/episode, exit non-zero and
# leave the user's files as they were.
#   cli_test.sh <path to rapl>
set -uo pipefail
RAPL=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export RAPL_QUIET=1 SOURCE_DATE_EPOCH=1765742400
source "$(dirname "$0")/../../support/checks.sh"

D=$WORK/avoid
expect_ok "record" "$RAPL" sim record --task avoid --embodiment medium-stick --episodes 8 --heldout 2 --length 16 --seed 4 --out "$D"
expect_ok "data check" "$RAPL" data check "$D"
spread=$("$RAPL" data check "$D" | tail -n 1)
[[ "$spread" =~ "GT returns "[-0-9.e+]+" to "[-0-9.e+]+", 10 equal bins ["([0-9]+" "){9}[0-9]+"], largest bin "[0-9]+"% (uniform 10%), KS distance to uniform "[0-9.]+ ]] \
  && pass "data check prints how the GT returns spread" || fail "data check's spread line: $spread"
# The videos are FFV1 that ffmpeg itself reads, with every frame.
if command -v ffprobe >/dev/null; then
  probe=$(ffprobe -v error -count_frames -select_streams v:0 \
      -show_entries stream=codec_name,width,height,nb_read_frames -of csv=p=0 "$D/episodes/ep-0000.avi")
  [ "$probe" = "ffv1,112,112,16" ] && pass "ffprobe reads the video" || fail "ffprobe says: $probe"
else
  fail "ffprobe not installed (scripts/bootstrap installs ffmpeg)"
fi
expect_ok "render" "$RAPL" sim render "$D" --out "$WORK/grid.png"
[ -s "$WORK/grid.png" ] && pass "grid.png written" || fail "grid.png missing"
expect_ok "prefs simulate" "$RAPL" prefs simulate --data "$D" --triplets 10 --seed 1 --out "$WORK/p.jsonl"
expect_ok "prefs check" "$RAPL" prefs check "$WORK/p.jsonl" --data "$D"
grep -q '"time":"2025-12-14T20:00:00Z"' "$WORK/p.jsonl" && pass "SOURCE_DATE_EPOCH sets time" || fail "time field"

# Names.
expect_fail "unknown task" "unknown task 'sort' \(valid: avoid, group\)" \
  "$RAPL" sim record --task sort --episodes 2 --out "$WORK/x"
expect_fail "unknown embodiment" "valid: short-stick, medium-stick, gripper" \
  "$RAPL" sim record --embodiment tentacle --episodes 2 --out "$WORK/x"
[ ! -e "$WORK/x" ] && pass "nothing written for bad names" || fail "bad names left $WORK/x"

# An output folder that already holds a different dataset: refused, untouched.
before=$(cat "$D/manifest.json")
expect_fail "existing dataset" "already exists and holds a dataset \(2d/avoid/medium-stick, seed 4" \
  "$RAPL" sim record --task group --episodes 2 --length 8 --seed 9 --out "$D"
[ "$before" = "$(cat "$D/manifest.json")" ] && pass "existing dataset untouched" || fail "dataset changed"

# Existing preference file: refused without --append.
cp "$WORK/p.jsonl" "$WORK/p.orig"
expect_fail "existing prefs" "already exists; nothing was written" \
  "$RAPL" prefs simulate --data "$D" --triplets 5 --seed 2 --out "$WORK/p.jsonl"
cmp -s "$WORK/p.jsonl" "$WORK/p.orig" && pass "prefs untouched" || fail "prefs changed"

# A preference naming an episode the dataset lacks.
sed '3s/"closer":"ep-[0-9]*"/"closer":"ep-9999"/' "$WORK/p.orig" > "$WORK/missing.jsonl"
expect_fail "missing episode" "missing.jsonl:3: episode 'ep-9999' is not in the dataset" \
  "$RAPL" prefs check "$WORK/missing.jsonl" --data "$D"

# A JSONL line that does not parse, and a half-written last line.
{ head -n 4 "$WORK/p.orig"; echo '{"anchor": oops}'; } > "$WORK/badline.jsonl"
expect_fail "bad JSONL line" "badline.jsonl:5: not valid JSON" "$RAPL" prefs check "$WORK/badline.jsonl" --data "$D"
{ head -n 6 "$WORK/p.orig"; printf '{"anchor":"ep-0001","clo'; } > "$WORK/partial.jsonl"
expect_fail "partial last line" "partial.jsonl:7: partial last line" "$RAPL" prefs check "$WORK/partial.jsonl" --data "$D"
cp "$WORK/partial.jsonl" "$WORK/partial.orig"
expect_fail "no append to a damaged file" "partial last line" \
  "$RAPL" prefs simulate --data "$D" --triplets 2 --out "$WORK/partial.jsonl" --append
cmp -s "$WORK/partial.jsonl" "$WORK/partial.orig" && pass "damaged file untouched" || fail "damaged file changed"

# A missing and a corrupt video; a corrupt states file.
C=$WORK/corrupt
cp -r "$D" "$C"
rm "$C/episodes/ep-0003.avi"
expect_fail "missing video" "ep-0003.avi: .*video is missing" "$RAPL" data check "$C"
head -c 300 "$D/episodes/ep-0003.avi" > "$C/episodes/ep-0003.avi"
expect_fail "corrupt video" "ep-0003.avi" "$RAPL" data check "$C"
cp "$D/episodes/ep-0003.avi" "$C/episodes/ep-0003.avi"
sed -i '5s/.*/{"t":4,"reward":/' "$C/episodes/ep-0005.jsonl"
expect_fail "corrupt states" "ep-0005.jsonl:5: not valid JSON" "$RAPL" data check "$C"
expect_fail "not a dataset" "not a dataset folder" "$RAPL" data check "$WORK/nothing-here"

# The arm world writes MuJoCo's model files to the temporary directory: a variable pointing at no
# directory is named (TEMP is easily set for something else), and nothing is written.
expect_fail "no temporary directory" "TEMP=$WORK/none is not a directory" \
  env -u TMPDIR -u TMP -u TEMPDIR TEMP="$WORK/none" \
  "$RAPL" sim record --world arm --task group --robot panda --episodes 1 --heldout 0 --out "$WORK/arm-x"
[ ! -e "$WORK/arm-x" ] && pass "nothing written without a temporary directory" || fail "left $WORK/arm-x"

# Usage errors exit non-zero too.
expect_fail "missing --out" "out" "$RAPL" sim record --episodes 2

if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "all CLI checks passed"
