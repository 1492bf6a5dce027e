#!/usr/bin/env bash
# cli_robustness_test.sh AFFORD REPO_DIR [SHARED_ROBUSTNESS_DIR]
# Every malformed input of fuzz/regressions (and, when present, of
# ../shared/data/robustness) through the command line, each in a subprocess
# with a memory bound (ulimit -v) and a generous hang guard (timeout): exit 0,
# or a non-zero exit with exactly one line on stderr; never a signal, a timeout
# or an out-of-memory message. Read-only memory commands must leave the
# database byte-identical. docs/ROBUSTNESS.md.
set -u
AFFORD=$1; REPO=$2; SHARED=${3:-}
MEM_KB=${AFFORD_TEST_MEM_KB:-2097152}   # 2 GiB of address space
HANG_S=30
fails=0; runs=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

run() {  # run NAME CMD... -> checks the contract; stdout/stderr kept in $tmp
  local name=$1; shift
  runs=$((runs + 1))
  ( ulimit -v "$MEM_KB"; exec timeout -s KILL "$HANG_S" "$@" ) >"$tmp/out" 2>"$tmp/err" </dev/null
  local rc=$? lines
  lines=$(grep -c '' "$tmp/err")
  if [ $rc -ge 124 ]; then
    echo "FAIL $name: exit $rc (signal, timeout or kill): $(head -c 300 "$tmp/err")"; fails=$((fails + 1))
  elif [ $rc -ne 0 ] && [ "$lines" -ne 1 ]; then
    echo "FAIL $name: exit $rc with $lines lines on stderr:"; head -5 "$tmp/err"; fails=$((fails + 1))
  elif grep -q "bad_alloc\|out of memory" "$tmp/err"; then
    echo "FAIL $name: ran out of memory: $(cat "$tmp/err")"; fails=$((fails + 1))
  else
    echo "ok   $name: exit $rc ${rc:+$(head -1 "$tmp/err" | cut -c1-160)}"
  fi
}

clouds=("$REPO"/fuzz/regressions/pcd/* "$REPO"/fuzz/regressions/ply/*)
if [ -n "$SHARED" ] && [ -d "$SHARED" ]; then
  clouds+=("$SHARED"/*.pcd "$SHARED"/*.ply)
else
  echo "skip ../shared/data/robustness: not present (the repository copies still run)"
fi
for f in "${clouds[@]}"; do
  [ -f "$f" ] && run "detect $(basename "$f")" "$AFFORD" detect --threads 1 "$f"
done

# Memory databases: each read-only command on a private copy; bytes unchanged.
for f in "$REPO"/fuzz/regressions/memory/*.sqlite; do
  b=$(basename "$f"); mkdir -p "$tmp/db"; cp "$f" "$tmp/db/$b"; db="$tmp/db/$b"
  before=$(cksum < "$db")
  run "memory list $b" "$AFFORD" memory list --db "$db"
  run "memory show $b" "$AFFORD" memory show --db "$db" --scene 1
  run "memory export $b" "$AFFORD" memory export --db "$db"
  run "memory rebuild $b" "$AFFORD" memory rebuild --db "$db" --threads 1
  if [ "$(cksum < "$db")" != "$before" ]; then
    echo "FAIL memory $b: a read-only command changed the file"; fails=$((fails + 1))
  fi
done
# The corrupt database must be refused by export, not exported.
cp "$REPO/fuzz/regressions/memory/corrupt_scene_json.sqlite" "$tmp/c.sqlite"
if "$AFFORD" memory export --db "$tmp/c.sqlite" >/dev/null 2>&1; then
  echo "FAIL memory export corrupt_scene_json.sqlite: exit 0 on invalid UTF-8"; fails=$((fails + 1))
fi
echo "$runs runs, $fails failures"
[ $fails -eq 0 ]
