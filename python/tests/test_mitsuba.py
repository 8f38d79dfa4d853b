"""The Mitsuba 3 emitter plugin (nearfield.mitsuba): a diffuse wall lit by the disk's
non-negative light field, rendered by Mitsuba's own `direct` integrator and orthographic
camera, against the SDK's exact wall quadrature."""
import importlib.util
import math
import re
import warnings

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba")
mi.set_variant("scalar_rgb")

import drjit as dr  # noqa: E402
import nearfield as nf  # noqa: E402
import nearfield.mitsuba  # noqa: E402,F401  (registers the plugin)

#: The vectorized variant tested here: LLVM (clang's libLLVM, scripts/install-deps).
VECTOR = "llvm_ad_rgb"


def use(variant):
    """Mitsuba's variant is process-wide: each test sets the one it renders in (and registers
    the plugin there)."""
    mi.set_variant(variant)
    nearfield.mitsuba.register()


@pytest.fixture(autouse=True)
def scalar_by_default():
    use("scalar_rgb")
    yield
    use("scalar_rgb")


@pytest.fixture(scope="module")
def disk_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("mi")
    sim = nf.simulate("disk", str(d / "acq"), rays=20_000_000)
    nf.convert(sim.manifest, str(d / "disk.nfl"), nonnegative=True)
    nf.convert(sim.manifest, str(d / "disk-signed.nfl"))
    return str(d / "disk.nfl"), str(d / "disk-signed.nfl")


@pytest.fixture(scope="module")
def disk(disk_files):
    return disk_files[0]


