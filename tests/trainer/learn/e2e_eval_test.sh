#!/usr/bin/env bash
# Slow end-to-end check of reward learning: a small avoid dataset -> simulated-human triplets ->
# rapl eval. RAPL's held-out triplet accuracy must beat pretrained-OT's by at least 0.02 and
# chance (0.5) by at least 0.15 (measured with the shipped backbone: 0.833 vs 0.653, recipe S,
# docs/reward-learning.md, "The default backbone becomes recipe S"; P7 before it: 0.793 vs 0.667).
#   e2e_eval_test.sh <rapl> <backbone.pt>
set -euo pipefail
RAPL=$1 BACKBONE=$2
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export RAPL_QUIET=1
"$RAPL" sim record -q --task avoid --episodes 120 --heldout 40 --seed 1 --out "$WORK/avoid"
"$RAPL" sim record -q --task avoid --episodes 10 --expert --seed 2 --out "$WORK/experts"
"$RAPL" prefs simulate --data "$WORK/avoid" --triplets 150 --seed 3 --out "$WORK/p.jsonl"
# rapl features --last-stage fills the last-stage map cache; a second run computes nothing.
for expect in "500 frames computed" "0 frames computed"; do
  out=$("$RAPL" features --data "$WORK/experts" --backbone "$BACKBONE" --last-stage)
  echo "$out" | grep -q "experts: 10 episodes, 64x7x7 small-resnet last-stage input maps ($expect" ||
    { echo "rapl features --last-stage printed: $out (expected $expect)"; echo "e2e eval FAILED"; exit 1; }
done
ls "$WORK/experts/features/"small-resnet-*-last-stage-input.feat >/dev/null
"$RAPL" eval -q --data "$WORK/avoid" --demos "$WORK/experts" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" \
    --triplets 150 --seeds 1 --epochs 50 --rlhf-epochs 50 --out "$WORK/report"
for f in report.md data-efficiency.png rho-bars.png coupling.png; do
  [ -s "$WORK/report/$f" ] || { echo "missing $f"; exit 1; }
done
python3 - "$WORK/report/report.json" <<'PY'
import json, sys
rows = {(r["method"], r["triplets"]): r for r in json.load(open(sys.argv[1]))["rows"]}
rapl, pre = rows[("rapl", 150)]["triplet_accuracy"], rows[("pretrained-ot", 0)]["triplet_accuracy"]
print(f"held-out triplet accuracy: rapl {rapl:.3f}, pretrained-ot {pre:.3f}, chance 0.5")
ok = rapl >= pre + 0.02 and rapl >= 0.65
cats = rows[("rapl", 150)]["rho_by_category"]
print("rapl rho by category:", {c: round(v, 3) for c, v in cats.items()})
if not cats or not set(cats) <= {"preferred", "disliked", "partial", "failure", "unknown"}:
    print("rho_by_category missing or with unknown categories"); ok = False
print("e2e eval passed" if ok else "e2e eval FAILED")
sys.exit(0 if ok else 1)
PY
