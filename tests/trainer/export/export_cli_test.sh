#!/usr/bin/env bash
# End to end on a small dataset: record -> prefs -> train -> export -> inspect -> the runtime's
# reward on a held-out video and its cross-check against the trainer's float rewards; and the
# bad-input cases of export (each fails with a message, exits non-zero, leaves files as they were).
#   export_cli_test.sh <rapl> <rapl-runtime> <backbone.pt>
set -uo pipefail
RAPL=$1 RUNTIME=$2 BACKBONE=$3
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export RAPL_QUIET=1
source "$(dirname "$0")/../../support/checks.sh"

D=$WORK/avoid E=$WORK/experts M=$WORK/model.pt A=$WORK/robot.rapl
expect_ok "record" "$RAPL" sim record -q --task avoid --episodes 24 --heldout 4 --length 20 --seed 5 --out "$D"
expect_ok "record experts" "$RAPL" sim record -q --task avoid --episodes 3 --expert --length 20 --seed 6 --out "$E"
expect_ok "prefs" "$RAPL" prefs simulate --data "$D" --triplets 20 --seed 1 --out "$WORK/p.jsonl"
expect_ok "train" "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --epochs 3 --demos "$E" --out "$M"
expect_ok "train on the paper's loss alone" "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" \
  --epochs 3 --demo-weight 0 --out "$WORK/paper.pt"
cmp -s "$M" "$WORK/paper.pt" && fail "the default loss trained the paper's-loss model" \
  || pass "the default loss (with the demo-anchored term) trains its own model"
expect_ok "train with the demo-anchored term" "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" \
  --backbone "$BACKBONE" --epochs 2 --demos "$E" --demo-weight 1 --loss-epsilon 0.3 --out "$WORK/anchored.pt"
