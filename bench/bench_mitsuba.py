"""The nearfield emitter in Mitsuba 3 against Mitsuba's own disk area light (issue 14's
benchmark): a diffuse wall at 1.2 m under the Lambertian disk (r = 5 cm, L = 1), rendered by
Mitsuba's `direct` integrator with one emitter sample a pixel, over a 1 cm patch 10 cm off the
axis where the irradiance is constant to 1e-4. Per sample: the variance of the pixel values,
the time, and their product (the cost of a given noise), each as a ratio to the area disk's
of the same run.

    PYTHONPATH=build/python:python .venv/bin/python bench/bench_mitsuba.py [--rays N] [--pixels P]

The light fields come from the small planar rig (N rays, default 2e7) converted twice: the
exact dual (signed) and the non-negative projection.
"""
import argparse
import os
import tempfile
import time

import numpy as np

import mitsuba as mi

mi.set_variant("scalar_rgb")

import nearfield as nf  # noqa: E402
import nearfield.mitsuba  # noqa: E402,F401  (registers the emitter "nearfield")

T = mi.ScalarTransform4f


def scene(lamp, pixels, spp, seed):
    """The 1 cm patch of the wall at (0.1, 0, 1.2) m seen by an orthographic camera."""
    return nearfield.mitsuba.wall_patch_scene(lamp, (0.1, 0.0), 0.005, pixels, spp, seed)


def measure(lamp, pixels):
    """(per-sample variance, mean, seconds per sample) at one sample a pixel."""
    s = scene(lamp, pixels, 1, seed=3)
    mi.render(s)  # warm-up: the plugin's first call builds its tables
    t0 = time.perf_counter()
    img = np.array(mi.render(s))[..., 0]
    seconds = time.perf_counter() - t0
    return img.var(), img.mean(), seconds / img.size


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rays", type=int, default=20_000_000, help="the rig's rays (default 2e7)")
    ap.add_argument("--pixels", type=int, default=96, help="pixels across the patch (default 96)")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="bench_mitsuba-")
    sim = nf.simulate("disk", os.path.join(work, "acq"), rays=args.rays)
    nonneg, signed = os.path.join(work, "disk+.nfl"), os.path.join(work, "disk.nfl")
    nf.convert(sim.manifest, nonneg, nonnegative=True)
    nf.convert(sim.manifest, signed)
    lamps = [("Mitsuba area disk (reference)",
              {"type": "disk", "to_world": T().scale(0.05), "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 1.0}}}),
             ("nearfield, non-negative file", {"type": "nearfield", "filename": nonneg}),
             ("nearfield, signed exact dual", {"type": "nearfield", "filename": signed})]
    rows = [(name, *measure(lamp, args.pixels)) for name, lamp in lamps]
    ref_var, _, ref_t = rows[0][1], rows[0][2], rows[0][3]
    print(f"# Mitsuba {mi.__version__} scalar_rgb, direct integrator, 1 emitter sample, {args.pixels}^2 pixels "
          f"of a 1 cm wall patch at 1.2 m (disk r = 5 cm, L = 1; files from {args.rays:.0e} rays)")
    print(f"{'emitter':32s} {'mean W/(m2 sr)':>15s} {'var/sample':>12s} {'us/sample':>10s} {'var ratio':>10s} "
          f"{'time ratio':>10s} {'var x time':>11s}")
    for name, var, mean, t in rows:
        vr = var / ref_var if ref_var > 0 else float("inf")
        tr = t / ref_t
        print(f"{name:32s} {mean:15.6g} {var:12.4g} {1e6 * t:10.2f} {vr:10.3g} {tr:10.3g} {vr * tr:11.3g}")


if __name__ == "__main__":
    main()
