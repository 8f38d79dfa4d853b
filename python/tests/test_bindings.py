"""The Python bindings: the chain from simulation to walls, numpy views that share the
runtime's buffer, and errors that name the problem. Each test states its tolerance."""
import math
import os
import sys

import numpy as np
import pytest

import nearfield as nf


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    """The Lambertian disk (r = 5 cm, L = 1) through the small planar rig (4·10^7 rays, as
    the C++ chain test), converted."""
    d = tmp_path_factory.mktemp("disk")
    sim = nf.simulate("disk", str(d / "acq"), rays=40_000_000)
    rep = nf.convert(sim.manifest, str(d / "disk.nfl"))
    return nf.LightField(str(d / "disk.nfl")), rep, d


def test_convert_report(disk):
    lf, rep, _ = disk
    # Exact dual: the re-filtered reconstruction equals the measurements to round-off.
    assert rep.roundtrip_residual < 1e-12
    assert rep.counts == lf.counts
    assert lf.configuration == "planar"
    assert lf.channels == ["Y"]


def test_coefficients_are_a_view_of_the_runtime_buffer(disk):
    lf, rep, _ = disk
    c = lf.coefficients()
    assert c.dtype == np.float32
    assert c.shape == lf.counts
    assert not c.flags.writeable
    assert c.base is lf  # the array keeps the light field alive, no copy was made
    # Two calls give the same memory.
    assert np.shares_memory(c, lf.coefficients())
    # Flux = Σ L · hS,u hS,v hM,s hM,t (float32 coefficients summed in double: 1e-6).
    h = lf.header
    h4 = h.basis_s.spacing_m[0] * h.basis_s.spacing_m[1] * h.basis_m.spacing_m[0] * h.basis_m.spacing_m[1]
    assert float(c.astype(np.float64).sum()) * h4 == pytest.approx(lf.flux(), rel=1e-6)
    assert lf.flux() == pytest.approx(rep.flux, rel=1e-6)


def test_walls_against_the_closed_form(disk):
    lf, _, _ = disk
    # docs/DESIGN.md §6: the disk's wall irradiance at 1.2 m within 1% RMS of the peak inside ±14°
    # (the figure; the C++ chain test measures 0.55% with the same 4·10^7 rays).
    D = 1.2
    half = D * math.tan(math.radians(14))
    xs = np.linspace(-half / math.sqrt(2), half / math.sqrt(2), 21)
    E = lf.wall_irradiance(D, xs, xs)
    assert E.shape == (21, 21)
    rho = np.hypot(*np.meshgrid(xs, xs))
    ref = nf.disk_irradiance(0.05, 1.0, D, rho.ravel()).reshape(rho.shape)
    rms = np.sqrt(np.mean((E - ref) ** 2)) / ref.max()
    assert rms < 0.01


