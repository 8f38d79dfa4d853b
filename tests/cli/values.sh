#!/bin/sh
# Values that became bad data (issue 33), refused by name with exit 1 and nothing written:
# a control character in a string written into a file's header, a non-finite or zero
# efficacy, a full well of 0, a ray count that wraps, a camera Embree cannot take (it
# aborted), requests larger than one array may be (bare std::bad_alloc before). Prints
# "values cli: ok" at the end.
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
refuse "field 'efficacy'.*found none given \[--efficacy\]$" x.ies export "$sample" --ies x.ies
refuse "field 'efficacy'.*found 0 \[--efficacy\]$" x.ies export "$sample" --ies x.ies --efficacy 0
refuse "field 'full_well'.*finite full well > 0 electrons, found 0 \[--full-well\]$" sim/manifest.json \
    simulate --luminaire disk --camera-noise --full-well 0 --out sim
refuse "field 'rays'.*1…10\^12.*found 18446744073709551615" sim/manifest.json \
    simulate --luminaire disk --rays 18446744073709551615 --out sim
refuse "field 'rays'.*found 0" sim/manifest.json simulate --luminaire disk --rays 0 --out sim
# Cameras: looking straight down along up, NaN, at its own target; refused by camera.h's rule
# before any photon is traced, as luminance refuses them.
scene=$(cd "$(dirname "$0")/../data/scenes" && pwd)/mirror_wall.gltf
refuse "field 'camera.up'.*not parallel to the view direction, found 0, 1, 0 along the view 0, -1, 0" \
    v/view.exr render "$sample" --scene "$scene" --camera 0,3,0 --look-at 0,0,0 --out v
refuse "field 'camera.position'.*finite coordinates within ±1e6 m, found nan, 0, 2" v/view.exr \
    render "$sample" --scene "$scene" --camera nan,0,2 --out v
refuse "field 'camera.look_at'.*found 0, 0, 2 \(the position is 0, 0, 2\)" v/view.exr \
    render "$sample" --scene "$scene" --camera 0,0,2 --look-at 0,0,2 --out v
refuse "field 'camera.up'.*found 0, 1, 0 along the view 0, 1, 0" l.exr \
    luminance "$sample" --camera 0,-3,0 --look-at 0,0,0 -o l
# The library's errors name its settings' fields; the CLI adds the options they stand for
# (the [--full-well], [--pixels], [--c-step, --gamma-step] asserted below).
# luminance --compare-to: a reference that is not a luminance image is refused before the
# image is rendered (nothing written).
mkfifo ref.fifo
refuse "file 'ref.fifo'.*not a regular file" l.exr luminance "$sample" --camera 0,0,3 -o l --compare-to ref.fifo
printf 'not an image' > ref.exr
refuse "file 'ref.exr'.*cannot open luminance image" l.exr luminance "$sample" --camera 0,0,3 -o l --compare-to ref.exr
# Sizes a request would need, refused by name with the bytes and the limit.
limit="a request of at most [0-9]+ bytes \(the limit of one array: 16 GiB or the physical memory\)"
refuse "field 'camera.width x camera.height'.*$limit, found 40000000000 pixels \(920000000000 bytes\) \[--pixels\]$" \
    l.exr luminance "$sample" --camera 0,0,3 --pixels 200000 -o l
refuse "field 'c_step_deg x gamma_step_deg'.*$limit, found 3240000[0-9]* directions.*\[--c-step, --gamma-step\]$" i.csv \
    intensity "$sample" --c-step 1e-6 --gamma-step 1e-6 -o i.csv
refuse "field 'IES grid'.*$limit, found 3240000[0-9]* directions.*\[--c-step, --gamma-step\]$" x.ies \
    export "$sample" --ies x.ies --efficacy 683 --c-step 1e-6 --gamma-step 1e-6
refuse "field 'rays'.*$limit, found 10000000000 rays of 7 floats \(280000000000 bytes\)" x.tm25ray \
    export "$sample" --tm25 x.tm25ray --clamp --rays 1e10
# Ctrl-C (SIGINT): the running call is cancelled, exit 130, and the output folder it made
# for a run that wrote nothing yet is gone (was left behind, empty).
set +e
"$nf" simulate --luminaire disk --rays 1e12 --out new/deeper/sim > out.log 2> err.log &
pid=$!
sleep 2
kill -INT "$pid"
wait "$pid"
rc=$?
set -e
[ "$rc" -eq 130 ] || { echo "FAIL: exit $rc after SIGINT: $(cat err.log)"; exit 1; }
grep -q "nearfield simulate: stopped by a signal (in simulate); no partial file is left" err.log ||
    { echo "FAIL: no stop message in: $(cat err.log)"; exit 1; }
[ ! -e new ] || { echo "FAIL: an empty output folder was left: $(find new)"; exit 1; }
echo "values cli: ok ($n refusals, and a stopped run)"
