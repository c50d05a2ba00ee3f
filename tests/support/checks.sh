# Shared by the command-line test scripts (source it): counted checks that print "ok: NAME" or
# "FAIL: NAME ..."; the script ends with `[ "$failures" -eq 0 ]`.
failures=0
pass() { echo "ok: $1"; }
fail() { echo "FAIL: $1"; failures=$((failures + 1)); }
# expect_ok NAME CMD...: CMD exits 0 (its output is shown when it does not).
expect_ok() {
  local name=$1; shift
  local out
  if out=$("$@" 2>&1); then pass "$name"; else fail "$name: $out"; fi
}
# expect_fail NAME REGEX CMD...: CMD exits non-zero and its stderr matches REGEX.
expect_fail() {
  local name=$1 regex=$2; shift 2
  local err
  if err=$("$@" 2>&1 >/dev/null); then fail "$name (exited 0)"; return; fi
  if [[ "$err" =~ $regex ]]; then pass "$name"; else fail "$name: stderr was: $err"; fi
}
