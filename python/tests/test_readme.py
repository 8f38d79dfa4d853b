"""The README is a guide whose every code block runs (issue 32), and the docs' links hold.

The README's fenced blocks, in order: its Python example runs in this interpreter's venv (a
subprocess, in a scratch folder) and makes `lamp.nfl`; its C++ example and CMake block are
written out as a project and built, by its shell block, against an install of the build
folder; its Mitsuba block renders that file; its command-line block runs the venv's
`nearfield` on it. A shell block that is not run is listed in NOT_RUN with the reason, and a
block this file does not know fails the test that accounts for every block, so a block added
to the README is run or excused here the day it is added.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import nearfield as nf

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = ROOT / "docs"

#: Shell blocks not run, by their first line: why.
NOT_RUN = {
    "scripts/demo     # install what is needed, build, run the whole chain into out/demo/":
        "both install Debian packages as root and run for minutes (scripts/test is what runs this "
        "test, scripts/demo a superset of the blocks below)",
    "python3 -m venv .venv && .venv/bin/pip install .":
        "a whole build in pip's isolated environment (minutes); scripts/test installs the package "
        "into .venv the same way, from its build folder, before it runs this test",
    "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j":
        "the whole build; this test installs the build folder it makes (NEARFIELD_BUILD_DIR), "
        "and scripts/test builds its own consumers against the same install",
}
#: Shell blocks run, by their first line: the test that runs them.
RUN = {
    'cmake --install build --prefix "$HOME/nearfield"': "test_readme_cpp_example_builds_and_runs",
    "nearfield info lamp.nfl": "test_readme_command_line_block_runs",
}


def fenced_blocks(path):
    """(language, code, line of the opening fence) of every ``` block of a Markdown file."""
    blocks, lang, start, code = [], None, 0, []
    for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if lang is None:
            m = re.match(r"^```(\S*)\s*$", line)
            if m:
                lang, start, code = m.group(1), i, []
        elif line.rstrip() == "```":
            blocks.append((lang, "\n".join(code) + "\n", start))
            lang = None
        else:
            code.append(line)
    assert lang is None, f"{path}: the block opened at line {start} is not closed"
    return blocks


def readme_blocks(lang, where=None):
    found = [b for b in fenced_blocks(README) if b[0] == lang and (where is None or where(b[1]))]
    assert found, f"README.md has no {lang} block" + (" of that kind" if where else "")
    return found


def is_mitsuba(code):
    return "import mitsuba" in code


def sh_block(first_line):
    found = [code for lang, code, _ in fenced_blocks(README)
             if lang == "sh" and code.splitlines()[0] == first_line]
    assert len(found) == 1, f"README.md: no single sh block starting {first_line!r}"
    return found[0]


def run(cmd, cwd, timeout=900, env=None, **kw):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                       env=env or os.environ, **kw)
    assert r.returncode == 0, f"{cmd!r} exited {r.returncode}:\n{r.stdout[-4000:]}\n{r.stderr[-4000:]}"
    return r.stdout


def shell_env(tmp):
    """The environment a reader's shell has after the README: the venv's bin/ (python,
    nearfield) first on PATH, HOME a scratch folder (the install prefix is under it)."""
    home = tmp / "home"
    home.mkdir(exist_ok=True)
    env = dict(os.environ, HOME=str(home))
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    return env


@pytest.fixture(scope="module")
def readme_work(tmp_path_factory):
    """A scratch folder where the README's Python example has run: its lamp.nfl and output."""
    work = tmp_path_factory.mktemp("readme")
    (code, ) = [c for _, c, _ in readme_blocks("python", lambda c: not is_mitsuba(c))]
    (work / "example.py").write_text(code, encoding="utf-8")
    out = run([sys.executable, "example.py"], cwd=work)
    return work, out


