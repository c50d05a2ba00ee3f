# Shell functions the benchmark scripts share; sourced, not run.

# into_place DEST COMMAND...: runs COMMAND with `--out DEST.partial` appended, then moves that
# folder to DEST. A run that fails, is stopped, or writes no folder leaves the last complete DEST
# as it was, and into_place returns COMMAND's status, or 1 when it wrote no folder (whether or
# not the caller has `set -e`).
into_place() {
  local dest=$1
  shift
  rm -rf "${dest:?}.partial" || return
  "$@" --out "$dest.partial" || return
  if [ ! -d "$dest.partial" ]; then
    echo "into_place: the command exited 0 but wrote no $dest.partial; $dest is as it was" >&2
    return 1
  fi
  rm -rf "$dest" && mv "$dest.partial" "$dest"
}

# write_file DEST COMMAND...: runs COMMAND with its standard output to DEST.tmp, then moves that
# file to DEST. A command that fails leaves DEST as it was (the partial output is removed), and
# write_file returns its status (whether or not the caller has `set -e`).
write_file() {
  local dest=$1
  shift
  local status=0
  "$@" > "$dest.tmp" || status=$?
  if [ "$status" -ne 0 ]; then
    rm -f "$dest.tmp"
    return "$status"
  fi
  mv "$dest.tmp" "$dest"
}