def test_radiance_and_photons(disk):
    lf, _, _ = disk
    h = lf.header
    zs = h.s_z_m
    # Radiance depends on the line only: the same rays from two origins along them.
    d = np.array([[0.0, 0.0, 1.0], [0.05, 0.0, 1.0], [0.0, -0.08, 1.0]])
    o1 = np.zeros((3, 3))
    o2 = o1 + 0.7 * d
    np.testing.assert_allclose(lf.radiance(o1, d), lf.radiance(o2, d), rtol=1e-12)
    # Outside the measured set (travelling backwards): exactly 0.
    assert lf.radiance(np.zeros((1, 3)), np.array([[0, 0, -1.0]]))[0] == 0.0
    # The wall irradiance is the integral of the radiance arriving at the wall point:
    # E(x) = ∫_S L(q→x) cos²θ / r² dA_q, here a 240² midpoint rule over the S basis's
    # support (numpy), against the exact quadrature of wall_irradiance: 1e-3.
    nu, nv = lf.counts[0], lf.counts[1]
    (hu, hv), (ou, ov) = h.basis_s.spacing_m, h.basis_s.origin_m
    p = h.basis_s.degree
    u = np.linspace(ou - (p + 1) * hu / 2, ou + (nu - 1) * hu + (p + 1) * hu / 2, 241)
    v = np.linspace(ov - (p + 1) * hv / 2, ov + (nv - 1) * hv + (p + 1) * hv / 2, 241)
    uc, vc = 0.5 * (u[1:] + u[:-1]), 0.5 * (v[1:] + v[:-1])
    U, V = np.meshgrid(uc, vc)
    q = np.stack([U.ravel(), V.ravel(), np.full(U.size, zs)], axis=1)
    for x in ([0.0, 0.0, 1.2], [0.1, -0.05, 1.2]):
        dirs = np.asarray(x) - q
        r2 = np.sum(dirs**2, axis=1)
        cos = dirs[:, 2] / np.sqrt(r2)
        brute = np.sum(lf.radiance(q, dirs) * cos**2 / r2) * (u[1] - u[0]) * (v[1] - v[0])
        exact = lf.wall_irradiance(x[2], np.array([x[0]]), np.array([x[1]]))[0, 0]
        assert brute == pytest.approx(exact, rel=1e-3)
    # Signed photons: the mean power is the flux (3 sigma).
    origins, dirs, power = lf.sample_photons(200_000, seed=3)
    assert origins.shape == (200_000, 3) and dirs.shape == (200_000, 3)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0, rtol=1e-12)
    assert (power < 0).any() and (power > 0).any()  # signed: the disk has negative coefficients
    sigma = power.std() / math.sqrt(power.size)
    assert abs(power.mean() - lf.flux()) < 3 * sigma


def test_far_field(disk):
    lf, _, _ = disk
    # I(θ) = L π r² cos θ for the disk; measured worst 0.41% inside 15° (C++ test): 1%.
    th = np.radians([0.0, 5.0, 10.0])
    dirs = np.stack([np.sin(th), np.zeros_like(th), np.cos(th)], axis=1)
    I = lf.intensity(dirs)
    np.testing.assert_allclose(I, math.pi * 0.05**2 * np.cos(th), rtol=0.01)


def test_rig_knobs_resize_the_grid(tmp_path):
    # The far-field rig of the C++ test (filter 5 cm from the source, 15 mm spacing, six
    # positions of margin): a footprint of 6 positions + 2 x 6 = 18 x 18 images.
    sim = nf.simulate("point", str(tmp_path / "acq"), rays=1_000_000, filter_distance_m=0.05, filter_spacing_m=0.015,
                      margin=6, screen_spacing_m=0.03276)
    assert sim.grid == (18, 18) and sim.images == 324
    with pytest.raises(ValueError, match="filter_margin"):
        nf.simulate("point", str(tmp_path / "bad"), margin=-1)
    # The same rules as `nearfield simulate` (rig_knobs.h): the cylindrical rig takes a
    # margin, not the planar rig's geometry.
    with pytest.raises(ValueError, match="degree.*planar rig"):
        nf.simulate("point", str(tmp_path / "cyl"), rig="cylindrical", degree=3)


def test_header_and_errors(disk, tmp_path):
    lf, _, d = disk
    h = nf.read_header(str(d / "disk.nfl"))
    assert h.configuration == "planar" and h.s_z_m == pytest.approx(0.30)
    with pytest.raises(nf.Error, match="missing.nfl"):
        nf.LightField(str(tmp_path / "missing.nfl"))
    bad = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "corrupt", "bitflip_last_coefficient.nfl")
    with pytest.raises(nf.Error, match="checksum"):
        nf.LightField(bad)
    with pytest.raises(ValueError, match="shape"):
        lf.radiance(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="channel"):
        lf.coefficients(5)
    with pytest.raises(ValueError, match="luminaire"):
        nf.simulate("laser", str(tmp_path / "x"))