out=$("$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --epochs 2 --demos "$E" \
  --demo-weight 1 --loss-epsilon 0.3 --demo-distance --out "$WORK/anchored-distance.pt" 2>&1)
[[ "$out" == *"validation return accuracy"* ]] && pass "training with demos prints the validation return accuracy" \
  || fail "no validation return accuracy: $out"
cmp -s "$WORK/anchored.pt" "$WORK/anchored-distance.pt" && fail "--demo-distance trained the same model" \
  || pass "--demo-distance trains its own model"
expect_fail "the default loss without demos" "demo-anchored term \(--demo-weight 1\) needs --demos.*--demo-weight 0 trains on the paper's loss alone" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --out "$WORK/no.pt"
expect_fail "demo weight without demos" "--demo-weight 2.5\) needs --demos" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demo-weight 2.5 --out "$WORK/no.pt"
[ ! -e "$WORK/no.pt" ] && pass "refused training wrote no model" || fail "refused training wrote $WORK/no.pt"
# Without --backbone, training uses the shipped file (this test's $BACKBONE): the same model.
expect_ok "train on the shipped backbone by default" "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" \
  --epochs 3 --demos "$E" --out "$WORK/default-backbone.pt"
cmp -s "$M" "$WORK/default-backbone.pt" && pass "the default backbone is the shipped one" \
  || fail "training without --backbone gave another model than with $BACKBONE"
cp "$M" "$WORK/model-before.pt"
expect_fail "train onto an existing model" "$(basename "$M"): already exists; nothing was written" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E" --epochs 1 --out "$M"
cmp -s "$M" "$WORK/model-before.pt" && pass "a refused training left the existing model as it was" \
  || fail "a refused training changed $M"
expect_fail "zero threads" "--threads: Value 0 not in range 1 to 256" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E" --threads 0 --out "$WORK/no.pt"
expect_fail "negative time-contrastive weight" "time-contrastive weight must be finite and >= 0" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demo-weight 0 --time-weight -1 --out "$WORK/no.pt"
[ ! -e "$WORK/no.pt" ] && pass "refused time-contrastive training wrote no model" || fail "refused training wrote $WORK/no.pt"
expect_fail "a frame stride with the time-contrastive term" "a frame stride above 1 cannot be combined with the time-contrastive term" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E" --frame-stride 2 --time-weight 1 --out "$WORK/no.pt"
expect_fail "patience below -1" "--patience: Value -2 not in range -1 to 100000" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E" --patience -2 --out "$WORK/no.pt"
expect_fail "a validation fraction of 1" "validation fraction must be in \[0, 1\), not 1$" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E" --val 1 --out "$WORK/no.pt"
[ ! -e "$WORK/no.pt" ] && pass "refused schedules wrote no model" || fail "refused training wrote $WORK/no.pt"
expect_ok "export" "$RAPL" export -q --model "$M" --demos "$E" --calib-data "$D" --calib-frames 64 --out "$A"
out=$("$RAPL" inspect "$A")
[[ "$out" == *"3 demos, dim 32, 60 frames"* ]] && pass "inspect shows the reference set" || fail "inspect: $out"
[[ "$out" == *"fully_connected"* && "$out" == *"112x112x3 RGB"* ]] && pass "inspect shows graph and input" || fail "inspect: $out"

# A failing export leaves an existing artifact as it was.
cp "$A" "$WORK/before.rapl"
expect_fail "bad calibration method" "unknown calibration method 'entropy' \(valid: minmax, percentile\)" \
  "$RAPL" export -q --model "$M" --demos "$E" --calib-data "$D" --calibration entropy --out "$A"
expect_fail "missing model" "nope.pt: no such file" \
  "$RAPL" export -q --model "$WORK/nope.pt" --demos "$E" --calib-data "$D" --out "$A"
expect_fail "not a dataset" "not a dataset folder" \
  "$RAPL" export -q --model "$M" --demos "$WORK/none" --calib-data "$D" --out "$A"
expect_ok "another backbone" "$RAPL" pretrain -q --data "$D" --steps 1 --batch 4 --out "$WORK/other.pt"
expect_fail "model from another backbone" "was trained on backbone small-resnet .*other.pt is small-resnet" \
  "$RAPL" export -q --model "$M" --backbone "$WORK/other.pt" --demos "$E" --calib-data "$D" --out "$A"
head -c 1000 "$A" > "$WORK/truncated.rapl"
expect_fail "inspect a truncated artifact" "truncated.rapl: truncated" "$RAPL" inspect "$WORK/truncated.rapl"
cmp -s "$A" "$WORK/before.rapl" && pass "artifact untouched by failed exports" || fail "artifact changed"

# The runtime reads what the trainer wrote, and agrees with the trainer's float rewards.
V="$D/$(python3 -c 'import json,sys; print([e["video"] for e in json.load(open(sys.argv[1]))["episodes"] if e["split"] == "heldout"][-1])' "$D/manifest.json")"
out=$("$RUNTIME" reward --artifact "$A" --video "$V" --json 2>&1) && pass "runtime reward" || fail "runtime reward: $out"
[ "$(grep -c '"reward"' <<<"$out")" -ge 20 ] && pass "a reward per frame" || fail "runtime output: $out"
expect_ok "expected" "$RAPL" expected --model "$M" --demos "$E" --data "$D" --episodes 4 --out "$WORK/expected.json"
out=$("$RUNTIME" check --artifact "$A" --expected "$WORK/expected.json" 2>&1) && pass "runtime check" || fail "runtime check: $out"
echo "$out"
# Loose, stable bounds (the measured figures are in docs/export.md): int8 follows float.
cos=$(grep -o 'int8 vs float mean [0-9.]*' <<<"$out" | awk '{print $5}')
rho=$(grep -o 'trainer reward mean [0-9.]*' <<<"$out" | awk '{print $4}')
awk -v c="${cos:-0}" 'BEGIN { exit !(c > 0.95) }' && pass "embedding cosine $cos > 0.95" || fail "embedding cosine '$cos'"
awk -v r="${rho:-0}" 'BEGIN { exit !(r > 0.9) }' && pass "reward Spearman $rho > 0.9" || fail "reward Spearman '$rho'"
expect_fail "check with a truncated artifact" "truncated" "$RUNTIME" check --artifact "$WORK/truncated.rapl" --expected "$WORK/expected.json"
# Where the runtime and the trainer choose different demos, the check prints both demos' total
# costs under each model (here the trainer's choice of the first episode is moved to a demo the
# runtime did not choose).
i8=$("$RUNTIME" check --artifact "$A" --expected "$WORK/expected.json" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["episodes"][0]["demo_int8"])')
python3 - "$WORK/expected.json" "$WORK/moved.json" "$WORK/short.json" "$i8" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
e = d["episodes"][0]
assert len(e["demo_costs"]) >= 2 and min(e["demo_costs"]) == e["demo_costs"][e["demo"]], "demo_costs disagree with demo"
e["demo"] = (int(sys.argv[4]) + 1) % len(e["demo_costs"])
json.dump(d, open(sys.argv[2], "w"))
e["demo_costs"] = e["demo_costs"][:1]
json.dump(d, open(sys.argv[3], "w"))
PY
[ $? -eq 0 ] && pass "rapl expected: the chosen demo has the lowest of demo_costs" || fail "demo_costs"
out=$("$RUNTIME" check --artifact "$A" --expected "$WORK/moved.json" 2>&1) || fail "check, demo moved: $out"
grep -Eq "^ +demos [0-9]+ \(trainer\) / [0-9]+ \(runtime\): trainer's total costs [0-9.]+ / [0-9.]+ \([-+][0-9.]+ %\), runtime's [0-9.]+ / [0-9.]+$" <<<"$out" \
  && pass "a different demo shows both demos' costs" || fail "no demo-cost line: $out"
out=$("$RUNTIME" check --artifact "$A" --expected "$WORK/moved.json" --json 2>&1)
python3 -c 'import json,sys; r = json.loads(sys.argv[1])["episodes"][0]; f = r["float_costs"]; assert len(f) == 2 and len(r["int8_costs"]) == 2 and abs(r["float_gap_percent"] - 100 * (f[1] - f[0]) / f[0]) < 1e-9' "$out" \
  && pass "--json: both demos' costs in the row" || fail "--json demo costs: $out"
expect_fail "demo costs of another count" "episode .*: 1 demo costs, the artifact has [0-9]+ demos" \
  "$RUNTIME" check --artifact "$A" --expected "$WORK/short.json"

# Videos of another frame size: pooled features have the same size at any resolution, so the
# model records its training videos' frame size and every command refuses others, naming them.
E96=$WORK/experts-96
expect_ok "record 96x96 experts" "$RAPL" sim record -q --task avoid --episodes 3 --expert --length 20 --seed 6 \
  --image-size 96 --out "$E96"
expect_fail "reward against 96x96 demos" "experts-96: the model was trained on 112x112 frames but these videos are 96x96" \
  "$RAPL" reward --model "$M" --demos "$E96" --video "$V"
expect_fail "train on 112x112 videos against 96x96 demos" "experts-96: its videos are 96x96 but .*avoid's are 112x112" \
  "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --demos "$E96" --out "$WORK/no.pt"
[ ! -e "$WORK/no.pt" ] && pass "refused training wrote no model" || fail "refused training wrote $WORK/no.pt"
expect_fail "eval against 96x96 demos" "experts-96: its videos are 96x96 but .*avoid's are 112x112" \
  "$RAPL" eval -q --data "$D" --demos "$E" --eval-demos "$E96" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" \
  --triplets 10 --seeds 1 --out "$WORK/no-report"
# Held-out videos are never trained on: eval refuses preferences that show one.
heldout_id=$(python3 -c 'import json,sys; print([e["id"] for e in json.load(open(sys.argv[1]))["episodes"] if e["split"] == "heldout"][0])' "$D/manifest.json")
python3 - "$WORK/p.jsonl" "$heldout_id" > "$WORK/p-heldout.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1]).read().splitlines()
t = json.loads(lines[0]); t["anchor"] = sys.argv[2]
print("\n".join([json.dumps(t)] + lines[1:]))
PY
expect_fail "eval with a triplet that shows a held-out episode" "p-heldout.jsonl: triplet shows held-out episode $heldout_id; held-out videos must never be used for training" \
  "$RAPL" eval -q --data "$D" --demos "$E" --prefs "$WORK/p-heldout.jsonl" --backbone "$BACKBONE" --triplets 10 --seeds 1 \
  --epochs 1 --rlhf-epochs 1 --out "$WORK/no-report"
expect_fail "eval with a triplet count of 0" "--triplets: Value 0 not in range 1 to 1000000" \
  "$RAPL" eval -q --data "$D" --demos "$E" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --triplets 10,0 --out "$WORK/no-report"
expect_fail "eval with no seeds" "--seeds: Value 0 not in range 1 to 10000" \
  "$RAPL" eval -q --data "$D" --demos "$E" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --seeds 0 --out "$WORK/no-report"
expect_fail "eval with a negative validation fraction" "validation fraction must be in \[0, 1\), not -0.2" \
  "$RAPL" eval -q --data "$D" --demos "$E" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --val -0.2 \
  --triplets 10 --seeds 1 --out "$WORK/no-report"
[ ! -e "$WORK/no-report" ] && pass "refused eval wrote no report" || fail "refused eval wrote $WORK/no-report"
expect_fail "export against 96x96 demos and calibration frames" "experts-96: the model was trained on 112x112 frames" \
  "$RAPL" export -q --model "$M" --demos "$E96" --calib-data "$E96" --out "$A"
cmp -s "$A" "$WORK/before.rapl" && pass "artifact untouched by the refused export" || fail "artifact changed"

# Re-centring on another embodiment's demos (--recentre): a no-op for the training demos; for
# the gripper's demos it changes the reward, and the exported artifact follows the trainer.
EG=$WORK/experts-gripper DG=$WORK/avoid-gripper
expect_ok "record gripper experts" "$RAPL" sim record -q --task avoid --embodiment gripper --episodes 3 --expert --length 20 \
  --seed 6 --out "$EG"
plain=$("$RAPL" reward --model "$M" --demos "$E" --video "$V" 2>&1)
same=$("$RAPL" reward --model "$M" --demos "$E" --video "$V" --recentre 2>&1)
[ "$plain" == "$same" ] && pass "--recentre on the training demos changes nothing" || fail "--recentre on the training demos: $same"
plain=$("$RAPL" reward --model "$M" --demos "$EG" --video "$V" 2>&1)
moved=$("$RAPL" reward --model "$M" --demos "$EG" --video "$V" --recentre 2>&1)
[ "$plain" != "$moved" ] && pass "--recentre on another embodiment's demos moves the reward" || fail "--recentre changed nothing"
expect_fail "re-centring a model trained without demos" "records no demo mean: it was trained without demos" \
  "$RAPL" reward --model "$WORK/paper.pt" --demos "$EG" --video "$V" --recentre
expect_ok "export re-centred" "$RAPL" export -q --model "$M" --demos "$EG" --calib-data "$D" --calib-frames 64 --recentre \
  --out "$WORK/gripper.rapl"
expect_ok "expected re-centred" "$RAPL" expected --model "$M" --demos "$EG" --data "$D" --episodes 4 --recentre \
  --out "$WORK/gripper-expected.json"
out=$("$RUNTIME" check --artifact "$WORK/gripper.rapl" --expected "$WORK/gripper-expected.json" 2>&1) \
  && pass "runtime check, re-centred" || fail "runtime check, re-centred: $out"
rho=$(grep -o 'trainer reward mean [0-9.]*' <<<"$out" | awk '{print $4}')
awk -v r="${rho:-0}" 'BEGIN { exit !(r > 0.9) }' && pass "re-centred: reward Spearman $rho > 0.9" || fail "re-centred: reward Spearman '$rho'"
expect_ok "record gripper videos" "$RAPL" sim record -q --task avoid --embodiment gripper --episodes 12 --heldout 10 --length 20 \
  --seed 7 --out "$DG"
expect_ok "eval across embodiments, re-centred" "$RAPL" eval -q --data "$D" --demos "$E" --prefs "$WORK/p.jsonl" \
  --eval-data "$DG" --eval-demos "$EG" --backbone "$BACKBONE" --triplets 10 --seeds 1 --epochs 2 --rlhf-epochs 2 \
  --recentre --out "$WORK/x-report"
grep -q "the OT methods re-centred on those demos" "$WORK/x-report/report.md" && pass "the report says it re-centred" \
  || fail "report header: $(head -n 3 "$WORK/x-report/report.md")"
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if j["recentred"] is True else 1)' \
  "$WORK/x-report/report.json" && pass "report.json: recentred" || fail "report.json has no recentred: true"

