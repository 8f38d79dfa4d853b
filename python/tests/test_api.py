"""The package's contract beyond the numbers (issue 16): vectorised calls equal the scalar
C++ path bit for bit, float32 inputs are read as given, `out=` arrays are filled in place,
settings start from the C++ defaults, results are classes, docstrings come from the
headers, progress reaches tqdm and Ctrl-C stops a long conversion without a file."""
import io
import math
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import nearfield as nf

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    """The disk through the small rig with few rays: the values do not matter here, only
    that every path sees the same file."""
    d = tmp_path_factory.mktemp("api")
    sim = nf.simulate("disk", str(d / "acq"), rays=2_000_000)
    nf.convert(sim.manifest, str(d / "disk.nfl"))
    return nf.LightField(str(d / "disk.nfl")), sim, d


def rays(n, seed=3):
    """Rays from the disk's S towards the wall, with some outside the measured set."""
    rng = np.random.default_rng(seed)
    o = np.column_stack([rng.uniform(-0.08, 0.08, n), rng.uniform(-0.08, 0.08, n), np.zeros(n)])
    d = np.column_stack([rng.normal(0, 0.3, n), rng.normal(0, 0.3, n), np.ones(n)])
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def test_vectorised_radiance_equals_the_scalar_path_bit_for_bit(disk):
    lf, _, _ = disk
    o, d = rays(2000)
    batch = lf.radiance(o, d)
    one = np.array([lf.radiance(tuple(o[i]), tuple(d[i])) for i in range(len(o))])
    assert np.count_nonzero(batch) > 1000  # the comparison covers lit rays, not zeros
    assert np.array_equal(batch, one)  # exactly: the same terms in the same order
    # A (3,) array per ray is the same scalar call.
    assert lf.radiance(o[5], d[5]) == batch[5]