def test_readme_is_a_guide():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines (at most 250)"
    first = fenced_blocks(README)[0][2]
    assert first <= 120, f"the README's first code block starts at line {first} (within 120)"
    # Its code is fenced (a language the tests know), never indented, so none escapes them.
    in_fence, prev_blank = False, True
    for i, line in enumerate(lines, 1):
        if line.startswith("```"):
            in_fence = not in_fence
        elif not in_fence:
            assert not (prev_blank and line.startswith("    ")), f"README.md:{i}: an indented code block"
        prev_blank = not line.strip()
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", "\n".join(lines))
    assert len(pictures) == 3, pictures


def test_every_readme_block_is_run_or_excused():
    for lang, code, line in fenced_blocks(README):
        where = f"README.md:{line} ({lang})"
        if lang == "sh":
            first = code.splitlines()[0]
            assert first in NOT_RUN or first in RUN, f"{where}: a shell block neither run nor in NOT_RUN: {first!r}"
        else:
            assert lang in ("python", "cpp", "cmake"), f"{where}: a block of a language no test runs"
    assert len(readme_blocks("cpp")) == 1 and len(readme_blocks("cmake")) == 1
    assert len(readme_blocks("python", is_mitsuba)) == 1
    assert len(readme_blocks("python", lambda c: not is_mitsuba(c))) == 1
    for first in list(NOT_RUN) + list(RUN):
        sh_block(first)  # every entry names a block the README still has


def test_readme_python_example_runs(readme_work):
    work, out = readme_work
    lf = nf.LightField(str(work / "lamp.nfl"))
    assert lf.min_coefficient() >= 0
    m = re.search(r"flux ([0-9.]+) W, peak ([0-9.]+) W/m² at 3 m", out)
    assert m, out
    assert float(m.group(1)) == pytest.approx(lf.flux(), abs=1e-3)
    xs = np.linspace(-1.0, 1.0, 201)
    assert float(m.group(2)) == pytest.approx(lf.wall_irradiance(3.0, xs, xs).max(), abs=1e-3)


def test_readme_cpp_example_builds_and_runs(readme_work):
    # The README's main.cpp and CMakeLists.txt as a project beside lamp.nfl, built and run by
    # its shell block as written: `cmake --install build` of this checkout's build folder
    # (NEARFIELD_BUILD_DIR, as scripts/test sets it) into $HOME/nearfield, find_package, run.
    work, _ = readme_work
    build = ROOT / os.environ.get("NEARFIELD_BUILD_DIR", "build")
    if not (build / "CMakeCache.txt").exists() or shutil.which("cmake") is None:
        pytest.skip(f"needs CMake and a configured build folder ({build}) to install")
    project = work / "my_renderer"
    project.mkdir(exist_ok=True)
    (project / "main.cpp").write_text(readme_blocks("cpp")[0][1], encoding="utf-8")
    (project / "CMakeLists.txt").write_text(readme_blocks("cmake")[0][1], encoding="utf-8")
    if not (work / "build").exists():
        (work / "build").symlink_to(build, target_is_directory=True)
    out = run(["bash", "-e", "-o", "pipefail"], cwd=work, env=shell_env(work),
              input=sh_block('cmake --install build --prefix "$HOME/nearfield"'))
    m = re.search(r"flux ([0-9.e+-]+) W, L ([0-9.e+-]+), E ([0-9.e+-]+) W/m2, NEE pdf ([0-9.e+-]+) /sr", out)
    assert m, out
    flux, radiance, irradiance, pdf = (float(g) for g in m.groups())
    lf = nf.LightField(str(work / "lamp.nfl"))
    assert flux == pytest.approx(lf.flux(), rel=1e-3)
    on_axis = lf.radiance(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))[0]
    assert radiance == pytest.approx(on_axis, rel=1e-3)
    E = lf.irradiance(np.array([[0.0, 0.0, 3.0]]), np.array([[0.0, 0.0, -1.0]]))[0]
    assert irradiance == pytest.approx(E, rel=1e-3) and irradiance > 0
    assert pdf > 0  # the headlight lights the point on its axis 3 m ahead


