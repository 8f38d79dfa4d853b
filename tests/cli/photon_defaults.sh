#!/bin/sh
# Issue 32: `render --method photons` with its defaults (10^8 photons, k chosen per pixel,
# the plan render decides, the ±30° wall) on the small-preset Lambertian disk as `convert`
# writes it by default (the exact dual: signed photons, Σ|c|/Σc = 3.5) is within 0.6% RMS of
# the peak of the closed form within 14° at 1.2 and 3 m. Measured 0.339% and 0.406% (the
# plan is the far-field point source at both); the single k of the rule before (65,536) gave
# 1.205% and 1.200%, its noise. 0.6%, not the 1%: another seed gives 0.288% and
# 0.346%, and 0.6% leaves 1.5x for another platform's photons while failing the old rule.
# Usage: photon_defaults.sh NEARFIELD WORK_DIR
set -u
nf=$1 work=$2
rm -rf "$work" && mkdir -p "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

out=$("$nf" simulate --luminaire disk --rig planar --preset small --seed 1 --out "$work/acq" 2>&1) ||
    fail "simulate: $out"
out=$("$nf" convert "$work/acq/manifest.json" -o "$work/disk.nfl" 2>&1) || fail "convert: $out"
# The disk's ground truth is its closed form (Luminaire::wall_irradiance), on render's wall.
out=$("$nf" ground-truth --luminaire disk --wall-distance 1.2,3 --out "$work/closed-form" 2>&1) ||
    fail "ground-truth: $out"
out=$("$nf" render "$work/disk.nfl" --method photons --wall-distance 1.2,3 --out "$work/walls" 2>&1) ||
    fail "render: $out"
echo "$out" | grep "k = "
for d in 120 300; do
    line=$("$nf" compare "$work/walls/wall_${d}cm.exr" "$work/closed-form/wall_${d}cm.exr" --within-deg 14 2>&1 | head -1) ||
        fail "compare: $line"
    rms=$(echo "$line" | sed -n 's/.*within 14\.0 deg: RMS \([0-9.]*\)% of peak.*/\1/p')
    [ -n "$rms" ] || fail "no RMS within 14 deg in: $line"
    echo "wall ${d} cm: RMS within 14 deg ${rms}% of the closed form's peak"
    awk -v r="$rms" 'BEGIN { exit !(r <= 0.6) }' || fail "wall ${d} cm: ${rms}% > 0.6%"
done
echo "photon defaults cli: ok"
