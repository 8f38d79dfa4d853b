"""scripts/report.py (issue 17): run its tiny sweep (the disk's base rig and far field at
1.2 m) and recompute two rows of accuracy.csv without the report's pipeline: the walls read
from the EXR files by OpenImageIO's own tool, the reference from the disk's closed form
written here, the lit-region metrics in numpy, the cost from the acquisition's files."""
import csv
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(shutil.which("oiiotool") is None, reason="needs oiiotool (openimageio-tools)")


def read_wall(path: Path):
    """E (W/m²) and the pixel centres (m) of a wall EXR, through oiiotool: every pixel's
    value as text (`--dumpdata`, 9 decimals), the extent and distance from the nearfield.wall
    attributes (`--info -v`). Pixel (x, y) is row y from the top of the image."""
    dump = subprocess.run(["oiiotool", "--dumpdata", str(path)], check=True, capture_output=True, text=True).stdout
    head = re.search(r": +(\d+) x +(\d+), (\d+) channel", dump)
    w, h = int(head.group(1)), int(head.group(2))
    data = np.full((h, w), np.nan)
    for x, y, v in re.findall(r"Pixel \((\d+), (\d+)\): ([-0-9.eE+naif]+)", dump):
        data[int(y), int(x)] = float(v)
    assert not np.isnan(data).any()
    info = subprocess.run(["oiiotool", "--info", "-v", str(path)], check=True, capture_output=True, text=True).stdout
    x0, y0, x1, y1 = map(float, re.search(r"nearfield.wall.extent_m: ([^\n]+)", info).group(1).split(","))
    d = float(re.search(r"nearfield.wall.distance_m: ([0-9.eE+-]+)", info).group(1))
    # Pixel centres; the disk is symmetric about both axes, so which way rows run cannot
    # change its reference.
    xs = x0 + (np.arange(w) + 0.5) * (x1 - x0) / w
    ys = y0 + (np.arange(h) + 0.5) * (y1 - y0) / h
    return data, xs, ys, d


def disk_closed_form(r, L, D, rho):
    # Irradiance of a Lambertian disk (radius r, radiance L) on a parallel plane at distance D,
    # at offset rho from the axis: the configuration-factor result of Sparrow & Cess,
    # "Radiation Heat Transfer" (disk to parallel element): E = (πL/2)(1 − (D² + ρ² − r²) /
    # √((D² + ρ² + r²)² − 4r²ρ²)).
    a = D * D + rho * rho
    return 0.5 * math.pi * L * (1 - (a - r * r) / np.sqrt((a + r * r) ** 2 - 4 * r * r * rho * rho))


def lit_metrics(test, ref):
    lit = ref > 0.05 * ref.max()
    d = (test - ref)[lit] / ref.max()
    return 100 * math.sqrt(float(np.mean(d * d))), 100 * float(np.abs(d).max()), float(test[lit].max() / ref.max())


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), "--config", "tiny", "--out", str(out)], check=True)
    with open(out / "accuracy.csv") as f:
        rows = list(csv.DictReader(f))
    return out, rows


def test_columns_and_files(report):
    out, rows = report
    assert list(rows[0].keys()) == ["case", "knob", "value", "images", "lab_hours", "convert_s", "convert_mb", "file_mb",
                                    "render_method", "render_s", "distance_m", "rms_lit_pct", "max_pct", "peak_ratio"]
    assert len(rows) == 2
    for p in ("report.md", "pareto_disk.png", "distance.png", "render.png"):
        assert (out / p).stat().st_size > 1000, p
    text = (out / "report.md").read_text()
    assert "## Recommendations" in text and "far field within" in text


@pytest.mark.parametrize("method, folder, wall", [("quadrature", "00-base-base", "wall_120cm.exr"),
                                                   ("farfield", "01-render-far_field", "wall_120cm.exr")])
