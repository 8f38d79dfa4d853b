"""The examples in examples/ run as tests, on small settings, and their numbers are checked."""
import os
import re
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run_example(name, *args):
    env = dict(os.environ)
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", name), *args], env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_mitsuba_headlight(tmp_path, headlight_nonnegative):
    pytest.importorskip("mitsuba")
    # The Mitsuba tests' headlight file (conftest.py: small preset, non-negative), not one
    # simulated again by the example.
    out = run_example("mitsuba_headlight.py", "--out", str(tmp_path), "--nfl", headlight_nonnegative,
                      "--spp", "8", "--width", "48")
    for f in ("wall.exr", "cornell.exr", "wall.png", "cornell.png", "mitsuba_headlight.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    m = re.search(r"Mitsuba ([0-9.e+-]+), quadrature 0.8 E/pi ([0-9.e+-]+)", out)
    assert m, out
    mitsuba, quadrature = float(m.group(1)), float(m.group(2))
    # Next-event estimation on the non-negative file is exact per sample on a wall facing the
    # lamp: what differs is the pixel's footprint (a box filter over ~1 degree, 5 cm at 3 m)
    # against the value at its centre, on the hot spot's slope. 10 %.
    assert mitsuba == pytest.approx(quadrature, rel=0.10), out