# The last-stage variant (rapl-last-stage): the model carries a trained copy of the backbone's
# last stage; export puts it into the encoder, and the runtime's int8 rewards follow the trainer's.
LS=$WORK/last-stage.pt LA=$WORK/last-stage.rapl
out=$("$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" \
  --epochs 2 --demos "$E" --last-stage --last-stage-lr 1e-3 --out "$LS" 2>&1) && pass "train the last-stage variant" \
  || fail "train the last-stage variant: $out"
[[ "$out" == *"schedule: training steps on one frame in 3; 2 of 2 epochs ran (patience 10, 0: off)"* ]] \
  && pass "the variant trains on one frame in three with patience 10 by default" || fail "schedule line: $out"
out=$("$RAPL" reward --model "$LS" --demos "$E" --video "$V" 2>&1)
[[ "$out" == *"(rapl-last-stage)"* && "$(grep -c '^[0-9]' <<<"$out")" -eq 20 ]] && pass "reward of the last-stage variant" \
  || fail "reward of the last-stage variant: $out"
expect_ok "export the last-stage variant" "$RAPL" export -q --model "$LS" --demos "$E" --calib-data "$D" --calib-frames 64 --out "$LA"
cmp -s "$A" "$LA" && fail "the last-stage artifact equals the head-only one" || pass "the last-stage artifact is its own"
expect_ok "expected of the last-stage variant" "$RAPL" expected --model "$LS" --demos "$E" --data "$D" --episodes 4 \
  --out "$WORK/ls-expected.json"
