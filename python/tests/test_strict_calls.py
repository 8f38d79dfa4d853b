"""Every public call as strict as the readers (issue 33), through the Python package: values
refused by a named field where they enter (a NUL in a path, a size of -1, a NaN angle), the
right finite answer where there is one (irradiance at z = 1e300), requests sized before they
allocate (export_tm25 of 10^13 rays, a 1e-6° grid), errors that are text (read_ies on a
binary file), and a progress handler's exception, KeyboardInterrupt included, raised from the
call it stopped, with nothing written."""
import math
import os

import numpy as np
import pytest

import nearfield as nf
import nearfield.progress


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    d = tmp_path_factory.mktemp("strict")
    sim = nf.simulate("disk", str(d / "acq"), rays=20_000)
    nf.convert(sim.manifest, str(d / "F.nfl"))
    return nf.LightField(str(d / "F.nfl")), d


def test_a_nul_byte_in_a_path_is_refused_by_name(disk, tmp_path):
    lf, d = disk
    with pytest.raises(ValueError, match=r"field 'the \.nfl file'.*a path without NUL bytes, "
                                         r"found '.*F\.nfl\\x00\.bak' \(a NUL byte at position"):
        nf.LightField(str(d / "F.nfl") + "\0.bak")
    out = str(tmp_path / "x.ies")
    with pytest.raises(ValueError, match=r"field 'the IES file'.*NUL byte at position"):
        lf.export_ies(out + "\0.txt", nf.IesExportOptions(efficacy_lm_per_w=683))
    with pytest.raises(ValueError, match=r"field 'IES file'.*NUL byte"):
        nf.read_ies(out + "\0")
    assert os.listdir(tmp_path) == []  # neither x.ies nor anything else written


def test_read_ies_on_a_binary_file_is_a_parse_error_naming_the_file(tmp_path):
    # Bytes that are not UTF-8 in the quoted line once made the message undecodable.
    p = tmp_path / "lamp.ies"
    p.write_bytes(b"IESNA:LM-63-2002\n[TEST\xff\xfe\x00\x01\x89PNG\n")
    with pytest.raises(nf.Error) as e:
        nf.read_ies(str(p))
    assert e.value.file == str(p)
    assert "keyword without closing bracket" in str(e.value)
    assert e.value.found == "[TEST\\xff\\xfe\\x00\\x01\\x89PNG"
    p.write_bytes(bytes(range(256)) * 64)
    with pytest.raises(nf.Error, match="lamp.ies"):
        nf.read_ies(str(p))


def test_simulate_refuses_a_size_or_strength_it_cannot_use(tmp_path):
    for size in (-1.0, 0.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="field 'disk radius'.*finite value > 0 m"):
            nf.simulate("disk", str(tmp_path / "a"), size=size, rays=1000)
    with pytest.raises(ValueError, match="field 'radiance'"):
        nf.simulate("disk", str(tmp_path / "a"), strength=-1, rays=1000)
    with pytest.raises(ValueError, match="field 'intensity'"):
        nf.simulate("point", str(tmp_path / "a"), strength=0.0, rays=1000)
    with pytest.raises(ValueError, match="field 'size': .*no size for a 'point' luminaire"):
        nf.simulate("point", str(tmp_path / "a"), size=0.1, rays=1000)
    assert not (tmp_path / "a").exists()


def test_irradiance_far_away_is_finite_and_follows_the_inverse_square_law(disk):
    lf, _ = disk
    I = lf.intensity([[0.0, 0.0, 1.0]])[0]  # exact; irradiance is a quadrature (0.3% off here)
    assert I > 0
    z = [1e6, 1e100, 1e300]
    e = lf.irradiance([[0.0, 0.0, v] for v in z], [[0.0, 0.0, -1.0]] * 3)
    assert e[0] * 1e12 == pytest.approx(I, rel=1e-2)
    assert e[1] * 1e200 == pytest.approx(e[0] * 1e12, rel=1e-5)
    assert e[2] == 0.0  # I/z² = ~1e-600: 0 in double, not NaN


def test_make_wall_refuses_a_nan_angle():
    for a in (math.nan, 90.0, -1.0):
        with pytest.raises(ValueError, match="field 'wall half angle'.*in \\(0, 80\\] deg"):
            nf.make_wall(1.0, a)


