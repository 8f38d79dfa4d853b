"""Convert an acquisition (manifest.json and its HDR images) to a .nfl light field from
Python, with a progress bar, and check the file it wrote:

    python examples/convert_acquisition.py MANIFEST.json OUT.nfl [--nonnegative]
    python examples/convert_acquisition.py --simulate disk OUT.nfl     # the virtual rig first

Ctrl-C stops the conversion cleanly (no file is written). The settings are the library's
own (nf.ConvertOptions: its defaults are the C++ ones); the report is the CLI's.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile

import nearfield as nf
from nearfield.progress import bars


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("manifest", nargs="?", help="the acquisition's manifest.json")
    p.add_argument("out", help="the .nfl file to write")
    p.add_argument("--simulate", metavar="LUMINAIRE", help="disk, point or headlight: simulate the small preset first")
    p.add_argument("--rays", type=int, default=4_000_000, help="rays of the simulation (default %(default)s)")
    p.add_argument("--nonnegative", action="store_true", help="the non-negative projection (c >= 0)")
    p.add_argument("--dual", default=nf.ConvertOptions().dual, help="exact or taps=K (default %(default)s)")
    a = p.parse_args(argv)
    if (a.manifest is None) == (a.simulate is None):
        p.error("give MANIFEST.json or --simulate LUMINAIRE")

    # The simulated acquisition lives in a temporary folder removed after the conversion
    # (issue 32: it was left behind).
    with bars(), tempfile.TemporaryDirectory(prefix="nearfield-acq-") as folder:
        if a.simulate:
            sim = nf.simulate(a.simulate, folder, rays=a.rays)
            print(f"simulated {sim.images} images ({sim.grid[0]} x {sim.grid[1]} filter positions) "
                  f"in {sim.seconds:.1f} s (a temporary acquisition, removed after the conversion)")
            manifest = sim.manifest
        else:
            manifest = a.manifest
        options = nf.ConvertOptions(dual=a.dual, nonnegative=a.nonnegative)
        report = nf.convert(manifest, a.out, options)

    print(f"converted {report.images} images in {report.seconds:.2f} s: basis "
          f"{' x '.join(map(str, report.counts))}, flux {report.flux:.6g}, "
          f"min coefficient {report.min_coefficient:.3g}, sum|c|/sum c {report.abs_flux_ratio:.4f}")
    if report.solve is not None:
        print(f"non-negative projection: {report.solve.method}, {report.solve.iterations} iterations, "
              f"residual {report.solve.residual:.3g}")
    for w in report.warnings:
        print("warning:", w)

    # The file read back and validated; its flux is the report's.
    lf = nf.LightField(a.out)
    h = nf.read_header(a.out)
    ok = math.isclose(lf.flux(), report.flux, rel_tol=1e-6) and lf.counts == report.counts
    print(f"{os.path.basename(a.out)}: {h.configuration}, {h.units}, flux {lf.flux():.6g} "
          f"({'matches' if ok else 'DIFFERS FROM'} the report), {h.checksum}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