def test_ray_sets_into_the_basis(tmp_path):
    # The disk's rays made in numpy (uniform on the disk, cosine-weighted directions), so
    # their light field is L = flux / (π · π r²) = 1 for these numbers. Projected, its mean
    # irradiance over a 0.4 m square of the wall at 1.2 m equals the closed form's: the
    # ~7·10^4 rays through the square carry 0.4% noise (measured 1.0029): 1.5%. (Pixel by
    # pixel, 2·10^6 random rays are far too few: 7% RMS, the basis functions being narrow.)
    rng = np.random.default_rng(1)
    n, r = 2_000_000, 0.05
    rho, phi = r * np.sqrt(rng.random(n)), 2 * math.pi * rng.random(n)
    origins = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.zeros(n)], axis=1)
    s2, a = rng.random(n), 2 * math.pi * rng.random(n)
    sin_t = np.sqrt(s2)
    dirs = np.stack([sin_t * np.cos(a), sin_t * np.sin(a), np.sqrt(1 - s2)], axis=1)
    flux = np.full(n, math.pi * math.pi * r * r / n)  # total π · (π r²) · L with L = 1
    rep = nf.project_rays(origins, dirs, flux, str(tmp_path / "rays.nfl"), half_angle_deg=40)
    assert rep.rays == n and rep.used < n and not rep.photometric
    assert rep.flux == pytest.approx(rep.flux_used, rel=2e-3)
    lf = nf.LightField(str(tmp_path / "rays.nfl"))
    xs = np.linspace(-0.2, 0.2, 41)
    X, Y = np.meshgrid(xs, xs)
    E = lf.wall_irradiance(1.2, xs, xs)
    ref = nf.disk_irradiance(r, 1.0, 1.2, np.hypot(X, Y).ravel()).reshape(E.shape)
    assert E.mean() == pytest.approx(ref.mean(), rel=0.015)
    with pytest.raises(ValueError, match="same number of rays"):
        nf.project_rays(origins[:5], dirs[:4], flux[:5], str(tmp_path / "bad.nfl"))
    led = os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data", "tm25",
                       "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY")
    rep = nf.import_tm25(led, str(tmp_path / "led.nfl"))
    assert rep.photometric and rep.used == 53404  # the rays within 45° (the CLI test's count)
    # The same file read into arrays and projected from Python: the same rays used, the same
    # light field (bit for bit: one projection, the same settings).
    rays = nf.read_tm25(led)
    assert rays.origins.shape == (100_000, 3) and rays.photometric
    assert float(rays.flux.sum()) == pytest.approx(rays.rays_flux, rel=1e-9)
    np.testing.assert_allclose(np.linalg.norm(rays.directions, axis=1), 1.0, atol=1e-6)
    again = nf.project_rays(rays.origins, rays.directions, rays.flux, str(tmp_path / "led2.nfl"),
                            photometric=True)
    assert again.used == rep.used and again.counts == rep.counts
    assert np.array_equal(nf.LightField(str(tmp_path / "led2.nfl")).coefficients(),
                          nf.LightField(str(tmp_path / "led.nfl")).coefficients())


