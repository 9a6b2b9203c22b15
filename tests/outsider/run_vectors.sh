#!/bin/sh
# Decode every wire vector (docs/wire-vectors/<name>/) and every version-1 capture
# (tests/data/v1/<x>/) with the outsider decoder and compare with the expected outputs.
# Last line: "N passed, M failed"; exit status 1 on any failure.
#
#   QUIRKS=1: decode with --reference-quirks (the vectors' behaviour where it contradicts the
#   spec; README.md lists them).
#   STRICT=1: compare with --strict (keys the spec does not define count as failures too).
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
    dflags=""; [ -n "$QUIRKS" ] && dflags="--reference-quirks"
    cflags=""; [ -n "$STRICT" ] && cflags="--strict"
    if ! python3 "$here/decode.py" "$dir/capture.bin" --out "$out" $dflags >"$tmp/$name.log" 2>&1; then
        echo "FAIL $name (decoder error)"; sed 's/^/    /' "$tmp/$name.log" | tail -20
        fail=$((fail + 1)); return
    fi
    if python3 "$here/compare.py" "$dir" "$out" --quiet-notes --max 20 $cflags "$@" >"$tmp/$name.cmp" 2>&1; then
        echo "ok   $name"; pass=$((pass + 1))
    else
        echo "FAIL $name"; sed 's/^/    /' "$tmp/$name.cmp"
        fail=$((fail + 1))
    fi
}
for d in "$vectors"/*/; do
    [ -f "$d/capture.bin" ] || continue
    run "$(basename "$d")" "${d%/}"
done
for d in "$v1"/*/; do
    [ -f "$d/capture.bin" ] || continue
    # the version-1 baselines' link.json holds only the version-1 fields (tests/data/v1/README.md)
    run "v1-$(basename "$d")" "${d%/}" --allow-extra-keys
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
