#!/bin/sh
# `nearfield render --scene`: the light field named by the glTF luminaire node is used when
# FILE.nfl is left out, and bad scenes fail with one clear line (exit 1), never a crash.
# Usage: render_scene.sh NEARFIELD SOURCE_DIR SAMPLE.nfl WORK_DIR
set -u
nf=$1 src=$2 sample=$3 work=$4
rm -rf "$work" && mkdir -p "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
cp "$src/tests/data/scenes/mirror_wall.gltf" "$sample" "$work/" || exit 1
mv "$work/$(basename "$sample")" "$work/lamp.nfl"

# 1. The scene's own luminaire: FILE.nfl left out.
out=$("$nf" render --scene "$work/mirror_wall.gltf" --photons 2e5 --out "$work/out" 2>&1) || fail "render: $out"
echo "$out" | grep -q "light field $work/lamp.nfl (named by the scene's luminaire node)" || fail "luminaire file: $out"
echo "$out" | grep -q "plan: .*specular paths" || fail "plan: $out"
# Specular paths bring a caustic map from as many photons again (--caustic-photons).
echo "$out" | grep -q "plan: .*specular paths (caustic map from 200000 photons)" || fail "caustic plan: $out"
echo "$out" | grep -q "400000 photons in" || fail "photon count: $out"
echo "$out" | grep -q "caustic map: [0-9]* of 200000 photons reached a diffuse surface through mirrors only" || fail "caustic map: $out"
# --caustic-photons 0: the caustic stays in the global map.
out=$("$nf" render --scene "$work/mirror_wall.gltf" --photons 2e5 --caustic-photons 0 --out "$work/out" 2>&1) || fail "render: $out"
echo "$out" | grep -q "200000 photons in" || fail "photon count without caustic map: $out"
echo "$out" | grep -q "caustic map" && fail "no caustic map expected: $out"

# 2. Bad scenes and files: exit 1 and one line on stderr naming the file and the problem.
expect_error() {  # expect_error PATTERN ARGS...
    pattern=$1; shift
    msg=$("$nf" "$@" 2>&1 >/dev/null); rc=$?  # the error line is on stderr
    [ $rc -eq 1 ] || fail "exit $rc (expected 1) for: $* -> $msg"
    echo "$msg" | grep -q "$pattern" || fail "message for: $* -> $msg (expected /$pattern/)"
    [ "$(echo "$msg" | wc -l)" -eq 1 ] || fail "more than one line for: $* -> $msg"
}
expect_error "missing.gltf" render --scene "$work/missing.gltf" --out "$work/o"
# A scene without a luminaire node (the Cornell room) and no --luminaire-at.
expect_error "places no luminaire" render "$work/lamp.nfl" --scene "$src/../shared/data/gltf/CornellBox_bevy/glTF-Binary/CornellBox.glb" --out "$work/o"
# The node names a file that does not exist.
rm "$work/lamp.nfl"
expect_error "lamp.nfl" render --scene "$work/mirror_wall.gltf" --out "$work/o"
# A light field that fails validation.
expect_error "bitflip_last_coefficient.nfl.*checksum" render "$src/tests/data/corrupt/bitflip_last_coefficient.nfl" --scene "$work/mirror_wall.gltf" --out "$work/o"
# (Degenerate triangles and NaN vertices are asserted on the loader in test_scene.cpp.)
echo "ok"
