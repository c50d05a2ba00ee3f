# Shell functions the benchmark scripts share; sourced, not run.

# into_place DEST COMMAND...: runs COMMAND with `--out DEST.partial` appended, then moves that
# folder to DEST. A run that fails or is stopped leaves the last complete DEST as it was, and
# into_place returns COMMAND's status (whether or not the caller has `set -e`).
into_place() {
  local dest=$1
  shift
  rm -rf "${dest:?}.partial" || return
  "$@" --out "$dest.partial" || return
  rm -rf "$dest" && mv "$dest.partial" "$dest"
}
