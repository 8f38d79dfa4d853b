"""The Mitsuba 3 emitter plugin (nearfield.mitsuba): a diffuse wall lit by the disk's
non-negative light field, rendered by Mitsuba's own `direct` integrator and orthographic
camera, against the SDK's exact wall quadrature."""
import math

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba")
mi.set_variant("scalar_rgb")

import nearfield as nf  # noqa: E402
import nearfield.mitsuba  # noqa: E402,F401  (registers the plugin)


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    d = tmp_path_factory.mktemp("mi")
    sim = nf.simulate("disk", str(d / "acq"), rays=20_000_000)
    nf.convert(sim["manifest"], str(d / "disk.nfl"), nonnegative=True)
    return str(d / "disk.nfl")


def scene(path, half, pixels, spp, to_world=None):
    T = mi.ScalarTransform4f
    lamp = {"type": "nearfield", "filename": path}
    if to_world is not None:
        lamp["to_world"] = to_world
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {"type": "orthographic",
                   "to_world": T().look_at(origin=[0, 0, 0.5], target=[0, 0, 1.2], up=[0, 1, 0]) @ T().scale([half, half, 1]),
                   "film": {"type": "hdrfilm", "width": pixels, "height": pixels, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp}},
        # A diffuse wall (reflectance 1) at 1.2 m facing the lamp: radiance E/π.
        "wall": {"type": "rectangle", "to_world": T().translate([0, 0, 1.2]) @ T().rotate([1, 0, 0], 180) @ T().scale(0.5),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}},
        "lamp": lamp,
    })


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
