#!/usr/bin/env bash
# rapl pretrain on the command line: a short run with the temporal-order term on frames of its own
# (it prints and plots the term alone), and its refusals, bad option values among them (each exits
# non-zero with a message and leaves the files as they were).
#   pretrain_cli_test.sh <rapl>
set -uo pipefail
RAPL=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
source "$(dirname "$0")/../../support/checks.sh"

D=$WORK/avoid
"$RAPL" sim record -q --task avoid --episodes 6 --heldout 0 --length 24 --seed 5 --out "$D" >/dev/null \
  || { echo "FAIL: record"; exit 1; }
P=(pretrain -q --data "$D" --backbone small-resnet --steps 3 --batch 8 --threads 1 --seed 2)
if out=$("$RAPL" "${P[@]}" --order-weight 1 --order-frames 8 --order-group 4 --out "$WORK/ordered.pt" 2>&1); then
  [[ "$out" =~ "temporal-order term "[0-9.]+" -> "[0-9.]+" (3 of 3 steps had one)" ]] \
    && pass "the order term is printed alone" || fail "no order-term line: $out"
  [ -s "$WORK/ordered.pt" ] && [ -s "$WORK/ordered.pt.loss.png" ] && pass "the file and its loss plot are written" \
    || fail "missing ordered.pt or its plot"
else
  fail "pretrain with --order-frames: $out"
fi
out=$("$RAPL" "${P[@]}" --out "$WORK/plain.pt" 2>&1)
[[ "$out" != *"temporal-order"* ]] && pass "no order-term line with the term off" || fail "order-term line without the term: $out"

expect_fail "--order-group needs --order-frames" "requires --order-frames" \
  "$RAPL" "${P[@]}" --order-weight 1 --same-video 3 --order-group 4 --out "$WORK/a.pt"
expect_fail "--order-frames a multiple of --order-group" "multiple" \
  "$RAPL" "${P[@]}" --order-weight 1 --order-frames 10 --order-group 4 --out "$WORK/b.pt"
expect_fail "--order-frames needs --order-weight" "order-weight" \
  "$RAPL" "${P[@]}" --order-frames 8 --out "$WORK/c.pt"
expect_fail "the term needs groups or frames" "same-video >= 3" \
  "$RAPL" "${P[@]}" --order-weight 1 --out "$WORK/d.pt"
expect_fail "InfoNCE's temperature must be > 0" "--temperature .*must be finite and > 0" \
  "$RAPL" "${P[@]}" --temperature 0 --out "$WORK/e.pt"
expect_fail "the learning rate must be > 0" "--lr must be finite and > 0" \
  "$RAPL" "${P[@]}" --lr -1 --out "$WORK/f.pt"
expect_fail "a positive pair is at least one frame apart" "--max-offset must be >= 1" \
  "$RAPL" "${P[@]}" --max-offset 0 --out "$WORK/g.pt"
expect_fail "a colour gain below 1" "--colour-gain must be >= 0 and < 1" \
  "$RAPL" "${P[@]}" --colour-gain 1 --out "$WORK/h.pt"
expect_fail "grayscale is a probability" "--grayscale is a probability" \
  "$RAPL" "${P[@]}" --grayscale 2 --out "$WORK/i.pt"
expect_fail "the shift is a number of pixels" "--shift must be >= 0" \
  "$RAPL" "${P[@]}" --shift -1 --out "$WORK/j.pt"
for f in a b c d e f g h i j; do [ -e "$WORK/$f.pt" ] && fail "$f.pt was written"; done
cp "$WORK/plain.pt" "$WORK/keep.pt"
expect_fail "an existing file is not overwritten" "already exists" \
  "$RAPL" "${P[@]}" --order-weight 1 --order-frames 8 --out "$WORK/plain.pt"
cmp -s "$WORK/plain.pt" "$WORK/keep.pt" && pass "the existing file is unchanged" || fail "plain.pt changed"

[ "$failures" -eq 0 ] && echo "all pretrain checks passed" || { echo "$failures failure(s)"; exit 1; }