def test_requests_are_sized_before_they_allocate(disk, tmp_path):
    lf, _ = disk
    out = str(tmp_path / "rays.tm25ray")
    with pytest.raises(ValueError, match=r"field 'rays'.*expected a request of at most \d+ bytes"
                                         r".*found 10000000000000 rays of 7 floats "
                                         r"\(280000000000000 bytes\)"):
        lf.export_tm25(out, 10**13, allow_signed=True)
    with pytest.raises(ValueError, match=r"field 'c_step_deg x gamma_step_deg'.*directions"):
        nf.intensity_grid(lf, 1e-6, 1e-6)
    with pytest.raises(ValueError, match=r"field 'IES grid'.*directions"):
        lf.export_ies(str(tmp_path / "x.ies"),
                      nf.IesExportOptions(efficacy_lm_per_w=683, c_step_deg=1e-6,
                                          gamma_step_deg=1e-6))
    assert os.listdir(tmp_path) == []


def test_an_efficacy_given_is_shown_as_given(disk, tmp_path):
    lf, _ = disk
    with pytest.raises(ValueError, match=r"field 'efficacy'.*found none given"):
        lf.export_ies(str(tmp_path / "x.ies"))
    with pytest.raises(ValueError, match=r"field 'efficacy'.*found 0$"):
        lf.export_ies(str(tmp_path / "x.ies"), nf.IesExportOptions(efficacy_lm_per_w=0))
    with pytest.raises(ValueError, match=r"field 'efficacy'.*found 0$"):
        lf.export_eulumdat(str(tmp_path / "x.ldt"), nf.EulumdatExportOptions(efficacy_lm_per_w=0))
    assert nf.IesExportOptions().efficacy_lm_per_w is None


class Stop(Exception):
    pass


@pytest.mark.parametrize("exc", [Stop, KeyboardInterrupt])
def test_an_exception_in_the_progress_handler_stops_the_call_and_is_raised(tmp_path, exc):
    calls = []

    def handler(report):
        calls.append(report)
        raise exc("from the handler")

    nf.set_progress_handler(handler)
    try:
        with pytest.raises(exc, match="from the handler"):
            nf.simulate("point", str(tmp_path / "acq"), rays=2_000_000)
    finally:
        nf.set_progress_handler(None)
    assert len(calls) == 1
    assert not (tmp_path / "acq" / "manifest.json").exists()


def test_exports_report_progress_and_stop_when_the_handler_raises(disk, tmp_path):
    lf, _ = disk
    seen = []
    nf.set_progress_handler(seen.append)
    try:
        lf.export_ies(str(tmp_path / "a.ies"), nf.IesExportOptions(efficacy_lm_per_w=683))
        lf.export_tm25(str(tmp_path / "a.tm25ray"), 100_000, allow_signed=True)
    finally:
        nf.set_progress_handler(None)
    assert {r.what for r in seen} >= {"intensity", "export TM-25"}
    final = [r for r in seen if r.what == "export TM-25" and r.final]
    assert len(final) == 1 and final[0].done == final[0].total == 100_000

    def stop(report):
        raise KeyboardInterrupt("Ctrl-C in the handler")

    nf.set_progress_handler(stop)
    try:
        with pytest.raises(KeyboardInterrupt):
            lf.export_ies(str(tmp_path / "b.ies"),
                          nf.IesExportOptions(efficacy_lm_per_w=683, c_step_deg=1,
                                              gamma_step_deg=1))
        with pytest.raises(KeyboardInterrupt):
            lf.export_tm25(str(tmp_path / "b.tm25ray"), 100_000, allow_signed=True)
        with pytest.raises(KeyboardInterrupt):
            nf.intensity_grid(lf, 1, 1)
    finally:
        nf.set_progress_handler(None)
    assert not (tmp_path / "b.ies").exists() and not (tmp_path / "b.tm25ray").exists()


# What the hostile-value sweep (test_hostile_sweep.py) found, one test per fix.

def test_an_empty_path_is_refused_by_name(disk, tmp_path):
    lf, _ = disk
    # "cannot open: No such file or directory" named no file.
    with pytest.raises(ValueError, match=r"^field 'the \.nfl file': invalid argument: expected a "
                                         r"path, found an empty one$"):
        nf.LightField("")
    with pytest.raises(ValueError, match=r"field 'IES file'.*found an empty one"):
        nf.read_ies("")
    with pytest.raises(ValueError, match=r"field 'the output'.*found an empty one"):
        lf.export_ies("", nf.IesExportOptions(efficacy_lm_per_w=683))


