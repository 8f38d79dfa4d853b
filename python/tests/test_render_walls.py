"""`nearfield render` and Python's render_walls are one library call (wall_render.h, issue
32): for the same file and settings they print the same plan, write the same files and give
bit-identical walls, by quadrature and by photon map (the photons' stream depends on the
seed only, not on the thread count or the caller)."""
import os
import subprocess
import sys

import numpy as np
import pytest

import nearfield as nf


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    d = tmp_path_factory.mktemp("render_walls")
    sim = nf.simulate("disk", str(d / "acq"), rays=50_000)
    nf.convert(sim.manifest, str(d / "F.nfl"), nonnegative=True)
    return d


def cli():
    # The package's own tool, installed beside the interpreter (test_bindings checks it is).
    tool = os.path.join(os.path.dirname(sys.executable), "nearfield")
    assert os.path.exists(tool), tool
    return tool


def files_in(folder):
    return sorted(os.path.relpath(os.path.join(r, f), folder)
                  for r, _, fs in os.walk(folder) for f in fs)


@pytest.mark.parametrize("method, extra", [
    ("quadrature", []),
    ("photons", ["--photons", "200000", "--seed", "7"]),
])
def test_the_command_and_python_render_the_same_walls(disk, tmp_path, capfd, method, extra):
    args = [cli(), "render", str(disk / "F.nfl"), "--method", method, "--wall-distance",
            "1.2,3", "--pixels", "61", "--out", str(tmp_path / "cli")] + extra
    run = subprocess.run(args, capture_output=True, text=True, check=True)
    s = nf.WallRenderSettings(distances_m=[1.2, 3.0], method=method, pixels=61)
    if extra:
        s.photons, s.seed = 200_000, 7
    capfd.readouterr()
    report = nf.render_walls(nf.LightField(str(disk / "F.nfl")), s, str(tmp_path / "py"))
    printed = capfd.readouterr().out

    # The same plan, printed the same: every line of the command's that does not name a
    # time or a path, in the same order (photon lines carry thread times: left out).
    def stable(text, folder):
        return [line for line in text.splitlines()
                if " s (thread time)" not in line and " in 0." not in line
                and folder not in line]
    assert stable(run.stdout, "cli") == stable(printed, "py")
    assert ["render: " + p for p in report.plan] == [
        line for line in run.stdout.splitlines()
        if line.startswith(("render: plan for", "render: far field", "render: the far field"))]
    # The same files, and the walls bit-identical (values and coverage).
    assert files_in(tmp_path / "cli") == files_in(tmp_path / "py")
    for name in files_in(tmp_path / "cli"):
        if name.endswith(".exr"):
            a = nf.read_wall_map(str(tmp_path / "cli" / name))
            b = nf.read_wall_map(str(tmp_path / "py" / name))
            assert np.array_equal(a.values, b.values), name
            assert np.array_equal(a.covered, b.covered), name
    # What the report holds is what was written.
    w = nf.read_wall_map(str(tmp_path / "py" / "wall_120cm.exr"))
    assert np.array_equal(w.values, report.walls[0].wall.values.astype(np.float32))
    assert report.walls[0].far_wall is not None and not report.walls[0].far_field
    if method == "photons":
        assert report.walls[0].k > 0 and report.walls[0].photon_stats.emitted == 200_000


def test_render_walls_refuses_before_any_work(disk, tmp_path):
    lf = nf.LightField(str(disk / "F.nfl"))
    with pytest.raises(nf.OutputError, match=r"the wall at 1\.2 m and the wall at 1\.201 m"):
        nf.render_walls(lf, out=str(tmp_path / "o"), distances_m=[1.2, 1.201])
    assert not (tmp_path / "o").exists()
    with pytest.raises(ValueError, match=r"field 'method'.*'photons' or 'quadrature'"):
        nf.render_walls(lf, distances_m=[1.2], method="raytrace")
    with pytest.raises(ValueError, match=r"field 'wall distances'"):
        nf.render_walls(lf)
    with pytest.raises(TypeError, match=r"WallRenderSettings has no field 'distance'"):
        nf.render_walls(lf, distance=1.2)