def test_nonnegative_conversion(disk, tmp_path):
    """convert(..., nonnegative=True): the same acquisition, c >= 0 everywhere, the exact
    conversion's flux (float32 sums: 1e-4), the header's sign fields, and the disk's wall
    at 1.2 m within 0.5% RMS of the peak of the closed form inside 14 deg (the issue's
    acceptance; measured 0.34%). Few iterations keep the test short: iterations and refine
    are passed through to the library and reported back."""
    exact, _, d = disk
    manifest = str(d / "acq" / "manifest.json")
    rep = nf.convert(manifest, str(tmp_path / "nn.nfl"), nonnegative=True, iterations=20, refine="all")
    assert rep.nonnegative and rep.solve.method == "rl" and rep.solve.iterations == 20
    assert rep.solve.refined == "all" and rep.solve.refined_axes == (True, True, True, True)
    assert rep.min_coefficient >= 0.0
    assert rep.abs_flux_ratio == pytest.approx(1.0, abs=1e-12)
    lf = nf.LightField(str(tmp_path / "nn.nfl"))
    assert lf.min_coefficient() >= 0.0 and exact.min_coefficient() < 0.0
    assert lf.flux() == pytest.approx(exact.flux(), rel=1e-4)
    h = nf.read_header(str(tmp_path / "nn.nfl"))
    assert h.provenance.nonnegative is True and h.min_coefficient >= 0.0
    assert nf.read_header(str(d / "disk.nfl")).provenance.nonnegative is False
    # The refined basis: 2N + p functions per axis.
    assert lf.counts == tuple(2 * n + 2 for n in exact.counts)
    xs = np.linspace(-0.3, 0.3, 61)
    w = lf.wall_irradiance(1.2, xs, xs)
    X, Y = np.meshgrid(xs, xs)
    rho = np.hypot(X, Y)
    closed = nf.disk_irradiance(0.05, 1.0, 1.2, rho.ravel()).reshape(rho.shape)
    inside = rho <= math.tan(math.radians(14)) * 1.2
    rms = np.sqrt(np.mean((w - closed)[inside] ** 2)) / closed[inside].max()
    assert rms < 0.005
    # Bad arguments are named by the library.
    with pytest.raises(ValueError, match="refine"):
        nf.convert(manifest, str(tmp_path / "bad.nfl"), nonnegative=True, refine="sideways")
    with pytest.raises(ValueError, match="method"):
        nf.convert(manifest, str(tmp_path / "bad.nfl"), nonnegative=True, method="fista")
    assert not (tmp_path / "bad.nfl").exists()
    with pytest.raises(ValueError, match="channel"):
        lf.flux(7)


def test_bad_channels_raise_not_crash(disk):
    """A channel the file lacks raises ValueError in every call that takes one (it killed
    the interpreter with SIGSEGV in radiance, and flux(7) returned 0.0)."""
    lf, _, _ = disk
    o = np.zeros((2, 3))
    d = np.tile([0.0, 0.0, 1.0], (2, 1))
    for call in (lambda: lf.radiance(o, d, 7), lambda: lf.radiance(o, d, -1), lambda: lf.flux(7),
                 lambda: lf.coefficients(3), lambda: lf.wall_irradiance(1.2, [0.0], [0.0], 1),
                 lambda: lf.intensity(d, 2)):
        with pytest.raises(ValueError, match="channel"):
            call()
    assert lf.radiance(o, d, 0).shape == (2,)


def test_radiance_from_four_threads_at_once(disk):
    """Issue 15's reproducer: two threads calling radiance at once deadlocked in the bindings
    (Debian's pybind11 2.10). The calls release the GIL while they evaluate; four threads,
    200 calls each, must finish (a 120 s bound, about 100x their time) with the one-thread
    values, bit for bit."""
    import threading

    # Built with PyPI's pybind11 (scripts/requirements.txt), not Debian's 2.10.
    assert tuple(nf._nearfield._pybind11_version[:2]) >= (2, 11)
    lf, _, _ = disk
    rng = np.random.default_rng(3)
    o = np.zeros((2000, 3))
    d = np.column_stack([rng.uniform(-0.3, 0.3, 2000), rng.uniform(-0.3, 0.3, 2000), np.ones(2000)])
    ref = lf.radiance(o, d)
    assert np.count_nonzero(ref) > 100  # the rays see the light
    results, errors = {}, []

    def work(i):
        try:
            for _ in range(200):
                r = lf.radiance(o, d)
            results[i] = r
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,), daemon=True) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread is still inside radiance: deadlock"
    assert not errors
    assert all(np.array_equal(results[i], ref) for i in range(4))


