"""The output rule through the Python package (issue 33; output_file.h): every writer
refuses a FIFO, a folder, a device node (root only) and a link to a device as its output,
and the calls that take a file in refuse it as their output, with nearfield.OutputError (a
nearfield.Error) naming the file and field 'output'; the target is left as it was (type, bytes). A link to a
regular file is followed. read_wall_map refuses what is not a regular file instead of
blocking on it."""
import hashlib
import os
import stat

import numpy as np
import pytest

import nearfield as nf

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RAYS = os.path.join(ROOT, "..", "shared", "data", "tm25", "Cyl10k.1.tm25ray")
ROOTED = hasattr(os, "geteuid") and os.geteuid() == 0
KINDS = ["fifo", "folder"] + (["device", "link-to-device"] if ROOTED else [])


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A tiny disk acquisition, its light field and a wall map: only their paths matter."""
    d = tmp_path_factory.mktemp("outputs")
    sim = nf.simulate("disk", str(d / "acq"), rays=20_000)
    nf.convert(sim.manifest, str(d / "F.nfl"))
    lf = nf.LightField(str(d / "F.nfl"))
    wall = lf.wall(nf.make_wall(1.2, 14.0, 21))
    return lf, sim, wall, d


def state(path):
    """The path's link (if one), type and, for a regular file, the hash of its bytes."""
    link = os.readlink(path) if os.path.islink(path) else None
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return link, "missing", None
    digest = None
    if stat.S_ISREG(st.st_mode):
        with open(path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
    return link, stat.S_IFMT(st.st_mode), st.st_rdev, digest


def make_target(kind, path, work):
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        os.mkdir(path)
    elif kind == "device":
        os.mknod(path, 0o600 | stat.S_IFCHR, os.makedev(1, 3))  # /dev/null's numbers
    else:
        dev = os.path.join(work, "devnode")
        if not os.path.exists(dev):
            os.mknod(dev, 0o600 | stat.S_IFCHR, os.makedev(1, 3))
        os.symlink(dev, path)


def refused(target, match, call):
    before = state(target)
    with pytest.raises(nf.OutputError, match=match) as e:
        call()
    assert isinstance(e.value, nf.Error) and e.value.field == "output"
    assert state(target) == before
    return e.value


WRITERS = {
    "convert": lambda s, t: nf.convert(s[1].manifest, t),
    "simulate": lambda s, t: nf.simulate("disk", os.path.dirname(t), rays=20_000),
    "project_rays": lambda s, t: nf.project_rays(
        np.zeros((4, 3)), np.tile([0.0, 0.0, 1.0], (4, 1)), np.ones(4), t),
    "import_tm25": lambda s, t: nf.import_tm25(RAYS, t),
    "export_ies": lambda s, t: s[0].export_ies(t, nf.IesExportOptions(efficacy_lm_per_w=683)),
    "export_eulumdat": lambda s, t: s[0].export_eulumdat(
        t, nf.EulumdatExportOptions(efficacy_lm_per_w=683)),
    "export_tm25": lambda s, t: s[0].export_tm25(t, 1000, allow_signed=True),
    "write_wall_map": lambda s, t: nf.write_wall_map(os.path.dirname(t), s[2]),
    "write_difference_map": lambda s, t: nf.write_difference_map(os.path.dirname(t), s[2], s[2]),
    "render_walls": lambda s, t: nf.render_walls(s[0], out=os.path.dirname(t), distances_m=[1.2],
                                                 method="quadrature", pixels=9, quiet=True),
}
# The file each writer is given (or writes, for those given a folder).
NAMES = {"simulate": "sim/manifest.json", "write_wall_map": "w/wall_120cm.exr",
         "write_difference_map": "d/wall_120cm_difference.exr", "render_walls": "r/wall_120cm.exr"}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_no_writer_replaces_what_is_not_a_regular_file(small, tmp_path, writer, kind):
    target = str(tmp_path / NAMES.get(writer, "out.bin"))
    os.makedirs(os.path.dirname(target), exist_ok=True)
    make_target(kind, target, str(tmp_path))
    err = refused(target, "not a regular file, and is never replaced",
                  lambda: WRITERS[writer](small, target))
    assert err.file == target and err.expected == "a regular file or a new file"


def test_an_input_given_as_the_output_is_refused(small, tmp_path):
    _, sim, _, d = small
    refused(sim.manifest, "would replace one of the inputs", lambda: nf.convert(sim.manifest,
                                                                              sim.manifest))
    image = os.path.join(os.path.dirname(sim.manifest), "img_0_0.exr")
    refused(image, "would replace one of the inputs", lambda: nf.convert(sim.manifest, image))
    rays = str(tmp_path / "R.tm25ray")
    with open(RAYS, "rb") as f, open(rays, "wb") as g:
        g.write(f.read())
    refused(rays, "would replace one of the inputs", lambda: nf.import_tm25(rays, rays))
    os.link(rays, str(tmp_path / "hard.nfl"))  # the same file by another name
    refused(rays, "would replace one of the inputs",
            lambda: nf.import_tm25(rays, str(tmp_path / "hard.nfl")))


def test_a_link_to_a_regular_file_is_followed(small, tmp_path):
    lf = small[0]
    real, link = tmp_path / "real.ies", tmp_path / "link.ies"
    real.write_text("old")
    link.symlink_to("real.ies")
    lf.export_ies(str(link), nf.IesExportOptions(efficacy_lm_per_w=683))
    assert link.is_symlink() and real.read_text().startswith("IESNA")
    made, dangling = tmp_path / "made.ldt", tmp_path / "dangling.ldt"
    dangling.symlink_to("made.ldt")
    lf.export_eulumdat(str(dangling), nf.EulumdatExportOptions(efficacy_lm_per_w=683))
    assert dangling.is_symlink() and made.is_file()


@pytest.mark.parametrize("kind", ["fifo", "folder", "/dev/zero"])
def test_read_wall_map_refuses_what_is_not_a_regular_file(tmp_path, kind):
    path = "/dev/zero" if kind == "/dev/zero" else str(tmp_path / "wall.exr")
    if kind != "/dev/zero":
        make_target(kind, path, str(tmp_path))
    with pytest.raises(nf.Error, match="the wall map is not a regular file"):
        nf.read_wall_map(path)


def test_what_would_make_an_unreadable_file_is_refused_by_name(small, tmp_path):
    """A newline in a name written into a header (it injected IES lines: TILT=INCLUDE made
    our own file unreadable), an infinite efficacy (inf candela), a full well of 0 (NaN
    images): ValueError naming the field, nothing written."""
    lf = small[0]
    out = str(tmp_path / "x.ies")
    with pytest.raises(ValueError, match="field 'luminaire'.*character code 10"):
        lf.export_ies(out, nf.IesExportOptions(efficacy_lm_per_w=683,
                                               luminaire="lamp\nTILT=INCLUDE"))
    with pytest.raises(ValueError, match="field 'efficacy'.*found inf"):
        lf.export_ies(out, nf.IesExportOptions(efficacy_lm_per_w=float("inf")))
    with pytest.raises(ValueError, match="field 'name'"):
        lf.export_tm25(str(tmp_path / "x.tm25ray"), 100, name="a\rb", allow_signed=True)
    with pytest.raises(ValueError, match="field 'full_well'"):
        nf.simulate("disk", str(tmp_path / "sim"), camera_noise=True, full_well_e=0.0)
    assert not os.path.exists(out) and not os.path.exists(str(tmp_path / "sim" / "manifest.json"))
