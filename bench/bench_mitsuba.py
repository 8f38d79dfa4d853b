"""The nearfield emitter in Mitsuba 3 against Mitsuba's own disk area light (issues 14 and
29): a diffuse wall at 1.2 m under the Lambertian disk (r = 5 cm, L = 1), rendered by
Mitsuba's `direct` integrator with one emitter sample a pixel sample, over a 1 cm patch 10 cm
off the axis where the irradiance is constant to 1e-4. Per sample: the relative variance of
the pixel values (one sample a pixel), the time (a render of `--spp` samples a pixel, after a
warm-up render: JIT kernels compiled, the cached sampler's nodes built), and their product
(the cost of a given noise), each as a ratio to the area disk's in the same variant and run.
In scalar_rgb the nearfield rows come twice: the C++ emitter (plugins/mitsuba, where the build
had Mitsuba) and the Python one.

    .venv/bin/python bench/bench_mitsuba.py [--rays N] [--pixels P] [--spp S] [--variants V,...]

The light fields come from the small planar rig (N rays, default 2e7) converted twice: the
non-negative projection (rendered with each of LightSource's samplers) and the exact dual
(signed). Each variant runs in its own process (Mitsuba's JIT state is per process).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def measure_variant(variant, files, pixels, spp):
    """Rows (name, mean, relative variance a sample, seconds a sample) in `variant`."""
    import mitsuba as mi
    mi.set_variant(variant)
    import nearfield.mitsuba as nm
    T = mi.ScalarTransform4f
    nonneg, signed = files
    lamps = [("Mitsuba area disk (reference)",
              {"type": "disk", "to_world": T().scale(0.05), "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 1.0}}}),
             ("non-negative, cached sampler", {"type": "nearfield", "filename": nonneg, "sampler": "cached"}),
             ("non-negative, exact sampler", {"type": "nearfield", "filename": nonneg, "sampler": "exact"}),
             ("signed exact dual, cached", {"type": "nearfield", "filename": signed, "sampler": "cached"})]
    # In scalar_rgb the C++ emitter (plugins/mitsuba) where this build has it, and the Python
    # one beside it for the same lamps: what the Python round trip a sample costs.
    kinds = ["C++", "Python"] if nm.native_status(variant)[0] else ["Python"]
    runs = [(name, lamp, None) for name, lamp in lamps[:1]]
    runs += [(f"{name} ({kind})", lamp, kind == "C++") for kind in kinds for name, lamp in lamps[1:]]
    rows = []
    mi.set_log_level(mi.LogLevel.Error)  # the signed file's negative samples warn, one line each
    for name, lamp, native in runs:
        if native is not None:
            nm.register(variant, native=native)
        one = nm.wall_patch_scene(lamp, (0.1, 0.0), 0.005, pixels, 1, 3)
        mi.render(one, seed=1)  # warm-up
        img = np.array(mi.render(one, seed=2))[..., 0]
        many = nm.wall_patch_scene(lamp, (0.1, 0.0), 0.005, pixels, spp, 5)
        mi.render(many, seed=1)
        t0 = time.perf_counter()
        mi.render(many, seed=2)
        seconds = (time.perf_counter() - t0) / (pixels * pixels * spp)
        rows.append((name, float(img.mean()), float(img.var() / img.mean() ** 2), seconds))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rays", type=int, default=20_000_000, help="the rig's rays (default 2e7)")
    ap.add_argument("--pixels", type=int, default=64, help="pixels across the patch (default 64)")
    ap.add_argument("--spp", type=int, default=16, help="samples a pixel of the timed render (default 16)")
    ap.add_argument("--variants", default="scalar_rgb,llvm_ad_rgb", help="Mitsuba variants (default scalar_rgb,llvm_ad_rgb)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:  # one variant, in its own process: rows as JSON on stdout
        variant, nonneg, signed = args.child.split(",")
        print(json.dumps(measure_variant(variant, (nonneg, signed), args.pixels, args.spp)))
        return
    import nearfield as nf
    import mitsuba as mi
    work = tempfile.mkdtemp(prefix="bench_mitsuba-")
    sim = nf.simulate("disk", os.path.join(work, "acq"), rays=args.rays)
    nonneg, signed = os.path.join(work, "disk+.nfl"), os.path.join(work, "disk.nfl")
    nf.convert(sim.manifest, nonneg, nonnegative=True)
    nf.convert(sim.manifest, signed)
    print(f"# Mitsuba {mi.__version__}, direct integrator, 1 emitter sample a pixel sample, {args.pixels}^2 pixels of a "
          f"1 cm wall patch at 1.2 m (disk r = 5 cm, L = 1; files from {args.rays:.0e} rays); time at {args.spp} spp, "
          f"{os.cpu_count()} cores")
    print(f"{'variant':12s} {'emitter':40s} {'mean W/(m2 sr)':>14s} {'rel.var':>10s} {'ns/sample':>10s} {'var ratio':>10s} "
          f"{'time ratio':>10s} {'var x time':>10s}")
    for variant in args.variants.split(","):
        out = subprocess.run([sys.executable, __file__, "--pixels", str(args.pixels), "--spp", str(args.spp),
                              "--child", f"{variant},{nonneg},{signed}"], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"{variant:12s} failed: {out.stderr.strip().splitlines()[-1] if out.stderr.strip() else out.returncode}")
            continue
        rows = json.loads(out.stdout.strip().splitlines()[-1])
        _, _, ref_var, ref_t = rows[0]
        for name, mean, var, t in rows:
            vr, tr = var / ref_var, t / ref_t
            print(f"{variant:12s} {name:40s} {mean:14.6g} {var:10.3g} {1e9 * t:10.0f} {vr:10.3g} {tr:10.3g} {vr * tr:10.3g}")


if __name__ == "__main__":
    main()
