"""The examples in examples/ run as tests, on small settings, and their numbers are checked."""
import os
import re
import subprocess
import sys

import numpy as np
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
    # The quadrature is averaged over the pixel's footprint (a box filter over ~1 degree,
    # 12 cm at 3 m at this width); what differs is where the 8 samples fall in it on the hot
    # spot's slope and the cached sampler's noise. 10 % (measured 1–2 %).
    assert mitsuba == pytest.approx(quadrature, rel=0.10), out
    # The Cornell box's two-seed noise over the lit back wall: 8 spp at 48² (measured 0.32;
    # 0.03 at 256², 32 spp). A broken sampler or a lost wavefront gives ~1 or nothing.
    m = re.search(r"lit back wall \(two seeds, (\d+) pixels\): ([0-9.]+) %", out)
    assert m, out
    assert int(m.group(1)) > 5
    assert float(m.group(2)) < 60, out


@pytest.mark.skipif(os.environ.get("NEARFIELD_TEST_INSTALLED") != "1",
                    reason="the stubs are checked against the installed package (scripts/test)")
def test_typed_example_passes_mypy_strict_and_runs(headlight_nonnegative):
    # The installed package carries _nearfield.pyi and py.typed: mypy --strict accepts an
    # application using the API, and rejects a wrong use of it (so the stubs are really read).
    example = os.path.join(ROOT, "examples", "typed_api.py")
    mypy = [sys.executable, "-m", "mypy", "--strict", "--no-incremental"]
    r = subprocess.run(mypy + [example], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = "import nearfield as nf\nlf: nf.LightField = nf.LightField('x.nfl')\nv: str = lf.flux()\n"
    r = subprocess.run(mypy + ["-c", bad], capture_output=True, text=True)
    assert r.returncode == 1 and "Incompatible types in assignment" in r.stdout, r.stdout
    out = run_example("typed_api.py", headlight_nonnegative)
    assert "flux" in out and "peak at 1.2 m" in out


def test_convert_acquisition_example(tmp_path):
    # The virtual acquisition (small preset, 2·10^6 rays) converted from Python with tqdm
    # bars: the file read back matches the report (flux to 1e-6, the basis exactly).
    pytest.importorskip("tqdm")
    out = tmp_path / "disk.nfl"
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = dict(os.environ, TMPDIR=str(scratch))
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "convert_acquisition.py"),
                        "--simulate", "disk", "--rays", "2000000", str(out)],
                       env=env, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert list(scratch.iterdir()) == []  # the temporary acquisition removed
    assert "matches the report" in r.stdout and "simulated 272 images" in r.stdout, r.stdout
    assert "convert: 100%" in r.stderr and "272/272" in r.stderr  # the tqdm bars
    import nearfield as nf
    assert nf.read_header(str(out)).provenance.dual_method == "exact"


def test_plot_walls_example(tmp_path, headlight_nonnegative):
    pytest.importorskip("matplotlib")
    import matplotlib.image
    import nearfield as nf
    png = tmp_path / "walls.png"
    out = run_example("plot_walls.py", headlight_nonnegative, "--near", "0.5", "--far", "3",
                      "--pixels", "81", "-o", str(png))
    img = matplotlib.image.imread(str(png))
    assert img.shape[0] > 800 and img.shape[1] > 1200  # six panels at 110 dpi
    # The printed peaks are the light field's own walls (the example plots what it prints).
    m = re.search(r"near peak ([0-9.e+-]+) .* far peak ([0-9.e+-]+) .* near-far range ([0-9.e+-]+) \.\. ([0-9.e+-]+) %", out)
    assert m, out
    lf = nf.LightField(headlight_nonnegative)
    deg = np.linspace(-15, 15, 81)
    xs = 3.0 * np.tan(np.radians(deg))
    assert float(m.group(2)) == pytest.approx(lf.wall_irradiance(3.0, xs, xs).max(), rel=1e-5)
    # The headlight's near field differs from its far field by tens of % at 0.5 m.
    assert float(m.group(4)) - float(m.group(3)) > 20


def parse_ies(path):
    """An LM-63 file's angles and candela, parsed here (not by nearfield.read_ies): the
    numbers after TILT=NONE in the order LM-63-2002 §5 gives them."""
    text = open(path, encoding="ascii").read()
    nums = [float(v) for v in text.split("TILT=NONE", 1)[1].split()]
    lamps, lumens, mult, nv, nh = nums[:5]
    nv, nh = int(nv), int(nh)
    rest = nums[13:]
    v, h = np.array(rest[:nv]), np.array(rest[nv:nv + nh])
    cd = np.array(rest[nv + nh:nv + nh + nv * nh]).reshape(nh, nv) * mult
    return v, h, cd


def test_export_ies_example_asks_for_an_efficacy(tmp_path, headlight_nonnegative):
    # The usage line's command on a radiometric file (every file the README makes): a usage
    # error naming --efficacy, nothing written; not a traceback.
    ies = tmp_path / "h.ies"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "export_ies.py"), headlight_nonnegative, str(ies)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "--efficacy" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not ies.exists()


def test_export_ies_example(tmp_path, headlight_nonnegative):
    # The far field as IES and EULUMDAT; the IES table parsed independently and integrated
    # over the sphere holds the light field's flux × efficacy within 1 % (the export's own
    # grid choice holds it within IesExportOptions().flux_tolerance = 0.5 %, plus the
    # trapezoid rule here).
    import nearfield as nf
    ies, ldt = tmp_path / "h.ies", tmp_path / "h.ldt"
    out = run_example("export_ies.py", headlight_nonnegative, str(ies), "--efficacy", "300",
                      "--ldt", str(ldt))
    assert "max difference 0.0" in out and ldt.stat().st_size > 0, out
    v, h, cd = parse_ies(str(ies))
    g = np.radians(v)
    # ∫ I dω = Σ over C sectors and γ: trapezoids in C (the table closes the circle at 360)
    # and in cos γ.
    per_c = -np.trapezoid(cd, np.cos(g), axis=1)
    flux = np.trapezoid(per_c, np.radians(h))
    want = nf.LightField(headlight_nonnegative).flux() * 300
    assert flux == pytest.approx(want, rel=0.01)