out=$("$RUNTIME" check --artifact "$LA" --expected "$WORK/ls-expected.json" 2>&1) && pass "runtime check, last stage" \
  || fail "runtime check, last stage: $out"
echo "$out"
cos=$(grep -o 'int8 vs float mean [0-9.]*' <<<"$out" | awk '{print $5}')
rho=$(grep -o 'trainer reward mean [0-9.]*' <<<"$out" | awk '{print $4}')
awk -v c="${cos:-0}" 'BEGIN { exit !(c > 0.95) }' && pass "last stage: embedding cosine $cos > 0.95" || fail "last stage: embedding cosine '$cos'"
awk -v r="${rho:-0}" 'BEGIN { exit !(r > 0.9) }' && pass "last stage: reward Spearman $rho > 0.9" || fail "last stage: reward Spearman '$rho'"
# rapl eval scores the variant beside RAPL (same triplets and seeds) and plots it. Its per-run
# lines are progress, silenced by RAPL_QUIET like the bars, so this run unsets it.
out=$(env -u RAPL_QUIET "$RAPL" eval --data "$D" --demos "$E" --prefs "$WORK/p.jsonl" --backbone "$BACKBONE" --triplets 10 --seeds 1 \
  --epochs 2 --rlhf-epochs 2 --last-stage --out "$WORK/report" 2>&1) && pass "eval with the last-stage variant" \
  || fail "eval with the last-stage variant: $out"
