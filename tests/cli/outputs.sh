#!/bin/sh
# The output rule from the command line (issue 33; sdk/core/include/nearfield/output_file.h):
# every command that writes refuses a FIFO, a folder, a device node (root only) and a link
# to a device as an output, an input given as an output and two outputs that are one file,
# before any work, with exit 1 and one line naming the output; the target is left as it was
# (type, bytes). A link to a regular file is followed (its target written, the link kept).
# The wall-map readers refuse what is not a regular file instead of blocking on it.
# Prints "outputs cli: ok" at the end. One section a run (each a ctest test of its own,
# the CLI taking 0.5 s to start): writers-a, writers-b (the commands that write, each of
# their outputs a FIFO, a folder, a device, a link to a device), inputs (inputs as outputs,
# outputs that are one file, links followed), readers (the wall-map readers).
#   outputs.sh NEARFIELD_CLI SAMPLE.nfl RAYS.tm25ray WORK_DIR SECTION
set -eu
nf=$1
sample=$2
rays_in=$3
section=$5
dir=$4/$section
rm -rf "$dir"
mkdir -p "$dir"
cd "$dir"
fail() {
    echo "FAIL: $*"
    cat err.log 2> /dev/null || true
    exit 1
}

# What a path is: the link it is (if one), then the file's type and, for a regular file, a
# hash of its bytes (never opening anything else: a FIFO would block).
state() {
    if [ -L "$1" ]; then printf 'link to %s, ' "$(readlink "$1")"; fi
    if [ -f "$1" ]; then
        printf 'file %s\n' "$(sha256sum < "$1" | cut -c1-64)"
    elif [ -e "$1" ]; then
        stat -L -c '%F %t:%T' "$1"
    else
        echo missing
    fi
}

# refuse TARGET PATTERN COMMAND...: exit 1 within 60 s, stderr matching PATTERN (an ERE),
# TARGET as it was.
refused=0
refuse() {
    target=$1
    pattern=$2
    shift 2
    before=$(state "$target")
    set +e
    timeout 60 "$nf" "$@" > out.log 2> err.log
    rc=$?
    set -e
    [ "$rc" -eq 1 ] || fail "exit $rc (expected 1): $*"
    grep -Eq -- "$pattern" err.log || fail "no /$pattern/ in the message of: $*"
    after=$(state "$target")
    [ "$before" = "$after" ] || fail "$target changed ($before -> $after): $*"
    refused=$((refused + 1))
}

# Small inputs: the sample light field, an acquisition of a few images, a wall map, a ray
# file; each copied here so that a test that failed would destroy only copies.
cp "$sample" F.nfl
cp "$rays_in" R.tm25ray
case $section in writers-a | inputs)
    "$nf" simulate --luminaire disk --preset small --rays 20000 --out acq > /dev/null
    ;;
esac
"$nf" render F.nfl --wall-distance 1.2 --method quadrature --near-field --no-difference --pixels 31 \
    --out walls > /dev/null
cp walls/wall_120cm.exr A.exr

root=0
[ "$(id -u)" -eq 0 ] && root=1
if [ "$root" = 1 ]; then mknod devnode c 1 3; fi  # /dev/null's numbers, in the work folder

# make_target KIND PATH: PATH as a FIFO, a folder, a device node or a link to one.
make_target() {
    rm -rf "$2"
    mkdir -p "$(dirname "$2")"
    case $1 in
        fifo) mkfifo "$2" ;;
        folder) mkdir "$2" ;;
        device) mknod "$2" c 1 3 ;;
        link-to-device) ln -s "$dir/devnode" "$2" ;;
    esac
}
kinds="fifo folder"
if [ "$root" = 1 ]; then
    kinds="$kinds device link-to-device"
else
    echo "outputs cli: not root: device nodes skipped"
fi

# not_regular TARGET COMMAND...: each kind of target at TARGET refused.
not_regular() {
    t=$1
    shift
    for kind in $kinds; do
        make_target "$kind" "$t"
        refuse "$t" "field 'output': .*not a regular file, and is never replaced" "$@"
        rm -rf "$t"
    done
}