def test_readme_mitsuba_example_renders(readme_work):
    pytest.importorskip("mitsuba")
    work, _ = readme_work
    (code, ) = [c for _, c, _ in readme_blocks("python", is_mitsuba)]
    (work / "mitsuba_example.py").write_text(code, encoding="utf-8")
    run([sys.executable, "mitsuba_example.py"], cwd=work, env=shell_env(work))
    # The wall it wrote: 96 x 64 RGB, lit by the beam (the brightest pixel well above 0), no NaN.
    check = ("import mitsuba as mi, numpy as np; mi.set_variant('scalar_rgb'); "
             "b = np.array(mi.Bitmap('wall.exr')); print(b.shape, np.isfinite(b).all(), b.max())")
    out = run([sys.executable, "-c", check], cwd=work).split()
    assert out[:4] == ["(64,", "96,", "3)", "True"], out
    assert float(out[4]) > 0.1, out


def test_readme_command_line_block_runs(readme_work):
    work, _ = readme_work
    env = shell_env(work)
    assert shutil.which("nearfield", path=env["PATH"]), "no nearfield tool on the venv's PATH"
    out = run(["bash", "-e", "-o", "pipefail"], cwd=work, env=env, input=sh_block("nearfield info lamp.nfl"))
    assert "non-negative projection" in out and "render: plan for the wall at 3.00 m" in out, out
    for f in ("wall_120cm.exr", "wall_300cm.png", "wall_300cm_difference.exr", "far-field/wall_300cm.exr"):
        assert (work / "walls" / f).stat().st_size > 0, f


def markdown_links(path):
    """The relative link targets of a Markdown file, outside code blocks: (target, anchor)."""
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
    text = re.sub(r"`[^`\n]*`", "", text)
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"^[a-z]+:", target):
            continue
        file, _, anchor = target.partition("#")
        yield (path.parent / file if file else path), anchor


def slugs(path):
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    for line in re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S).splitlines():
        m = re.match(r"^#+\s+(.*)", line)
        if m:
            out.add(re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-"))
    return out


@pytest.mark.parametrize("page", [README] + sorted(DOCS.glob("*.md")), ids=lambda p: p.name)
def test_links_resolve(page):
    for target, anchor in markdown_links(page):
        assert target.exists(), f"{page.relative_to(ROOT)}: link to {target} (missing)"
        if anchor and target.suffix == ".md":
            assert anchor in slugs(target), f"{page.relative_to(ROOT)}: no heading #{anchor} in {target.name}"


def test_docs_index_lists_every_page():
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    for page in sorted(DOCS.glob("*.md")):
        if page.name != "README.md":
            assert re.search(rf"^- \[{re.escape(page.name)}\]\({re.escape(page.name)}\): \S", index, re.M), \
                f"docs/README.md has no line for {page.name}"


def test_the_python_page_block_runs(tmp_path):
    # docs/PYTHON.md's API block, executed as written (in a scratch folder): every call it
    # shows exists and takes the arguments it shows; then the numbers it names are checked:
    # the wall's shape, photons' mean power against the flux (10^5 photons: the mean's
    # standard error is about 0.5%, so within 5%), the non-negative file's sign.
    text = (DOCS / "PYTHON.md").read_text(encoding="utf-8")
    section = text[text.index("## The API in one block"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        scope = {}
        exec(compile(code, "docs/PYTHON.md (## The API in one block)", "exec"), scope)
    finally:
        os.chdir(cwd)
    assert scope["E"].shape == (61, 61) and scope["E_line"].shape == (61,)
    assert scope["L"].dtype == np.float32 and not scope["L"].flags.writeable
    assert abs(scope["power"].mean() / scope["lf"].flux() - 1) < 0.05
    np.testing.assert_allclose(scope["back"], scope["dirs"], atol=1e-12)
    assert nf.LightField(str(tmp_path / "disk+.nfl")).min_coefficient() >= 0
    assert (tmp_path / "rays.nfl").exists()
