#!/bin/sh
# Decode every wire vector (docs/wire-vectors/<name>/) and every version-1 capture
# (tests/data/v1/<x>/) with the outsider decoder and compare with the expected outputs.
# Last line: "N passed, M failed"; exit status 1 on any failure.
#
#   STRICT=1: compare with --strict (keys the spec does not define, and spec keys the
#   expected output lacks, count as failures too).
#
# The decoder runs in the vector's folder on `capture.bin` (O4 `source`: SOURCE as given;
# the vectors were made so) with --write-anyway (O0: the refused-description vector holds the
# events.csv and link.json that freedrop decode does not write); exit status 0, 1 (truncated)
# or 2 (O0) is accepted, a Python traceback is a failure.
#
#   tests/outsider/run_vectors.sh [REPO_ROOT]     (default: the repository holding this script;
#                                                  VECTORS=... / V1=... override the two roots)
here=$(cd "$(dirname "$0")" && pwd)
root=${1:-$(cd "$here/../.." && pwd)}
vectors=${VECTORS:-$root/docs/wire-vectors}
v1=${V1:-$root/tests/data/v1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
run() { # run NAME DIR EXTRA_COMPARE_ARGS
    name=$1; dir=$2; shift 2
    out="$tmp/$name"
    cflags=""; [ -n "$STRICT" ] && cflags="--strict"
    (cd "$dir" && python3 "$here/decode.py" capture.bin --out "$out" --write-anyway) >"$tmp/$name.log" 2>&1
    rc=$?
    if [ "$rc" -gt 2 ] || grep -q Traceback "$tmp/$name.log"; then
        echo "FAIL $name (decoder error, status $rc)"; sed 's/^/    /' "$tmp/$name.log" | tail -20
        fail=$((fail + 1)); return
    fi
    if python3 "$here/compare.py" "$dir" "$out" --quiet-notes --max 20 $cflags "$@" >"$tmp/$name.cmp" 2>&1; then
        echo "ok   $name (status $rc)"; pass=$((pass + 1))
    else
        echo "FAIL $name (status $rc)"; sed 's/^/    /' "$tmp/$name.cmp"
        fail=$((fail + 1))
    fi
}
for d in "$vectors"/*/; do
    [ -f "$d/capture.bin" ] || continue
    run "$(basename "$d")" "${d%/}"
done
for d in "$v1"/*/; do
    [ -f "$d/capture.bin" ] || continue
    # the version-1 baselines' link.json holds only the version-1 fields (A9)
    run "v1-$(basename "$d")" "${d%/}" --allow-extra-keys
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