# Every command that writes, each output it writes.
writers_a() {
not_regular T.nfl convert acq/manifest.json -o T.nfl
not_regular T.json convert acq/manifest.json -o ok.nfl --json T.json
not_regular T.nfl import R.tm25ray -o T.nfl
not_regular T.ies export F.nfl --ies T.ies --efficacy 683
not_regular T.ldt export F.nfl --ldt T.ldt --efficacy 683
not_regular T.tm25ray export F.nfl --tm25 T.tm25ray --rays 1000 --clamp
not_regular T.csv intensity F.nfl -o T.csv
not_regular L.exr luminance F.nfl --camera 0,0,3 --fov 10 -o L
not_regular L.png luminance F.nfl --camera 0,0,3 --fov 10 -o L
}
writers_b() {
not_regular rw/wall_120cm.exr render F.nfl --wall-distance 1.2 --method quadrature --pixels 31 --out rw
not_regular rw/wall_120cm.png render F.nfl --wall-distance 1.2 --method quadrature --pixels 31 --out rw
not_regular rw/far-field/wall_120cm.exr render F.nfl --wall-distance 1.2 --method quadrature \
    --near-field --pixels 31 --out rw
not_regular rw/wall_120cm_difference.exr render F.nfl --wall-distance 1.2 --method quadrature \
    --near-field --pixels 31 --out rw
not_regular T.json render F.nfl --wall-distance 1.2 --method quadrature --pixels 31 --out rj --json T.json
not_regular gt/wall_120cm.exr ground-truth --luminaire disk --wall-distance 1.2 --out gt
not_regular sim/manifest.json simulate --luminaire disk --preset small --out sim
not_regular T.json simulate --luminaire disk --preset small --out sim2 --json T.json
not_regular T.json compare A.exr walls/wall_120cm.exr --json T.json
not_regular T.csv profile A.exr -o T.csv
}

# Each input given as an output, and two outputs that are one file.
inputs() {
input="would replace one of the inputs"
refuse acq/manifest.json "$input" convert acq/manifest.json -o acq/manifest.json
refuse acq/img_0_0.exr "$input" convert acq/manifest.json -o acq/img_0_0.exr
refuse acq/manifest.json "$input" convert acq/manifest.json -o ok.nfl --json acq/manifest.json
refuse R.tm25ray "$input" import R.tm25ray -o R.tm25ray
refuse F.nfl "$input" export F.nfl --ies F.nfl --efficacy 683
ln F.nfl hard.ies  # another name of the same file: compared by device and inode
refuse F.nfl "$input" export F.nfl --ies hard.ies --efficacy 683
refuse F.nfl "$input" export F.nfl --tm25 ./F.nfl --rays 1000 --clamp
refuse F.nfl "$input" intensity F.nfl -o F.nfl
refuse F.nfl "$input" render F.nfl --wall-distance 1.2 --method quadrature --pixels 31 --out rj --json F.nfl
refuse walls/wall_120cm.exr "$input" render F.nfl --wall-distance 1.2 --method quadrature \
    --near-field --no-difference --pixels 31 --out walls --compare-to walls
refuse A.exr "$input" compare A.exr walls/wall_120cm.exr --json A.exr
refuse A.exr "$input" profile walls/wall_120cm.exr A.exr -o A.exr
refuse R.tm25ray "$input" simulate --luminaire tm25 --ray-file R.tm25ray --out sim3 --json R.tm25ray
one="are one file"
refuse X.ies "--ldt and --ies are one file" export F.nfl --ies X.ies --ldt X.ies --efficacy 683
test ! -e X.ies || fail "X.ies written"
refuse same.nfl "$one" convert acq/manifest.json -o same.nfl --json ./same.nfl
test ! -e same.nfl || fail "same.nfl written"
refuse w2/wall_120cm.exr "the wall at 1.2 m and the wall at 1.201 m are one file" \
    render F.nfl --wall-distance 1.2,1.201 --method quadrature --pixels 31 --out w2
test ! -e w2/wall_120cm.exr || fail "w2/wall_120cm.exr written"
refuse g2/wall_120cm.exr "the wall at 1.2 m and the wall at 1.201 m are one file" \
    ground-truth --luminaire disk --wall-distance 1.2,1.201 --out g2

# A link to a regular file is followed: its target gets the table, the link stays a link;
# a dangling link makes its target.
echo old > real.csv
ln -s real.csv link.csv
"$nf" intensity F.nfl -o link.csv > /dev/null
[ -L link.csv ] || fail "link.csv replaced by a file"
grep -q gamma_deg real.csv || fail "real.csv not written through the link"
ln -s made.ies dangling.ies
"$nf" export F.nfl --ies dangling.ies --efficacy 683 > /dev/null
[ -L dangling.ies ] && grep -q IESNA made.ies || fail "made.ies not written through the link"
}

# The wall-map readers: a FIFO, a folder, /dev/zero refused, none read (60 s would be a hang).
readers() {
mkfifo fifo.exr
mkdir folder.exr
for bad in fifo.exr folder.exr /dev/zero; do
    refuse "$bad" "the wall map is not a regular file" compare "$bad" A.exr
    refuse "$bad" "the wall map is not a regular file" compare A.exr "$bad"
    refuse "$bad" "the wall map is not a regular file" profile "$bad" -o p.csv
done
mkdir -p cmpfifo && mkfifo cmpfifo/wall_120cm.exr
refuse cmpfifo/wall_120cm.exr "the wall map is not a regular file" render F.nfl --wall-distance 1.2 \
    --method quadrature --near-field --no-difference --pixels 31 --out walls2 --compare-to cmpfifo
}

case $section in
    writers-a) writers_a ;;
    writers-b) writers_b ;;
    inputs) inputs ;;
    readers) readers ;;
    *) fail "unknown section $section" ;;
esac
[ "$refused" -gt 0 ] || fail "nothing refused"
echo "outputs cli: $section ok ($refused refusals)"