def test_progress_reports_reach_a_python_callable(tmp_path):
    # The library reports to the handler Python installs (from the simulation's threads,
    # the GIL taken for each call) and to nothing once it is None again.
    seen = []
    nf.set_progress_handler(seen.append)
    try:
        nf.simulate("point", str(tmp_path / "acq"), rays=200_000)
    finally:
        nf.set_progress_handler(None)
    assert seen, "no progress report"
    last = seen[-1]
    assert isinstance(last, nf.ProgressReport)
    assert (last.what, last.unit, last.done, last.total, last.final) == ("simulate", "rays", 200_000, 200_000, True)
    assert sum(r.final for r in seen) == 1 and all(r.done <= r.total for r in seen)
    seen.clear()
    nf.simulate("point", str(tmp_path / "quiet"), rays=200_000)
    assert seen == []
    # A handler that raises stops its call, and its exception is raised from the call
    # (issue 33; test_strict_calls.py tests KeyboardInterrupt and the exports).
    calls = []

    def failing(report):
        calls.append(report)
        raise RuntimeError("the handler fails")

    nf.set_progress_handler(failing)
    try:
        with pytest.raises(RuntimeError, match="^the handler fails$"):
            nf.simulate("point", str(tmp_path / "failing"), rays=200_000)
    finally:
        nf.set_progress_handler(None)
    assert len(calls) == 1 and not (tmp_path / "failing" / "manifest.json").exists()
    with pytest.raises(ValueError, match="a callable or None"):
        nf.set_progress_handler(42)


def test_default_threads_is_settable_and_restored(tmp_path):
    # An embedding application sizes the library's threads once; 0 restores the hardware
    # concurrency. The simulation is bit for bit the same on any count (parallel.h's rule),
    # so the setting is checked through default_threads() and the refusal of a bad value.
    hardware = nf.default_threads()
    assert hardware >= 1
    assert nf.set_default_threads(1) == 0
    try:
        assert nf.default_threads() == 1
        one = nf.simulate("point", str(tmp_path / "one"), rays=100_000)
    finally:
        assert nf.set_default_threads(0) == 1
    assert nf.default_threads() == hardware
    assert one.images > 0
    with pytest.raises(ValueError, match="threads"):
        nf.set_default_threads(5000)
    assert nf.default_threads() == hardware