def scene(path, half, pixels, spp, to_world=None, centre=(0.0, 0.0), seed=0):
    """A diffuse wall at 1.2 m under the lamp, seen by an orthographic camera over the square
    of half-width `half` around `centre`; path None: Mitsuba's own area disk (r = 5 cm, L = 1)."""
    T = mi.ScalarTransform4f
    if path is None:
        lamp = {"type": "disk", "to_world": T().scale(0.05), "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 1.0}}}
    else:
        lamp = {"type": "nearfield", "filename": path}
    if to_world is not None:
        lamp["to_world"] = to_world
    return nearfield.mitsuba.wall_patch_scene(lamp, centre, half, pixels, spp, seed)


def pixel_means(lf, half, px, shift=0.0, sub=4):
    """E/π averaged over each pixel of the camera's square (sub × sub points a pixel)."""
    c = -half + (np.arange(px * sub) + 0.5) * 2 * half / (px * sub)
    e = lf.wall_irradiance(1.2, c - shift, c) / math.pi
    return e.reshape(px, sub, px, sub).mean(axis=(1, 3))


def test_wall_matches_the_quadrature(disk):
    half, px = 0.15, 12
    img = np.array(mi.render(scene(disk, half, px, 32)))[..., 0]
    e = pixel_means(nf.LightField(disk), half, px)
    # Non-negative file, wall facing the lamp: each NEE sample is exact at its point; what is
    # left is where Mitsuba's 32 samples a pixel fall in it (the file's E varies ~1 % from point
    # to point: acquisition noise). The image mean within 0.3 %; each pixel within 1.5 % of
    # the peak (the pixel values sorted: the comparison does not depend on image orientation).
    assert img.mean() == pytest.approx(e.mean(), rel=3e-3)
    assert np.max(np.abs(np.sort(img.ravel()) - np.sort(e.ravel()))) < 0.015 * e.max()


def test_to_world_moves_the_light(disk):
    # The lamp moved 0.3 m along x: the wall under the camera gets the light of x − 0.3.
    T = mi.ScalarTransform4f
    half, px = 0.1, 6
    img = np.array(mi.render(scene(disk, half, px, 16, T().translate([0.3, 0, 0]))))[..., 0]
    e = pixel_means(nf.LightField(disk), half, px, shift=0.3)
    assert img.mean() == pytest.approx(e.mean(), rel=5e-3)
    # Unmoved, the same wall is brighter by the ratio of E at the centre to E 0.3 m off axis.
    assert img.mean() < 0.95 * pixel_means(nf.LightField(disk), half, px).mean()


def test_emitter_reports_bounds_and_refuses_bad_files(tmp_path):
    with pytest.raises(Exception):
        mi.load_dict({"type": "scene", "lamp": {"type": "nearfield"}})
    bad = tmp_path / "bad.nfl"
    bad.write_bytes(b"not a light field")
    with pytest.raises(Exception, match="bad.nfl"):
        mi.load_dict({"type": "scene", "lamp": {"type": "nearfield", "filename": str(bad)}})


def per_sample_variance(path, centre):
    """Variance of one sample's pixel value over a 1 cm patch of the wall (E constant there to
    1e-4): one sample a pixel, 48 × 48 pixels."""
    img = np.array(mi.render(scene(path, 0.005, 48, 1, centre=centre, seed=3)))[..., 0]
    return img.var(), img.mean()


def test_variance_against_mitsubas_area_disk(disk_files):
    # Per-sample variance of the wall's radiance at 1.2 m, 10 cm off axis, against Mitsuba's
    # own disk area light (area sampling of the disk) on the same pixels.
    nonneg, signed = disk_files
    ref_var, ref_mean = per_sample_variance(None, (0.1, 0.0))
    nn_var, nn_mean = per_sample_variance(nonneg, (0.1, 0.0))
    sg_var, sg_mean = per_sample_variance(signed, (0.1, 0.0))
    ratio_nn, ratio_sg = nn_var / ref_var, sg_var / ref_var
    print(f"per-sample variance / Mitsuba area disk: non-negative file {ratio_nn:.3g}, signed exact dual {ratio_sg:.3g}")
    # The non-negative file's NEE is exact per sample: far below the area light's variance
    # (the issue's bound: at most 10x). The signed file pays for its sign (measured ~1e4).
    assert ratio_nn < 10
    assert ratio_nn < 0.1
    assert ratio_sg > 10
    # The same radiance: the area disk is the closed form, the files its measurement (0.5 %).
    assert nn_mean == pytest.approx(ref_mean, rel=5e-3)


def test_headlight_wall_at_256_spp(headlight_nonnegative):
    # The headlight (small preset, non-negative file) at 1.2 m through Mitsuba at 256 samples a
    # pixel, over the beam's part of the wall: within 0.5 % RMS of the peak of the quadrature.
    path = headlight_nonnegative
    half, px, centre = 0.3, 16, (0.0, -0.1)
    img = np.array(mi.render(scene(path, half, px, 256, centre=centre)))[..., 0]
    lf = nf.LightField(path)
    sub = 4
    cx = centre[0] - half + (np.arange(px * sub) + 0.5) * 2 * half / (px * sub)
    cy = centre[1] - half + (np.arange(px * sub) + 0.5) * 2 * half / (px * sub)
    e = (lf.wall_irradiance(1.2, cx, cy) / math.pi).reshape(px, sub, px, sub).mean(axis=(1, 3))
    # Mitsuba's look_at camera: +z forward, +y up, +x to the left (x = up × forward); its image
    # rows run top to bottom and columns left to right, so both axes reverse the wall's order.
    img = img[::-1, ::-1]
    rms = np.sqrt(np.mean((img - e) ** 2)) / e.max()
    print(f"headlight at 1.2 m, 256 spp: RMS {100 * rms:.3f} % of the peak")
    assert rms < 5e-3


def closed_form_pixels(half, px, sub=4):
    """The disk's closed form (r = 5 cm, L = 1, wall at 1.2 m), E/π averaged over each pixel."""
    c = -half + (np.arange(px * sub) + 0.5) * 2 * half / (px * sub)
    rho = np.hypot(*np.meshgrid(c, c))
    e = nf.disk_irradiance(0.05, 1.0, 1.2, rho.ravel()).reshape(rho.shape) / math.pi
    return e.reshape(px, sub, px, sub).mean(axis=(1, 3))


def z_score(img, ref):
    """The image's mean residual against `ref` in units of its standard error, from the
    pixels' scatter (each pixel an independent 64-sample estimate)."""
    r = (img - ref).ravel()
    return r.mean() / (r.std(ddof=1) / math.sqrt(r.size))


@pytest.mark.parametrize("variant", ["scalar_rgb", VECTOR])
def test_direct_64_spp_is_unbiased(disk_files, variant):
    # Mitsuba's `direct` integrator at 64 spp on the disk's wall at 1.2 m (24 x 24 pixels over
    # ±15 cm, the wall facing the lamp). Each pixel's 64-sample mean is an independent
    # estimate, so the image's mean residual over its standard error is a z-score. In the
    # vectorized variant the emitter's default is the cached sampler, in scalar the exact one.
    use(variant)
    nonneg, signed = disk_files
    half, px = 0.15, 24
    closed = closed_form_pixels(half, px)
    for path in (nonneg, signed):
        # The signed file's negative samples are accumulated as they are (Mitsuba's ImageBlock
        # only warns about them, one line each): its warnings are silenced for this render,
        # and so is the emitter's own about the signed file (Mitsuba's log in C++, a Python
        # warning from the Python emitter): test_signed_file_warns_and_names_nonnegative
        # asserts that one.
        mi.set_log_level(mi.LogLevel.Error)
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=r".*is a signed light field", category=UserWarning)
                img = np.array(mi.render(scene(path, half, px, 64, seed=11)))[..., 0]
        finally:
            mi.set_log_level(mi.LogLevel.Warn)
        quad = pixel_means(nf.LightField(path), half, px)
        z_quad, z_closed = z_score(img, quad), z_score(img, closed)
        err_closed = img.mean() / closed.mean() - 1
        print(f"{variant} {path.rsplit('/', 1)[-1]}: z against the quadrature {z_quad:+.2f}, against the "
              f"closed form {z_closed:+.2f}; mean {100 * err_closed:+.3f} % of the closed form")
        # Unbiased estimator of the file's light: within 3σ of its exact quadrature.
        assert abs(z_quad) < 3
        if path == signed:
            # The signed file's per-sample noise (~1e4 x the area light's) dwarfs the file's
            # own error against the disk: within 3σ of the closed form as well.
            assert abs(z_closed) < 3
        else:
            # The non-negative file's NEE is nearly noise-free, so its 3σ is far smaller than
            # the file's measurement error: the image mean against the closed form within
            # that error instead (0.5 %, the rig's accuracy for this preset).
            assert abs(err_closed) < 5e-3


