"""What the Python bindings cost over the command-line tool on the same conversion (issue 16:
at most 5%). One acquisition (the disk through the small planar rig), converted in turn by
`build/bin/nearfield convert` and by `nf.convert`, the same number of times, alternating so
that the machine's drift falls on both; the table gives the median of each and their ratio.

    PYTHONPATH=build/python:python .venv/bin/python bench/bench_python.py [--repeats N]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import nearfield as nf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--preset", default="small")
    args = ap.parse_args()
    tool = os.path.join(ROOT, "build", "bin", "nearfield")
    with tempfile.TemporaryDirectory() as d:
        sim = nf.simulate("disk", os.path.join(d, "acq"), preset=args.preset)
        manifest = sim.manifest
        cli, py = [], []
        for i in range(args.repeats):
            t = time.perf_counter()
            subprocess.run([tool, "convert", manifest, "-o", os.path.join(d, "cli.nfl")], check=True,
                           stdout=subprocess.DEVNULL)
            cli.append(time.perf_counter() - t)
            t = time.perf_counter()
            nf.convert(manifest, os.path.join(d, "py.nfl"))
            py.append(time.perf_counter() - t)
        same = nf.LightField(os.path.join(d, "cli.nfl")).flux() == nf.LightField(os.path.join(d, "py.nfl")).flux()
    c, p = statistics.median(cli), statistics.median(py)
    print(f"# conversion of the disk's {args.preset}-preset acquisition ({sim.images} images), "
          f"{args.repeats} alternating runs each, wall time incl. process start for the CLI")
    print(f"{'path':<28}{'median s':>10}{'min s':>10}{'max s':>10}{'ratio':>8}")
    print(f"{'nearfield convert (CLI)':<28}{c:>10.3f}{min(cli):>10.3f}{max(cli):>10.3f}{1.0:>8.3f}")
    print(f"{'nf.convert (Python)':<28}{p:>10.3f}{min(py):>10.3f}{max(py):>10.3f}{p / c:>8.3f}")
    print(f"# the two files' flux identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
