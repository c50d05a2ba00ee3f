#!/usr/bin/env bash
# scripts/lib.sh's into_place and write_file (how the benchmark scripts write each run's folder and
# their tables): a run that succeeds replaces the folder or file; one that fails leaves the last
# complete one as it was.
#   scripts_lib_test.sh <scripts/lib.sh>
set -uo pipefail
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
source "$(dirname "$0")/../../support/checks.sh"
source "$1"

# writer MARK --out DIR: writes DIR/report.md holding MARK, refusing an existing DIR as rapl
# eval does; `writer fail --out DIR` writes part of a folder, then exits 3; `writer none --out
# DIR` exits 0 and writes nothing.
writer() {
  [ ! -e "$3" ] || return 2
  [ "$1" = none ] && return 0
  mkdir -p "$(dirname "$3")" && mkdir "$3"
  echo "$1" > "$3/report.md"
  [ "$1" != fail ] || return 3
}
D=$WORK/runs/avoid-sweep
expect_ok "first run" into_place "$D" writer one
[ "$(cat "$D/report.md")" = one ] && pass "first run in place" || fail "first run in place"
expect_ok "second run" into_place "$D" writer two
[ "$(cat "$D/report.md")" = two ] && pass "second run replaces the first" || fail "second run replaces the first"
[ ! -e "$D.partial" ] && pass "no partial folder after success" || fail "partial folder left after success"
into_place "$D" writer fail
[ $? -eq 3 ] && pass "a failing run returns the command's status" || fail "a failing run's status"
[ "$(cat "$D/report.md")" = two ] && pass "a failing run keeps the last complete folder" \
  || fail "a failing run keeps the last complete folder"
expect_ok "a run after a failure" into_place "$D" writer three
[ "$(cat "$D/report.md")" = three ] && pass "a run after a failure replaces the partial one" \
  || fail "a run after a failure replaces the partial one"
into_place "$D" writer none 2>/dev/null && fail "a run that writes no folder returns 0" || pass "a run that writes no folder returns non-zero"
[ "$(cat "$D/report.md")" = three ] && pass "a run that writes no folder keeps the last one" \
  || fail "a run that writes no folder keeps the last one"
# (Not inside a && / || list, where bash ignores set -e.)
reached=$(set -e; into_place "$D" writer fail 2>/dev/null; echo reached)
[ -z "$reached" ] && pass "set -e: a failing run stops the script" || fail "set -e: a failing run did not stop the script"

# write_file: a command that succeeds replaces the file; one that fails leaves it as it was.
F=$WORK/runs/table.md
expect_ok "write_file" write_file "$F" echo first
[ "$(cat "$F")" = first ] && pass "write_file writes the file" || fail "write_file writes the file"
expect_ok "write_file again" write_file "$F" echo second
[ "$(cat "$F")" = second ] && pass "write_file replaces the file" || fail "write_file replaces the file"
half() { echo partial; return 4; }
write_file "$F" half
[ $? -eq 4 ] && pass "a failing write_file returns the command's status" || fail "a failing write_file's status"
[ "$(cat "$F")" = second ] && pass "a failing write_file keeps the last file" || fail "a failing write_file keeps the last file"
[ ! -e "$F.tmp" ] && pass "no temporary file after a failure" || fail "temporary file left after a failure"
reached=$(set -e; write_file "$F" half; echo reached)
[ -z "$reached" ] && pass "set -e: a failing write_file stops the script" || fail "set -e: a failing write_file did not stop the script"

[ "$failures" -eq 0 ] && echo "all scripts lib checks passed"