def native_expected():
    """The build compiles the C++ emitter wherever its Python has Mitsuba and nanobind
    (plugins/mitsuba/CMakeLists.txt): the tests' interpreter is that Python."""
    return importlib.util.find_spec("nanobind") is not None


@pytest.mark.parametrize("native", [False, True])
def test_signed_file_warns_and_names_nonnegative(disk_files, native, capfd):
    # The Python emitter warns through Python's warnings, the C++ one through Mitsuba's log.
    if native and not native_expected():
        pytest.skip("this build has no C++ emitter (no nanobind in the build's Python)")
    _, signed = disk_files
    nearfield.mitsuba.register("scalar_rgb", native=native)
    if native:
        capfd.readouterr()
        mi.load_dict({"type": "scene", "lamp": {"type": "nearfield", "filename": signed}})
        out = capfd.readouterr()
        assert "WARN" in out.out + out.err and "--nonnegative" in out.out + out.err
    else:
        with pytest.warns(UserWarning, match="--nonnegative"):
            mi.load_dict({"type": "scene", "lamp": {"type": "nearfield", "filename": signed}})


def test_scalar_rgb_renders_with_the_cpp_emitter():
    # Where the build has it, `nearfield` in scalar_rgb is the C++ emitter (no Python call a
    # sample); vectorized and spectral variants keep the Python one.
    if not native_expected():
        pytest.skip("this build has no C++ emitter (no nanobind in the build's Python)")
    assert nearfield.mitsuba.native_status("scalar_rgb") == (True, "")
    assert not nearfield.mitsuba.native_status(VECTOR)[0]
    assert not nearfield.mitsuba.native_status("scalar_spectral")[0]
    with pytest.raises(ImportError, match="C\\+\\+ emitter"):
        nearfield.mitsuba.register(VECTOR, native=True)
    mi.set_variant("scalar_rgb")