def test_runtime_parity_irradiance_extent_and_transform(disk):
    # irradiance() at wall points facing the source against wall_irradiance at the same
    # points: the same integral over S by two rules (Gauss-Legendre cells of the S basis;
    # the wall's exact separable overlaps). Measured 4.6e-7 apart; asserted within 1e-5.
    lf, _, _ = disk
    xs = np.array([-0.2, 0.0, 0.15])
    ys = np.array([-0.1, 0.05])
    wall = lf.wall_irradiance(1.2, xs, ys)
    X, Y = np.meshgrid(xs, ys)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, 1.2)])
    normals = np.tile([0.0, 0.0, -1.0], (X.size, 1))
    e = lf.irradiance(pts, normals)
    np.testing.assert_allclose(e, wall.ravel(), rtol=1e-5)
    with pytest.raises(ValueError, match="normals"):
        lf.irradiance(pts, normals[:2])
    with pytest.raises(ValueError, match="channel"):
        lf.irradiance(pts, normals, 3)
    # The disk file's S plane is the rig's filter plane, 0.30 m from the source; its extent
    # holds the disk (r = 5 cm) and the 1e-3 support lies inside the extent.
    assert lf.s_distance == pytest.approx(0.30, abs=1e-12)
    x0, y0, x1, y1 = lf.extent_on_s()
    assert x0 < -0.05 and x1 > 0.05 and y0 < -0.05 and y1 > 0.05
    sx0, sy0, sx1, sy1 = lf.support_on_s(1e-3)
    assert x0 <= sx0 < sx1 <= x1 and y0 <= sy0 < sy1 <= y1
    covered = lf.covers_direction(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    assert covered.dtype == bool and covered.tolist() == [True, False]
    # A placement and its inverse: points and directions taken to the world and back land
    # where they started (1e-14: rounding); the optical axis +z points along `axis`; the
    # matrix rebuilds the same placement; a scaling matrix is refused.
    place = nf.LuminaireTransform.look_at([1.0, 2.0, 0.5], [0.0, -1.0, 1.0])
    o = np.array([[0.01, -0.02, 0.0]])
    d = np.array([[0.1, 0.05, 1.0]]) / np.linalg.norm([0.1, 0.05, 1.0])
    wo, wd = place.to_world_points(o), place.to_world_directions(d)
    np.testing.assert_allclose(place.to_luminaire_points(wo), o, atol=1e-14)
    np.testing.assert_allclose(place.to_luminaire_directions(wd), d, atol=1e-14)
    axis = place.to_world_directions(np.array([[0.0, 0.0, 1.0]]))[0]
    np.testing.assert_allclose(axis, np.array([0.0, -1.0, 1.0]) / np.sqrt(2), atol=1e-14)
    again = nf.LuminaireTransform.from_matrix(place.matrix())
    np.testing.assert_allclose(again.to_world_points(o), wo, atol=1e-14)
    with pytest.raises(ValueError):
        nf.LuminaireTransform.from_matrix([2.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])


@pytest.mark.skipif(os.environ.get("NEARFIELD_TEST_INSTALLED") != "1",
                    reason="scripts/test sets NEARFIELD_TEST_INSTALLED=1 after `pip install .`")
def test_the_installed_package_is_the_one_under_test():
    # scripts/test runs pytest against the package pip installed into the venv: the module
    # and its extension come from site-packages, not from the source tree or the build
    # folder, and the command-line tool is the venv's.
    import subprocess
    import sysconfig

    site = os.path.realpath(sysconfig.get_paths()["platlib"])
    assert os.path.realpath(nf.__file__).startswith(site), nf.__file__
    assert os.path.realpath(nf._nearfield.__file__).startswith(site), nf._nearfield.__file__
    tool = os.path.join(os.path.dirname(sys.executable), "nearfield")
    assert os.path.exists(tool)
    r = subprocess.run([tool, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "Usage: nearfield" in r.stdout
    assert subprocess.run([tool, "--version"], capture_output=True, text=True).stdout.strip() == "nearfield " + nf.__version__


def test_errors_carry_file_field_expected_found(tmp_path):
    # A bad file raises nearfield.Error naming the file; a bad argument raises ValueError
    # naming the field, what was expected and what was found (error.h's parts, as attributes).
    bad = tmp_path / "not.nfl"
    bad.write_bytes(b"not an OpenEXR file at all")
    with pytest.raises(nf.Error) as info:
        nf.LightField(str(bad))
    assert info.value.file == str(bad) and str(bad) in str(info.value)
    with pytest.raises(ValueError) as info:
        nf.set_default_threads(5000)
    assert (info.value.field, info.value.found) == ("threads", "5000")
    assert "1024" in info.value.expected and info.value.file == ""


def test_new_bindings_refuse_hostile_inputs(disk):
    # Wrong shapes raise ValueError naming the argument; a NaN point and a zero normal give
    # 0 (no surface to light), never NaN or a crash; a degenerate placement is refused.
    lf, _, _ = disk
    with pytest.raises(ValueError, match="points"):
        lf.irradiance(np.zeros((3, 2)), np.zeros((3, 3)))
    e = lf.irradiance(np.array([[np.nan, 0.0, 1.2], [0.0, 0.0, 1.2]]), np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 0.0]]))
    assert e.tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="directions"):
        lf.covers_direction(np.zeros(3))
    assert lf.covers_direction(np.array([[np.nan, 0.0, 1.0]])).tolist() == [False]
    with pytest.raises(ValueError):
        nf.LuminaireTransform.look_at([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        nf.LuminaireTransform.from_matrix([float("nan")] * 16)
    with pytest.raises(ValueError, match="points"):
        nf.LuminaireTransform().to_world_points(np.zeros((2, 4)))
