#!/bin/sh
# convert --nonnegative from the command line: a small disk acquisition, the solver's
# report, a file that passes check, info --json's sign fields, and the TM-25 export that a
# signed file is refused but a non-negative one passes; --storage half and a bad --storage. Prints "ok" at the end.
#   nonnegative.sh NEARFIELD_CLI WORK_DIR
set -e
nf=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
"$nf" simulate --luminaire disk --rays 2000000 --out "$dir/acq" > /dev/null
"$nf" convert "$dir/acq/manifest.json" -o "$dir/exact.nfl" > /dev/null
"$nf" convert "$dir/acq/manifest.json" -o "$dir/nn.nfl" --nonnegative --iterations 5 --refine s 2> /dev/null | tee "$dir/convert.log"
grep -q "non-negative projection (Richardson-Lucy): 5 iterations" "$dir/convert.log"
grep -q "refined on the axes u, v (half the spacing)" "$dir/convert.log"
grep -q "negative coefficients 0.0%, min coefficient 0," "$dir/convert.log"
"$nf" check "$dir/nn.nfl"
"$nf" info "$dir/nn.nfl" --json | grep -q '"nonnegative": true'
"$nf" info "$dir/exact.nfl" --json | grep -q '"nonnegative": false'
"$nf" info "$dir/exact.nfl" --json | grep -Eq '"min_coefficient": -[0-9]'
"$nf" info "$dir/nn.nfl" --json | grep -q '"abs_flux_ratio": 1.0'
# Bad knobs are named; nothing is written.
if "$nf" convert "$dir/acq/manifest.json" -o "$dir/bad.nfl" --nonnegative --refine sideways 2> "$dir/bad.log"; then exit 1; fi
grep -q "refine" "$dir/bad.log"
test ! -e "$dir/bad.nfl"
# --storage: half files are written and checked, a bad value is named and writes nothing;
# --json records the conversion.
"$nf" convert "$dir/acq/manifest.json" -o "$dir/half.nfl" --storage half --json "$dir/half.json" > /dev/null
"$nf" check "$dir/half.nfl"
"$nf" info "$dir/half.nfl" --json | grep -q '"sample_type": "half"'
grep -q '"storage": "half"' "$dir/half.json"
if "$nf" convert "$dir/acq/manifest.json" -o "$dir/bad2.nfl" --storage float16 2> "$dir/bad2.log"; then exit 1; fi
grep -q "storage" "$dir/bad2.log"
test ! -e "$dir/bad2.nfl"
# The signed file is refused as a ray file; the non-negative one carries its flux.
if "$nf" export "$dir/exact.nfl" --tm25 "$dir/exact.tm25ray" --rays 1000 2> /dev/null; then exit 1; fi
"$nf" export "$dir/nn.nfl" --tm25 "$dir/nn.tm25ray" --rays 100000 | tee "$dir/export.log"
grep -Eq "drawn as L, .* \((\+|-)0\.[0-4][0-9]%\)" "$dir/export.log"
echo "nonnegative cli: ok"