def test_row_recomputed(report, method, folder, wall):
    out, rows = report
    row = next(r for r in rows if r["render_method"] == method)
    test, xs, ys, d = read_wall(out / "runs" / "disk" / folder / wall)
    assert d == pytest.approx(float(row["distance_m"]))
    ref = disk_closed_form(0.05, 1.0, d, np.hypot(xs[None, :], ys[:, None]))
    rms, mx, peak = lit_metrics(test, ref)
    # The report's reference is the simulator's Gauss–Legendre quadrature of the disk (1e-9
    # relative, luminaire.cpp); the CSV has 6 digits; oiiotool prints values of ~4e-3 W/m² to
    # 9 decimals (1e-6 relative), which moves errors of ≥ 0.2 % of the peak by < 1e-4 of
    # themselves: 1e-3 relative holds with room.
    assert float(row["rms_lit_pct"]) == pytest.approx(rms, rel=1e-3)
    assert float(row["max_pct"]) == pytest.approx(mx, rel=1e-3)
    assert float(row["peak_ratio"]) == pytest.approx(peak, rel=1e-5)
    # Cost: the acquisition's images on disk, the lab-time model stated in lab_time.h (2 s
    # stage + 1 + 1/16 + 1/256 s of exposures per image), the file's size.
    images = len(list((out / "runs" / "disk" / "00-base-base" / "acquisition").glob("img_*.exr")))
    assert int(row["images"]) == images
    assert float(row["lab_hours"]) == pytest.approx(images * (2 + 1 + 1 / 16 + 1 / 256) / 3600, rel=1e-5)
    nfl = out / "runs" / "disk" / "00-base-base" / "disk.nfl"
    assert float(row["file_mb"]) == pytest.approx(nfl.stat().st_size / 1e6, rel=1e-5)
    # The tiny rig's quadrature is ~2 % at 1.2 m (4e6 rays of noise), its far field ~0.3 %: each
    # row is a real error, not zero.
    assert rms > 0.05


def test_reproducible(report, tmp_path):
    # Same seeds, same numbers: a second run gives the same errors and costs to the digit
    # (times drift with the machine and are left out).
    out, rows = report
    subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), "--config", "tiny", "--out", str(tmp_path)], check=True)
    with open(tmp_path / "accuracy.csv") as f:
        again = list(csv.DictReader(f))
    keep = ["case", "knob", "value", "images", "lab_hours", "file_mb", "render_method", "distance_m", "rms_lit_pct", "max_pct",
            "peak_ratio"]
    assert [{k: r[k] for k in keep} for r in again] == [{k: r[k] for k in keep} for r in rows]


def test_an_acquisition_made_elsewhere_is_a_row_of_its_own(tmp_path):
    # scripts/demo passes its own acquisition (--acquisition), so the sweep's recommendations
    # weigh the rig the demo uses (issue 32: they recommended against a rig the demo's walls
    # showed meeting the target). Here: another disk acquisition, with fewer rays.
    tool = str(ROOT / "build" / "bin" / "nearfield")  # the tool report.py runs
    acq, record = tmp_path / "acq", tmp_path / "simulate.json"
    subprocess.run([tool, "simulate", "--luminaire", "disk", "--disk-radius", "0.05", "--radiance", "1", "--rig",
                    "planar", "--preset", "small", "--rays", "2e6", "--seed", "3", "--out", str(acq), "--json",
                    str(record)], check=True, capture_output=True)
    out = tmp_path / "report"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), "--config", "tiny", "--out", str(out),
                    "--acquisition", f"disk=2e6 rays,{acq},{record}"], check=True, capture_output=True)
    with open(out / "accuracy.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    mine = rows[-1]
    assert (mine["knob"], mine["value"], mine["render_method"]) == ("rig", "2e6 rays", "quadrature")
    assert int(mine["images"]) == json.loads(record.read_text())["images"]
    # Fewer rays than the base rig's 4e6: a real, larger error (the row is measured, not copied).
    base = rows[0]
    assert float(mine["rms_lit_pct"]) > float(base["rms_lit_pct"]) > 0.05
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), "--config", "tiny", "--out",
                          str(tmp_path / "x"), "--acquisition", f"disk=label,{tmp_path / 'none'},{record}"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "manifest.json is not a file" in bad.stderr