def test_disk_irradiance_refuses_what_is_not_a_disk_and_is_finite_at_any_scale():
    with pytest.raises(ValueError, match=r"field 'disk radius'.*finite value > 0 m, found nan"):
        nf.disk_irradiance(math.nan, 1.0, 1.2, [0.0])
    with pytest.raises(ValueError, match=r"field 'distance'.*found inf"):
        nf.disk_irradiance(0.05, 1.0, math.inf, [0.0])
    with pytest.raises(ValueError, match=r"field 'rho'"):
        nf.disk_irradiance(0.05, 1.0, 1.2, [0.0, math.nan])
    # 1e300 m gave NaN: an infinite disk just in front gives pi L, one infinitely far 0.
    assert nf.disk_irradiance(1e300, 2.0, 1.2, [0.0])[0] == pytest.approx(2 * math.pi)
    assert nf.disk_irradiance(0.05, 1.0, 1e300, [0.0])[0] == 0.0


def test_intensity_of_a_huge_direction_and_irradiance_with_an_infinite_normal(disk):
    lf, _ = disk
    one = lf.intensity([[0.1, 0.0, 1.0]])[0]
    assert one > 0
    # length() overflowed to inf: the intensity was inf.
    assert lf.intensity([[1e299, 0.0, 1e300]])[0] == pytest.approx(one, rel=1e-12)
    with pytest.raises(ValueError, match=r"field 'normal'.*a finite unit vector, found "
                                         r"\(-inf, -inf, -inf\)"):
        lf.irradiance([[0.0, 0.0, 1.2]], [[-math.inf] * 3])


def test_sample_photons_sizes_its_arrays_before_numpy_does(disk):
    lf, _ = disk
    # numpy's "negative dimensions are not allowed" named nothing.
    with pytest.raises(ValueError, match=r"field 'n'.*found 18446744073709551615 photons"):
        lf.sample_photons(2**64 - 1)


def test_transforms_refuse_points_that_are_not_finite():
    t = nf.LuminaireTransform.look_at((0.0, 1.0, 2.0), (0.0, 0.0, -1.0))
    # inf · 0 in the matrix product made NaN.
    with pytest.raises(ValueError, match=r"field 'points'.*finite coordinates, found "
                                         r"\(0, inf, 0\) in row 1"):
        t.to_world_points([[0.0, 0.0, 0.0], [0.0, math.inf, 0.0]])
    with pytest.raises(ValueError, match=r"field 'directions'.*\(nan, 0, 1\) in row 0"):
        t.to_luminaire_directions([[math.nan, 0.0, 1.0]])


def test_a_flux_tolerance_no_table_can_meet_is_refused_at_once(disk, tmp_path):
    lf, _ = disk
    # 1e-300 ran every rung of the ladder for minutes before refusing.
    for tol in (1e-300, math.inf, 2.0):
        with pytest.raises(ValueError, match=r"field 'flux tolerance'.*a fraction in \[1e-6, 1\]"):
            lf.export_ies(str(tmp_path / "x.ies"),
                          nf.IesExportOptions(efficacy_lm_per_w=683, flux_tolerance=tol))
        with pytest.raises(ValueError, match=r"field 'flux tolerance'"):
            lf.export_eulumdat(str(tmp_path / "x.ldt"),
                               nf.EulumdatExportOptions(efficacy_lm_per_w=683, flux_tolerance=tol))
    assert os.listdir(tmp_path) == []


def test_projection_settings_given_are_checked_even_with_the_projection_off(disk, tmp_path):
    _, d = disk
    # The default RL solver has no tolerance: a NaN one was accepted.
    with pytest.raises(ValueError, match=r"field 'tolerance'.*a finite value > 0, found nan"):
        nf.convert(str(d / "acq" / "manifest.json"), str(tmp_path / "c.nfl"), tolerance=math.nan)
    with pytest.raises(ValueError, match=r"field 'tolerance'"):
        nf.convert(str(d / "acq" / "manifest.json"), str(tmp_path / "c.nfl"),
                   nf.ConvertOptions(nonnegative=True,
                                     nonnegative_settings=nf.NonnegativeSettings(tolerance=math.nan)))
    assert os.listdir(tmp_path) == []