def test_an_unusable_cpp_emitter_warns_once_and_the_python_one_serves(monkeypatch):
    # A C++ emitter built against another Mitsuba is not loaded: the Python emitter serves
    # scalar_rgb, and the user is told once why and what to do; a build without one is silent.
    monkeypatch.setattr(nearfield.mitsuba, "_native", {"lib": None, "why": "compiled against Mitsuba 0.0.1, this is "
                                                       f"{mi.__version__}"})
    with pytest.warns(UserWarning, match="rebuild nearfield against this Mitsuba"):
        assert nearfield.mitsuba.register("scalar_rgb") is not None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert nearfield.mitsuba.register("scalar_rgb") is not None  # no second warning
    monkeypatch.setattr(nearfield.mitsuba, "_native", {"lib": None, "why": "not built (no Mitsuba in the build)"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert nearfield.mitsuba.register("scalar_rgb") is not None
    assert not nearfield.mitsuba.native_status("scalar_rgb")[0]


def test_native_status_carries_the_layout_probe(monkeypatch):
    # native_status() said True as soon as the library loaded, before the layout probe that
    # register() runs; and a probe that threw was reported as a layout difference.
    class Lib:
        def __init__(self, rc):
            self.rc, self.registered = rc, 0

        def nearfield_mitsuba_probe(self, name):
            assert name == b"scalar_rgb"
            return self.rc

        def nearfield_mitsuba_error(self):
            return b"Properties::set threw"

        def nearfield_mitsuba_register(self, name):
            self.registered += 1
            return 0

    for rc, why in ((1, r"layout of Mitsuba's records differs .*compile flags"),
                    (2, r"layout probe failed: Properties::set threw")):
        lib = Lib(rc)
        monkeypatch.setattr(nearfield.mitsuba, "_native", {"lib": lib, "why": ""})
        ok, reason = nearfield.mitsuba.native_status("scalar_rgb")
        assert not ok and re.search(why, reason), reason
        with pytest.warns(UserWarning, match=why):
            assert nearfield.mitsuba.register("scalar_rgb") is not None  # the Python emitter
        assert lib.registered == 0
    lib = Lib(0)
    monkeypatch.setattr(nearfield.mitsuba, "_native", {"lib": lib, "why": ""})
    assert nearfield.mitsuba.native_status("scalar_rgb") == (True, "")
    monkeypatch.undo()
    nearfield.mitsuba.register("scalar_rgb")  # the real emitter back for the other tests
    mi.set_variant("scalar_rgb")


@pytest.mark.parametrize("sampler", ["exact", "cached"])
def test_cpp_and_python_emitters_render_the_same_image(disk, sampler):
    # Both call the same LightSource with the same uniforms (Mitsuba's sampler, one seed):
    # NEE on the wall, and the camera looking into the lamp's surface (eval), agree to float
    # rounding (Mitsuba's records are float32).
    if not native_expected():
        pytest.skip("this build has no C++ emitter (no nanobind in the build's Python)")
    T = mi.ScalarTransform4f
    lamp = {"type": "nearfield", "filename": disk, "sampler": sampler}
    eye = {"type": "scene", "integrator": {"type": "path", "max_depth": 1},
           "sensor": {"type": "perspective", "fov": 30, "to_world": T().look_at(origin=[0.05, 0, 1], target=[0, 0, 0], up=[0, 1, 0]),
                      "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
                      "sampler": {"type": "independent", "sample_count": 4}},
           "lamp": nearfield.mitsuba.lamp(disk, sampler=sampler)}
    images = {}
    for native in (True, False):
        nearfield.mitsuba.register("scalar_rgb", native=native)
        wall = np.array(mi.render(nearfield.mitsuba.wall_patch_scene(lamp, (0.05, 0.0), 0.15, 12, 4, 7)))
        images[native] = wall, np.array(mi.render(mi.load_dict(eye)))
    for a, b in zip(images[True], images[False]):
        print(f"{sampler}: C++ / Python images, largest relative difference "
              f"{np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-30)):.2g}")
        assert a.mean() > 0
        assert np.allclose(a, b, rtol=1e-4, atol=1e-6 * a.max())


def test_vectorized_variant_calls_the_sdk_once_per_wavefront(disk, monkeypatch):
    # In a vectorized variant a render's emitter samples reach the plugin as whole wavefronts:
    # here one sample_direction call for all 24 x 24 x 4 lanes, not one per lane.
    use(VECTOR)
    calls = []
    sc = scene(disk, 0.15, 24, 4)
    lamp = [e for e in sc.emitters()][0]
    original = lamp.ls.sample_li

    class Counting:
        def __getattr__(self, name):
            return getattr(original.__self__, name)

        def sample_li(self, x, u, threads=0):
            calls.append(len(x))
            return original(x, u, threads=threads)

    lamp.ls = Counting()
    img = np.array(mi.render(sc))[..., 0]
    assert calls == [24 * 24 * 4]
    assert img.mean() > 0


def test_symbolic_recording_is_refused_with_advice(disk):
    # The SDK runs on evaluated numpy rows: a call recorded symbolically cannot be served, and
    # the error says which Dr.Jit flag to turn off.
    use(VECTOR)
    sc = scene(disk, 0.15, 8, 1)
    dr.set_flag(dr.JitFlag.SymbolicCalls, True)
    try:
        with pytest.raises(Exception) as raised:
            mi.render(sc)
    finally:
        dr.set_flag(dr.JitFlag.SymbolicCalls, False)
    # Mitsuba re-raises it from its render operation: the plugin's message is in the chain.
    chain, e = [], raised.value
    while e is not None:
        chain.append(str(e))
        e = e.__cause__ or e.__context__
    assert any("nearfield emitter" in m and "SymbolicCalls" in m for m in chain), chain


@pytest.mark.parametrize("variant", ["scalar_spectral", "llvm_ad_mono"])
def test_spectral_and_mono_variants_match_mitsubas_area_disk(disk, variant):
    # In spectral and monochrome variants the grey light field is a constant spectrum, as
    # Mitsuba's own area disk with a uniform radiance of 1 is: both render the same wall (the
    # file's measurement error, 0.5 %, between them), whatever the variant makes of colour.
    use(variant)
    T = mi.ScalarTransform4f
    area = {"type": "disk", "to_world": T().scale(0.05),
            "emitter": {"type": "area", "radiance": {"type": "uniform", "value": 1.0}}}
    half, px = 0.15, 12
    ref = np.array(mi.render(nearfield.mitsuba.wall_patch_scene(area, (0, 0), half, px, 16, 1)))
    img = np.array(mi.render(nearfield.mitsuba.wall_patch_scene({"type": "nearfield", "filename": disk}, (0, 0), half, px, 16, 1)))
    assert img.shape == ref.shape
    assert img.mean() == pytest.approx(ref.mean(), rel=5e-3)


def image_z(a, b):
    """z-score of the mean difference of two independent renders of one image."""
    d = (a - b).ravel()
    return d.mean() / (d.std(ddof=1) / math.sqrt(d.size))


@pytest.mark.parametrize("variant", ["scalar_rgb", VECTOR])
def test_particle_tracer_agrees_with_the_path_tracer(disk, variant):
    # Light tracing (`ptracer`: sample_ray, sample_wavelengths, the camera connection) and
    # path tracing (NEE) of the disk's wall at 1.2 m through a perspective camera: the same
    # image within 3σ of the particle tracer's noise. 16 x 16 pixels over ±15 cm.
    use(variant)
    half, px = 0.15, 16
    lamp = {"type": "nearfield", "filename": disk}
    path = np.array(mi.render(nearfield.mitsuba.wall_patch_scene(
        lamp, (0, 0), half, px, 64, 3, integrator={"type": "path", "max_depth": 2}, camera="perspective")))[..., 0]
    light = np.array(mi.render(nearfield.mitsuba.wall_patch_scene(
        lamp, (0, 0), half, px, 1024, 4, integrator={"type": "ptracer", "max_depth": 2}, camera="perspective")))[..., 0]
    z = image_z(light, path)
    print(f"{variant}: ptracer/path {light.mean() / path.mean():.4f}, z {z:+.2f}")
    assert abs(z) < 3
    assert light.mean() == pytest.approx(path.mean(), rel=0.05)


def glossy_plate_scene(disk, emitter_samples, bsdf_samples, seed):
    """A rough metal plate at z = 1 m facing the lamp (the lamp with its emitting surface,
    nearfield.mitsuba.lamp: the file's S rectangle at z = 0.3 m), seen from beside the beam
    where the plate mirrors the lamp: the camera at (0.3, 0, 0.5), beyond S (the space
    between the source and S is the luminaire as measured), looking at (0.2, 0, 1), 16 x 16
    pixels over 4°."""
    T = mi.ScalarTransform4f
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": emitter_samples, "bsdf_samples": bsdf_samples},
        "sensor": {"type": "perspective", "fov": 4,
                   "to_world": T().look_at(origin=[0.3, 0, 0.5], target=[0.2, 0, 1], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 16, "height": 16, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 256, "seed": seed}},
        "plate": {"type": "rectangle", "to_world": T().translate([0, 0, 1]) @ T().rotate([1, 0, 0], 180) @ T().scale(0.5),
                  "bsdf": {"type": "roughconductor", "material": "Al", "alpha": 0.2}},
        "lamp": nearfield.mitsuba.lamp(disk),
    })


