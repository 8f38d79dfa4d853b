#!/bin/sh
# Values that became bad data (issue 33), refused by name with exit 1 and nothing written:
# a control character in a string written into a file's header, a non-finite or zero
# efficacy, a full well of 0, a ray count that wraps. Prints "values cli: ok" at the end.
#   values.sh NEARFIELD_CLI SAMPLE.nfl WORK_DIR
set -eu
nf=$1
sample=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
cd "$dir"
n=0
# refuse PATTERN OUTPUT COMMAND...: exit 1, stderr matching PATTERN, OUTPUT not written.
refuse() {
    pattern=$1
    out=$2
    shift 2
    set +e
    "$nf" "$@" > out.log 2> err.log
    rc=$?
    set -e
    [ "$rc" -eq 1 ] || { echo "FAIL: exit $rc: $*"; exit 1; }
    grep -Eq -- "$pattern" err.log || { echo "FAIL: no /$pattern/ in: $(cat err.log)"; exit 1; }
    [ ! -e "$out" ] || { echo "FAIL: $out written: $*"; exit 1; }
    n=$((n + 1))
}
nl=$(printf 'lamp\nTILT=INCLUDE')
ctl="expected text without control characters .*, found character code"
refuse "field 'luminaire'.*$ctl 10 at position 4" x.ies export "$sample" --ies x.ies --efficacy 683 --name "$nl"
refuse "field 'luminaire'.*$ctl 10" x.ldt export "$sample" --ldt x.ldt --efficacy 683 --name "$nl"
refuse "field 'name'.*$ctl 9" x.tm25ray export "$sample" --tm25 x.tm25ray --rays 100 --clamp --name "$(printf 'a\tb')"
refuse "field 'path'.*$ctl 10" "$nl.ldt" export "$sample" --ldt "$nl.ldt" --efficacy 683
refuse "field 'efficacy'.*finite lm/W > 0.*found inf" x.ies export "$sample" --ies x.ies --efficacy inf
refuse "field 'efficacy'.*found nan" x.ldt export "$sample" --ldt x.ldt --efficacy nan
refuse "field 'efficacy'.*found 0 \(none given\)" x.ies export "$sample" --ies x.ies
refuse "field 'full_well'.*finite full well > 0 electrons, found 0" sim/manifest.json \
    simulate --luminaire disk --camera-noise --full-well 0 --out sim
refuse "field 'rays'.*1…10\^12.*found 18446744073709551615" sim/manifest.json \
    simulate --luminaire disk --rays 18446744073709551615 --out sim
refuse "field 'rays'.*found 0" sim/manifest.json simulate --luminaire disk --rays 0 --out sim
echo "values cli: ok ($n refusals)"
