#!/usr/bin/env bash
# ctest hil_qemu_scenarios: hil/qemu/run (the scenario suite on vcan0 in qemu), then
# rapl-hil-qemu-check on what came out. Fails if the VM gave no results, if any capture is not
# valid CANopen or differs from rapl-arm's own log, or if a scenario failed for another reason
# than emulation timing (see docs/hil.md).
#   run_qemu_scenarios.sh <hil/qemu/run> <build dir> <rapl-hil-qemu-check> <results dir>
set -uo pipefail
run=$1 build=$2 check=$3 out=$4
t0=$(date +%s)
"$run" --build-dir "$build" --out "$out" --timeout 200
rc=$?
echo "hil_qemu_scenarios: hil/qemu/run exit $rc after $(( $(date +%s) - t0 )) s"
# 1: some scenario failed (the check below decides whether for timing); 0: all passed.
if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then exit 1; fi
"$check" "$out" --min-scenarios 9