@pytest.mark.parametrize("variant", ["scalar_rgb", VECTOR])
def test_glossy_reflection_converges_by_nee_and_by_bsdf_sampling(disk, variant):
    # The lamp's emitting surface: BSDF-sampled rays that hit it see li (eval), next-event
    # estimation samples it with pdf_li; the plate's reflection of the lamp by each strategy
    # alone and by both with MIS: the same image within 3σ (scalar_rgb: the C++ emitter).
    use(variant)
    nee = np.array(mi.render(glossy_plate_scene(disk, 1, 0, 1)))[..., 0]
    bsdf = np.array(mi.render(glossy_plate_scene(disk, 0, 1, 2)))[..., 0]
    mis = np.array(mi.render(glossy_plate_scene(disk, 1, 1, 3)))[..., 0]
    print(f"glossy plate: NEE {nee.mean():.5g}, BSDF {bsdf.mean():.5g}, MIS {mis.mean():.5g}; "
          f"z {image_z(bsdf, nee):+.2f}, {image_z(mis, nee):+.2f}")
    assert nee.mean() > 0
    assert abs(image_z(bsdf, nee)) < 3
    assert abs(image_z(mis, nee)) < 3
    assert bsdf.mean() == pytest.approx(nee.mean(), rel=0.05)


@pytest.mark.parametrize("variant", ["scalar_rgb", VECTOR])
def test_the_camera_sees_the_lamp(disk, variant):
    # Looking into the lamp from 1 m on its axis (the emitting surface of lamp()): the central
    # pixels show the file's radiance along their rays (li), within 1 % (a pixel averages its
    # footprint: 0.2° across).
    use(variant)
    T = mi.ScalarTransform4f
    px, fov = 8, 1.6
    sc = mi.load_dict({
        "type": "scene", "integrator": {"type": "path", "max_depth": 1},
        "sensor": {"type": "perspective", "fov": fov, "to_world": T().look_at(origin=[0, 0, 1], target=[0, 0, 0], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": px, "height": px, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 16}},
        "lamp": nearfield.mitsuba.lamp(disk)})
    img = np.array(mi.render(sc))[..., 0]
    ls = nf.LightSource(nf.LightField(disk))
    li = ls.li(np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, -1.0]]))[0]
    centre = img[px // 2 - 1:px // 2 + 1, px // 2 - 1:px // 2 + 1]
    assert li > 0.5
    assert np.allclose(centre, li, rtol=0.01)


def test_the_helpers_refuse_plain_values_they_cannot_use_by_name():
    # Found by the hostile-value sweep: lamp(to_world=nan) raised AttributeError, lamp took
    # any sampler, register(nan) "argument of type 'float' is not iterable", and
    # wall_patch_scene passed every number on to Mitsuba's parser (RuntimeError).
    lamp = {"type": "nearfield", "filename": "x.nfl"}
    with pytest.raises(TypeError, match=r"lamp: to_world must be a mitsuba\.ScalarTransform4f or None, not float"):
        nearfield.mitsuba.lamp("x.nfl", to_world=math.nan)
    with pytest.raises(TypeError, match=r"lamp: sampler must be 'exact', 'cached' or None, not float"):
        nearfield.mitsuba.lamp("x.nfl", sampler=math.nan)
    with pytest.raises(ValueError, match=r"field 'li sampling'.*found fast"):
        nearfield.mitsuba.lamp("x.nfl", sampler="fast")
    with pytest.raises(TypeError, match=r"lamp: filename must be the \.nfl file's path, not int"):
        nearfield.mitsuba.lamp(0)
    with pytest.raises(TypeError, match=r"register: variant must be a Mitsuba variant's name"):
        nearfield.mitsuba.register(1.5)
    with pytest.raises(ValueError, match=r"register: variant 'a\\x01b' is not one of this Mitsuba's"):
        nearfield.mitsuba.register("a\x01b")
    call = "nearfield.mitsuba.wall_patch_scene"
    with pytest.raises(ValueError, match=call + r": pixels must be a whole number in \[1, 8192\], found -1"):
        nearfield.mitsuba.wall_patch_scene(lamp, pixels=-1)
    with pytest.raises(TypeError, match=call + r": spp must be a whole number .*not float nan"):
        nearfield.mitsuba.wall_patch_scene(lamp, spp=math.nan)
    with pytest.raises(ValueError, match=call + r": half must be a finite number .*found nan"):
        nearfield.mitsuba.wall_patch_scene(lamp, half=math.nan)
    with pytest.raises(TypeError, match=call + r": centre must be a pair"):
        nearfield.mitsuba.wall_patch_scene(lamp, centre=[])
    with pytest.raises(TypeError, match=call + r": lamp must be an emitter's scene dict"):
        nearfield.mitsuba.wall_patch_scene(0.0)