[[ "$out" =~ "seed 1/1, run 1/1: rapl rho "[-0-9.]+", rapl-last-stage rho "[-0-9.]+", rlhf rho " ]] \
  && pass "the progress line shows the last-stage variant's rho" || fail "progress line: $out"
[[ "$out" =~ "rlhf rho "[-0-9.]+"  (10/10 triplets, "[0-9]+"s, "[0-9.]+"/s, ETA 0s)" ]] \
  && pass "the progress line shows the triplets done, the rate and the ETA" || fail "progress line, rate and ETA: $out"
[[ "$out" =~ "eval  10 triplets in "[0-9.]+"s (" ]] && pass "eval ends its progress with the total time" \
  || fail "eval's final progress line: $out"
python3 - "$WORK/report/report.json" <<'PY' && pass "report rows: rapl and rapl-last-stage at 10 triplets, each method's schedule" || fail "report rows or schedule"
import json, sys
j = json.load(open(sys.argv[1]))
rows = {(r["method"], r["triplets"]) for r in j["rows"]}
schedule = (j["rapl_frame_stride"], j["rapl_patience"], j["rapl_last_stage_frame_stride"], j["rapl_last_stage_patience"])
sys.exit(0 if {("rapl", 10), ("rapl-last-stage", 10), ("rlhf", 10)} <= rows and schedule == (1, 0, 3, 10) else 1)
PY
# rapl report puts eval runs side by side from their report.json (docs/reward-learning.md, "rapl report").
# ($out stays the eval's output for the checks after this block.)
rep=$("$RAPL" report "$WORK/report" --out "$WORK/combined" 2>&1) && pass "report of an eval run" || fail "report: $rep"
[[ "$rep" =~ "report "+"rapl "[-0-9.]+"  rapl-last-stage "[-0-9.]+"  rlhf "[-0-9.]+ ]] \
  && pass "report prints each run's rho per method" || fail "report's summary lines: $rep"