def test_float32_inputs_and_out_arrays(disk):
    lf, _, _ = disk
    o, d = rays(500)
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    # float32 is read as float32 (widened exactly), not rounded through some other path:
    # the same as passing the float32 values as float64.
    assert np.array_equal(lf.radiance(o32, d32), lf.radiance(o32.astype(np.float64), d32.astype(np.float64)))
    out = np.full(500, -1.0)
    r = lf.radiance(o, d, out=out)
    assert r is out or np.shares_memory(r, out)
    assert np.array_equal(out, lf.radiance(o, d))
    xs = np.linspace(-0.2, 0.2, 7)
    wall = np.empty((7, 7))
    lf.wall_irradiance(1.2, xs, xs, out=wall)
    assert np.array_equal(wall, lf.wall_irradiance(1.2, xs, xs))
    normals = np.tile([0.0, 0.0, -1.0], (7, 1))
    points = np.column_stack([xs, np.zeros(7), np.full(7, 1.2)])
    e = np.empty(7)
    lf.irradiance(points, normals, out=e)
    assert np.array_equal(e, lf.irradiance(points, normals))
    p32 = points.astype(np.float32)
    assert np.array_equal(lf.irradiance(p32, normals), lf.irradiance(p32.astype(np.float64), normals))
    # Wrong out arrays are refused by name, before anything is written.
    for bad, what in ((np.empty(499), "shape"), (np.empty(500, np.float32), "float64"),
                      (np.empty((500, 2))[:, 0], "C-contiguous")):
        with pytest.raises(ValueError, match=f"out.*{what}"):
            lf.radiance(o, d, out=bad)
    ro = np.empty(500)
    ro.setflags(write=False)
    with pytest.raises(ValueError, match="writeable"):
        lf.radiance(o, d, out=ro)
    with pytest.raises(ValueError, match=r"origins.*shape \(N, 3\)"):
        lf.radiance(np.zeros((4, 2)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="origins.*an array"):
        lf.radiance(object(), d)


def test_settings_are_the_cpp_defaults_and_take_fields_by_name():
    # The defaults as the headers declare them (converter.h, nonnegative.h, rig_knobs.h,
    # ray_projection.h, ies.h): read back from the bound classes, not re-declared here —
    # the test only pins that Python shows the same values the C++ struct starts with.
    opt = nf.ConvertOptions()
    assert (opt.dual, opt.threads, opt.nonnegative, opt.storage) == ("exact", 0, False, "float32")
    s = opt.nonnegative_settings
    assert (s.method, s.refine, s.iterations, s.tolerance) == ("rl", "all", 20, 1e-4)
    assert nf.RigKnobs().preset == "small" and nf.RigKnobs().rays is None
    assert nf.RayProjectionSettings().m_spacing_m == pytest.approx(0.01638)
    assert nf.IesExportOptions().gamma_max_deg == 90
    # Keyword construction, nested settings changed in place, and clear errors.
    opt = nf.ConvertOptions(dual="taps=9", storage="half")
    opt.nonnegative_settings.iterations = 5
    assert opt.nonnegative_settings.iterations == 5 and opt.dual == "taps=9"
    assert "dual='taps=9'" in repr(opt) and "iterations=5" in repr(opt)
    with pytest.raises(TypeError, match="no field 'duall'.*dual"):
        nf.ConvertOptions(duall="exact")
    with pytest.raises(ValueError, match="storage.*'float32' or 'half'"):
        nf.ConvertOptions(storage="float16")
    with pytest.raises(ValueError, match="refine"):
        nf.NonnegativeSettings(refine="sideways")
    with pytest.raises(TypeError, match="no field 'filter_distance'"):
        nf.simulate("point", "/nonexistent", filter_distance=0.05)


def test_results_are_classes(disk):
    lf, sim, d = disk
    assert isinstance(sim, nf.SimulationReport) and sim.images == 272 and sim.manifest.endswith("manifest.json")
    rep = nf.convert(sim.manifest, str(d / "half.nfl"), nf.ConvertOptions(storage="half"))
    assert isinstance(rep, nf.ConvertReport) and rep.solve is None and rep.images == 272
    h = nf.read_header(str(d / "half.nfl"))
    assert isinstance(h, nf.NflHeader) and h.storage == "half" and h.provenance.dual_method == "exact"
    assert isinstance(h.basis_s, nf.BasisInfo) and h.basis_s.count == lf.counts[:2]
    assert "images=272" in repr(rep) and "storage='half'" in repr(h)
    q = nf.LightSource(lf).sample_li(np.array([[0.0, 0.0, 1.2]]), np.full((4, 2), 0.5))
    assert isinstance(q, nf.LiSamples) and len(q) == 4 and q.point.shape == (4, 3)


def header_comment(header, name):
    """The /// comment right above `name(` or `name;` in a header, read here without libclang
    (a second, independent way to find it)."""
    lines = open(os.path.join(ROOT, header), encoding="utf-8").read().splitlines()
    for i, line in enumerate(lines):
        if re.search(rf"\b{name}\s*\(", line) and not line.strip().startswith("///"):
            j, text = i - 1, []
            while j >= 0 and lines[j].strip().startswith("///"):
                text.insert(0, lines[j].strip()[3:].strip())
                j -= 1
            if text:
                return " ".join(text)
    raise AssertionError(f"{name} not documented in {header}")


@pytest.mark.parametrize("obj, header, name", [
    (nf.LightField.wall_irradiance, "sdk/runtime/include/nearfield/light_field.h", "wall_irradiance"),
    (nf.LightField.irradiance, "sdk/runtime/include/nearfield/light_field.h", "irradiance"),
    (nf.LightSource.pdf_le, "sdk/runtime/include/nearfield/light_source.h", "pdf_le"),
    (nf.convert, "sdk/converter/include/nearfield/converter.h", "convert_acquisition"),
    (nf.set_default_threads, "sdk/core/include/nearfield/threads.h", "set_default_threads"),
])
def test_docstrings_are_the_headers_comments(obj, header, name):
    want = header_comment(header, name)
    got = " ".join(line.strip() for line in obj.__doc__.splitlines())
    assert " ".join(want.split()) in " ".join(got.split())


def test_docstrings_header_is_current():
    """python/src/docstrings.h is what python/mkdoc.py makes from the headers today."""
    pytest.importorskip("clang.cindex")
    r = subprocess.run([sys.executable, os.path.join(ROOT, "python", "mkdoc.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]


def test_progress_bars_with_tqdm(tmp_path):
    pytest.importorskip("tqdm")
    from nearfield.progress import bars
    stream = io.StringIO()
    with bars(file=stream, mininterval=0):
        nf.simulate("point", str(tmp_path / "acq"), rays=300_000)
    text = stream.getvalue()
    assert "simulate" in text and "300000/300000" in text.replace(",", "")
    # The previous handler (none) is back: another call reports nothing.
    with bars(file=stream):
        pass
    before = stream.getvalue()
    nf.simulate("point", str(tmp_path / "quiet"), rays=100_000)
    assert stream.getvalue() == before


def test_ctrl_c_stops_a_conversion_and_writes_nothing(tmp_path):
    """SIGINT during nf.convert: KeyboardInterrupt within a second or two (a progress step),
    no output file and no temporary beside it."""
    acq = tmp_path / "acq"
    nf.simulate("disk", str(acq), preset="small", rays=2_000_000)
    out = tmp_path / "stopped.nfl"
    # Python's own Ctrl-C handler in the child, whatever it inherited: a shell's background
    # job (`nohup … &`) starts with SIGINT ignored, and Python keeps an ignored SIGINT ignored
    # (a clean-clone CI run launched that way hung here, the child converting on for ever).
    script = textwrap.dedent(f"""
        import signal, sys, time, nearfield as nf
        signal.signal(signal.SIGINT, signal.default_int_handler)
        print("ready", flush=True)
        t = time.monotonic()
        try:
            nf.convert({str(acq / "manifest.json")!r}, {str(out)!r}, nonnegative=True, iterations=100000, threads=1)
        except KeyboardInterrupt:
            print("interrupted %.2f" % (time.monotonic() - t), flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(4.0)  # into the conversion (reading images or the non-negative solve)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        rc = p.wait(timeout=60)
    finally:
        if p.poll() is None:  # never leave the child running (it would convert for hours)
            p.kill()
            p.wait()
    waited = time.monotonic() - sent
    line = p.stdout.read()
    assert rc == 3 and "interrupted" in line, line
    assert waited < 5.0  # one progress step or one solver iteration, not the whole call
    assert not out.exists()
    assert [f for f in os.listdir(tmp_path) if f.startswith("stopped")] == []


def test_wall_maps_and_far_field(disk, tmp_path):
    """Wall maps as classes (wall_map.h): filled from the light field, compared over the lit
    region, written and read back as EXR; the far field's tables and cone flux."""
    lf, _, _ = disk
    w = lf.wall(nf.make_wall(1.2, 14.0, 61))
    far = lf.wall(nf.make_wall(1.2, 14.0, 61), far_field=True)
    assert w.values.shape == (61, 61) and w.covered is not None and w.units == "radiometric"
    xs, ys = np.array(w.xs()), np.array(w.ys())
    # The same numbers as wall_irradiance on the map's pixel centres (ys top to bottom).
    assert np.array_equal(w.values, lf.wall_irradiance(1.2, xs, ys))
    e = nf.compare_walls(far, w, 14.0)
    assert e.lit_pixels > 0 and e.lit_threshold == 0.05 and 0.9 < e.peak_ratio < 1.1
    path = nf.write_wall_map(str(tmp_path), w, "disk at 1.2 m")
    back = nf.read_wall_map(path)
    # EXR float32 pixels: the values to float32's rounding.
    np.testing.assert_allclose(back.values, w.values, rtol=1e-7)
    assert back.distance_m == pytest.approx(1.2) and os.path.exists(path.replace(".exr", ".png"))
    t = nf.intensity_table(lf, [0.0, 90.0], [0.0, 10.0, 20.0])
    assert t.values.shape == (2, 3)
    d = np.array([[0.0, 0.0, 1.0]])
    assert t.values[0, 0] == pytest.approx(lf.intensity(d)[0], rel=1e-12)
    # The flux within 80° of the axis is nearly all the file's (a Lambertian disk's file).
    assert 0.9 * lf.flux() < nf.flux_in_cone(lf, [0.0, 0.0, 1.0], 80.0) <= lf.flux() * 1.001
    with pytest.raises(ValueError, match="pixels"):
        nf.make_wall(1.2, pixels=11)


def test_emission_sampler_from_the_callers_uniforms(disk):
    """EmissionSampler (emission.h) driven by uniforms: the same uniforms give the same
    photons, their mean power is the flux (within 4 standard errors), every photon's
    (u, v, s, t) has a positive density and a point outside the basis has none; the
    sampler keeps its light field alive."""
    lf, _, _ = disk
    es = nf.EmissionSampler(lf)
    n, k = 20000, es.dimensions()
    u = np.random.default_rng(5).random((n, k))
    o, d, w = es.sample(u)
    o2, d2, w2 = es.sample(u)
    assert np.array_equal(o, o2) and np.array_equal(w, w2)
    assert np.allclose(np.abs(w), es.abs_flux())
    assert abs(w.mean() - es.flux()) < 4 * w.std() / math.sqrt(n)
    h = lf.header
    t = (h.m_z_m - h.s_z_m) / d[:, 2]
    uvst = np.column_stack([o[:, 0], o[:, 1], o[:, 0] + t * d[:, 0], o[:, 1] + t * d[:, 1]])
    assert np.all(es.pdf(uvst) > 0)
    assert es.pdf(np.array([[10.0, 10.0, 10.0, 10.0]]))[0] == 0.0
    with pytest.raises(ValueError, match=f"u.*shape \\(N, {k}\\)"):
        es.sample(np.zeros((3, k - 1)))
    with pytest.raises(ValueError, match="channel"):
        nf.EmissionSampler(lf, 3)
    # Only the sampler holds the file now: it must still sample.
    held = nf.EmissionSampler(nf.LightField(lf_path(disk)))
    assert held.sample(u[:10])[2].shape == (10,)


def lf_path(disk):
    return str(disk[2] / "disk.nfl")


def test_hostile_inputs_of_the_new_bindings(disk, tmp_path):
    """NaN, absurd sizes, wrong shapes and garbage files at the calls this issue added: a
    Python exception naming the argument (or a defined value), never a crash."""
    lf, _, _ = disk
    nan = float("nan")
    # Walls: a NaN distance or window, an absurd pixel count, values of the wrong rank.
    for bad in (lambda: nf.make_wall(nan, 14.0, 11), lambda: nf.make_wall(1.2, 14.0, 10**9),
                lambda: nf.make_wall(1.2, nf.WallWindow(x_min_deg=nan)),
                lambda: nf.make_wall(1.2, nf.WallWindow(pixel_deg=1e-9))):
        with pytest.raises(ValueError):
            bad()
    w = nf.make_wall(1.2, 14.0, 11)
    with pytest.raises(ValueError, match="values.*2-D"):
        w.values = np.zeros(5)
    with pytest.raises(ValueError, match="channel"):
        lf.wall(w, channel=4)
    # Walls of different grids cannot be compared.
    with pytest.raises((ValueError, nf.Error)):
        nf.compare_walls(lf.wall(nf.make_wall(1.2, 14.0, 11)), lf.wall(nf.make_wall(1.2, 14.0, 13)), 14.0)
    # A cut-off on an all-dark wall is "not found", not an error.
    dark = nf.make_wall(1.2, 14.0, 11)
    dark.values = np.zeros((11, 11))
    assert not nf.find_cut_off(dark, 0.0).found
    # The emission sampler takes NaN and out-of-range uniforms to [0, 1) (emission.h): finite
    # photons of full magnitude.
    es = nf.EmissionSampler(lf)
    u = np.full((4, es.dimensions()), nan)
    u[1] = 2.0
    u[2] = -1.0
    o, d, p = es.sample(u)
    assert np.all(np.isfinite(o)) and np.all(np.isfinite(d)) and np.allclose(np.abs(p), es.abs_flux())
    assert es.pdf(np.array([[nan, 0.0, 0.0, 0.0]]))[0] == 0.0
    with pytest.raises(ValueError, match="uvst"):
        es.pdf(np.zeros((2, 3)))
    # Intensity tables and cone flux with non-finite angles.
    with pytest.raises(ValueError):
        nf.intensity_table(lf, [nan], [0.0])
    with pytest.raises(ValueError):
        nf.intensity_table(lf, [], [0.0])
    # Readers on garbage name the file.
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"\x00" * 64)
    for reader in (nf.read_tm25, nf.read_ies, nf.read_eulumdat, nf.read_wall_map):
        with pytest.raises((nf.Error, ValueError), match="junk.bin"):
            reader(str(junk))
    # Settings refuse a wrong type for a field, by Python's rules.
    with pytest.raises(TypeError):
        nf.ConvertOptions(threads="many")
    # A grazing ray and a ray with a NaN direction: 0, as the scalar C++ call gives.
    assert lf.radiance((0.0, 0.0, 0.0), (1.0, 0.0, 1e-12)) == 0.0
    assert lf.radiance((0.0, 0.0, 0.0), (nan, 0.0, 1.0)) == 0.0
