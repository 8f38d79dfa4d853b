"""The headlight's IES and EULUMDAT tables hold its flux as their readers integrate them.

The export chooses its (C, gamma) grid so that the exact integral of the table's interpolant,
the trapezoid rule on I(gamma) sin gamma and the zonal rule (eulumdat's flux of a .ldt) each
hold the light field's flux within IesExportOptions().flux_tolerance (far_field.h,
far_field_grid). Checked here by readers that share no code with the export: an LM-63 parse
and a trapezoid in this file for the IES, the `eulumdat` package (PyPI) for the EULUMDAT.
"""
import math

import pytest

import nearfield as nf

EFFICACY = 300.0  # lm/W: the headlight's files are radiometric


@pytest.fixture(scope="module")
def headlight_files(tmp_path_factory):
    """The headlight through the small rig (4·10^6 rays), converted exact and non-negative
    from the same acquisition (about 20 s)."""
    d = tmp_path_factory.mktemp("far-field-readers")
    sim = nf.simulate("headlight", str(d / "acq"), rays=4_000_000)
    nf.convert(sim.manifest, str(d / "exact.nfl"))
    nf.convert(sim.manifest, str(d / "nonnegative.nfl"), nonnegative=True)
    return {"exact": str(d / "exact.nfl"), "nonnegative": str(d / "nonnegative.nfl")}


def parse_ies(path):
    """(horizontal C, vertical gamma, candela[C][gamma]) of an LM-63-2002 file, TILT=NONE."""
    text = open(path, encoding="latin-1").read()
    numbers = [float(x) for x in text[text.index("TILT=NONE") + len("TILT=NONE"):].split()]
    multiplier, n_v, n_h = numbers[2], int(numbers[3]), int(numbers[4])
    i = 13  # the 10 numbers of the first line after TILT, then ballast, future use, watts
    v = numbers[i:i + n_v]
    h = numbers[i + n_v:i + n_v + n_h]
    cd = numbers[i + n_v + n_h:]
    assert len(cd) == n_v * n_h
    return h, v, [[multiplier * x for x in cd[k * n_v:(k + 1) * n_v]] for k in range(n_h)]


def trapezoid_flux(c_deg, gamma_deg, cd):
    """Trapezoids in C (the table lists 360: it closes the circle) and in gamma on I sin gamma."""
    g = [math.radians(x) for x in gamma_deg]
    per_plane = [sum(0.5 * (g[j + 1] - g[j]) * (row[j] * math.sin(g[j]) + row[j + 1] * math.sin(g[j + 1]))
                     for j in range(len(g) - 1)) for row in cd]
    c = [math.radians(x) for x in c_deg]
    assert c_deg[0] == 0 and c_deg[-1] == 360
    return sum(0.5 * (c[k + 1] - c[k]) * (per_plane[k] + per_plane[k + 1]) for k in range(len(c) - 1))


def expected_ratio(written, kind):
    """What a reader should find relative to the file's flux: 1 for the non-negative file; for the
    signed one, its negative values are written as 0, which adds their share of the written
    table's flux on any grid (clamped_flux_fraction; 5% for this rig's exact dual)."""
    if kind == "nonnegative":
        assert written.clamped_values == 0
        return 1.0
    assert written.clamped_values > 0
    return 1.0 / (1.0 - written.clamped_flux_fraction)


@pytest.mark.parametrize("kind", ["exact", "nonnegative"])
def test_ies_flux_by_an_independent_trapezoid(tmp_path, headlight_files, kind):
    lf = nf.LightField(headlight_files[kind])
    opt = nf.IesExportOptions()
    opt.efficacy_lm_per_w = EFFICACY
    written = lf.export_ies(str(tmp_path / "h.ies"), opt)
    c, g, cd = parse_ies(str(tmp_path / "h.ies"))
    ratio = trapezoid_flux(c, g, cd) / (lf.flux() * EFFICACY)
    print(f"{kind}: IES {len(c)} x {len(g)}, trapezoid {ratio:.4f}, export's rules {written.flux_ratios}")
    assert ratio == pytest.approx(expected_ratio(written, kind), rel=opt.flux_tolerance)


@pytest.mark.parametrize("kind", ["exact", "nonnegative"])
def test_ldt_flux_as_eulumdat_reads_it(tmp_path, headlight_files, kind):
    eulumdat = pytest.importorskip(
        "eulumdat", reason="the eulumdat package (pip install eulumdat, scripts/requirements.txt) "
                           "is not installed: the EULUMDAT table's flux is not checked by its reader")
    lf = nf.LightField(headlight_files[kind])
    opt = nf.EulumdatExportOptions()
    opt.efficacy_lm_per_w = EFFICACY
    written = lf.export_eulumdat(str(tmp_path / "h.ldt"), opt)
    ldt = eulumdat.Eulumdat.from_file(str(tmp_path / "h.ldt"))
    lamp_lm = ldt.lamp_sets[0].total_luminous_flux
    assert lamp_lm == pytest.approx(lf.flux() * EFFICACY, rel=1e-5)  # the cd/klm base: the file's flux
    # calculated_flux: the table's cd/klm integrated over the sphere (lm per 1000 lm of lamp).
    ratio = ldt.photometric_summary().calculated_flux / 1000.0
    print(f"{kind}: LDT {len(ldt.c_angles)} x {len(ldt.g_angles)}, eulumdat {ratio:.4f}, "
          f"export's rules {written.flux_ratios}")
    assert ratio == pytest.approx(expected_ratio(written, kind), rel=opt.flux_tolerance)