grep -Eq '^\| report \| `[^`]+` \| `[^`]+` \| [0-9]+ \| 1 \| -?[0-9.]+ \+- [0-9.]+ \(10\) \|' "$WORK/combined/report.md" \
  && [ -s "$WORK/combined/rho-by-run.png" ] && [ -s "$WORK/combined/report.json" ] \
  && pass "report writes the summary table, the figure and report.json" || fail "report's files: $(cat "$WORK/combined/report.md")"
expect_fail "report into an existing folder" "combined: already exists; nothing was written" \
  "$RAPL" report "$WORK/report" --out "$WORK/combined"
expect_fail "report of a folder without report.json" "report.json: cannot open" "$RAPL" report "$D" --out "$WORK/no-combined"
expect_fail "report of the same run twice" "rapl report: .*/report/report.json is given twice" \
  "$RAPL" report "$WORK/report" "$WORK/report/report.json" --out "$WORK/no-combined"
[ ! -e "$WORK/no-combined" ] && pass "refused reports wrote nothing" || fail "a refused report wrote $WORK/no-combined"
# Each RAPL row carries its kept epoch's validation loss and accuracies (2 of the 10 triplets
# held back: accuracies 0, 0.5 or 1); the other rows have none.
python3 - "$WORK/report/report.json" <<'PY' && pass "report rows: RAPL's validation figures" || fail "validation figures in report.json"
import json, math, sys
j = json.load(open(sys.argv[1]))
ok = j["validation_fraction"] == 0.2
for r in j["rows"]:
    rapl = r["method"] in ("rapl", "rapl-last-stage")
    ok &= ("validation_loss" in r) == rapl and ("validation_return_accuracy" in r) == rapl
    if rapl:
        ok &= math.isfinite(r["validation_loss"]) and r["validation_loss"] > 0
        ok &= r["validation_accuracy"] in (0, 0.5, 1) and r["validation_return_accuracy"] in (0, 0.5, 1)
sys.exit(0 if ok else 1)
PY
for method in rapl rapl-last-stage; do
  grep -Eq "^$method +10 triplets  rho .*  triplet acc [0-9.]+  val loss [0-9.]+ acc [0-9.]+ return acc [0-9.]+\$" <<<"$out" \
    && pass "eval prints $method's validation figures" || fail "eval rows: $out"
done
grep -Eq '^rlhf +10 triplets .*val' <<<"$out" && fail "eval prints validation figures for rlhf" \
  || pass "eval prints no validation figures for rlhf"