def test_rig_lengths_that_are_not_finite_are_refused_by_name(tmp_path):
    # A NaN slide range was written into the manifest as `nan`: the converter's JSON reader
    # then failed with a bare parse error (RuntimeError).
    with pytest.raises(ValueError, match=r"field 'slide_range'.*a finite length > 0 m, found nan"):
        nf.simulate("disk", str(tmp_path / "a"), rays=1000, slide_range=math.nan)
    with pytest.raises(ValueError, match=r"field 'screen_spacing'.*found nan"):
        nf.simulate("disk", str(tmp_path / "a"), rays=1000, screen_spacing_m=math.nan)
    assert not (tmp_path / "a").exists()


def test_a_wall_map_no_function_can_read_is_refused_by_member(disk, tmp_path):
    lf, _ = disk
    w = lf.wall(nf.make_wall(1.2, 20.0, 9))
    bad = lf.wall(nf.make_wall(1.2, 20.0, 9))
    bad.values = w.values * math.inf  # the PNG writer crashed on it (SIGSEGV)
    with pytest.raises(ValueError, match=r"field 'wall\.values'.*finite values, found inf at row 0"):
        nf.write_wall_map(str(tmp_path), bad)
    with pytest.raises(ValueError, match=r"field 'b\.values'"):
        nf.compare_walls(w, bad, 20.0)
    bad = lf.wall(nf.make_wall(1.2, 20.0, 9))
    bad.distance_m = math.nan  # was written into the EXR
    with pytest.raises(ValueError, match=r"field 'wall\.distance_m'.*found nan"):
        nf.write_wall_map(str(tmp_path), bad)
    bad = lf.wall(nf.make_wall(1.2, 20.0, 9))
    bad.units = "lux\x01"
    with pytest.raises(ValueError, match=r"field 'wall\.units'.*'radiometric' or 'photometric'"):
        nf.write_wall_map(str(tmp_path), bad)
    with pytest.raises(ValueError, match=r"field 'title'.*character code 1 at position 1"):
        nf.write_wall_map(str(tmp_path), w, "a\x01b")
    with pytest.raises(ValueError, match=r"field 'title'"):
        nf.write_difference_map(str(tmp_path), w, w, "a\nb")
    assert os.listdir(tmp_path) == []


def test_a_field_set_to_the_wrong_type_is_named():
    # pybind11's own message began "(): incompatible function arguments", naming no field.
    with pytest.raises(TypeError, match=r"^IesExportOptions\.c_step_deg: "):
        nf.IesExportOptions(c_step_deg="abc")
    o = nf.RigKnobs()
    with pytest.raises(TypeError, match=r"^RigKnobs\.rays: "):
        o.rays = "many"
    with pytest.raises(AttributeError):
        o.no_such_field = 1


def test_a_bool_takes_true_or_false_only(disk, tmp_path):
    # pybind11's bool conversion took any number by its truth value: refine_s = 0.5 or NaN
    # switched a choice on, and far_field=float("nan") rendered the far field.
    s = nf.NonnegativeSettings()
    for v in (1, 0.5, float("nan"), None, "yes"):
        with pytest.raises(TypeError, match=r"(?s)^NonnegativeSettings\.refine_axes: .*bool"):
            s.refine_axes = (True, True, v, True)
    with pytest.raises(TypeError, match=r"^RayProjectionSettings\.nonnegative: "):
        nf.RayProjectionSettings(nonnegative=1)
    s.refine_axes = (True, True, np.bool_(False), True)  # numpy's bool is a bool
    assert s.refine_axes == (True, True, False, True) and s.refine == "s+mt"
    lf = disk[0]
    with pytest.raises(TypeError, match=r"wall\(\): incompatible function arguments"):
        lf.wall(nf.make_wall(1.2, 20.0, 9), far_field=float("nan"))
    with pytest.raises(TypeError, match=r"export_tm25\(\): incompatible"):
        lf.export_tm25(str(tmp_path / "x.tm25ray"), 10, allow_signed=1)
    assert os.listdir(tmp_path) == []


def test_a_refused_progress_handler_leaves_the_previous_one():
    def handler(report):
        pass

    nf.set_progress_handler(handler)
    try:
        with pytest.raises(ValueError, match=r"field 'handler'.*a callable or None"):
            nf.set_progress_handler(math.nan)
        assert nearfield.progress.progress_handler() is handler  # was nan
    finally:
        nf.set_progress_handler(None)