# The grid readout (small-resnet-grid2, 2 x 2 average pools, 512-d): the export turns the pools
# into an averaging convolution, and the runtime's int8 rewards follow the trainer's, head-only
# and with the last stage trained.
G=$WORK/grid.pt
out=$("$RAPL" backbone convert --backbone "$BACKBONE" --topology small-resnet-grid2 --out "$G" 2>&1) \
  && [[ "$out" == *"small-resnet-grid2 (512-d features)"* ]] && pass "convert the backbone to the grid readout" \
  || fail "backbone convert: $out"
expect_fail "convert onto an existing file" "grid.pt: already exists; nothing was written" \
  "$RAPL" backbone convert --backbone "$BACKBONE" --topology small-resnet-grid2 --out "$G"
expect_fail "convert to a topology with other tensors" "small-resnet weights do not fit resnet18: .*has (no tensor|shape)" \
  "$RAPL" backbone convert --backbone "$BACKBONE" --topology resnet18 --out "$WORK/no.pt"
expect_fail "convert to an unknown topology" "unknown backbone 'vit' \(valid: small-resnet, small-resnet-grid2, small-resnet-wide, resnet18\)" \
  "$RAPL" backbone convert --backbone "$BACKBONE" --topology vit --out "$WORK/no.pt"
[ ! -e "$WORK/no.pt" ] && pass "refused conversions wrote nothing" || fail "a refused conversion wrote $WORK/no.pt"
for variant in head-only last-stage; do
  extra=(); [ "$variant" = last-stage ] && extra=(--last-stage)
  expect_ok "grid $variant: train" "$RAPL" train rapl -q --data "$D" --prefs "$WORK/p.jsonl" --backbone "$G" --epochs 2 \
    --demos "$E" "${extra[@]}" --out "$WORK/grid-$variant.pt"
  expect_ok "grid $variant: export" "$RAPL" export -q --model "$WORK/grid-$variant.pt" --demos "$E" --calib-data "$D" \
    --calib-frames 64 --out "$WORK/grid-$variant.rapl"
  out=$("$RAPL" inspect "$WORK/grid-$variant.rapl")
  [[ "$out" == *"[4x4x128 "*"-> t"*"[2x2x128 "*"k2x2 s2"* && "$out" == *"fully_connected t"*"[2x2x128 "* ]] \
    && pass "grid $variant: a 2x2 averaging convolution feeds the head" || fail "grid $variant: inspect: $out"
  expect_ok "grid $variant: expected" "$RAPL" expected --model "$WORK/grid-$variant.pt" --demos "$E" --data "$D" --episodes 4 \
    --out "$WORK/grid-$variant.json"
  out=$("$RUNTIME" check --artifact "$WORK/grid-$variant.rapl" --expected "$WORK/grid-$variant.json" 2>&1) \
    && pass "grid $variant: runtime check" || fail "grid $variant: runtime check: $out"
  cos=$(grep -o 'int8 vs float mean [0-9.]*' <<<"$out" | awk '{print $5}')
  rho=$(grep -o 'trainer reward mean [0-9.]*' <<<"$out" | awk '{print $4}')
  awk -v c="${cos:-0}" 'BEGIN { exit !(c > 0.95) }' && pass "grid $variant: embedding cosine $cos > 0.95" \
    || fail "grid $variant: embedding cosine '$cos'"
  awk -v r="${rho:-0}" 'BEGIN { exit !(r > 0.9) }' && pass "grid $variant: reward Spearman $rho > 0.9" \
    || fail "grid $variant: reward Spearman '$rho'"
done
expect_fail "a small-resnet model with a grid backbone" "was trained on backbone small-resnet .*grid.pt is small-resnet-grid2" \
  "$RAPL" export -q --model "$M" --backbone "$G" --demos "$E" --calib-data "$D" --out "$WORK/no.rapl"
[ ! -e "$WORK/no.rapl" ] && pass "refused export wrote nothing" || fail "refused export wrote $WORK/no.rapl"

if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "all export checks passed"
