#!/usr/bin/env python3
"""The command line's hostile-value sweep (issue 33), generated from CLI11's own option table:
every option that takes a value, of every command that `nearfield --help` lists (each
command's `--help` is CLI11's table of its options), is given each hostile value below on
top of a cheap valid invocation of its command. An option added to the CLI is swept the day
it is added; a command added without a baseline here fails the sweep.

Each run must end within 60 s with exit 0, or exit 1 and one clear line on stderr starting
"nearfield" (the tool's error form), never a signal (abort, segfault), a C++ runtime message
(std::bad_alloc, terminate called) or a non-finite number printed as a result.

    sweep.py NEARFIELD SAMPLE.nfl RAYS.tm25ray SCENE.gltf WORK_DIR [JOBS]

Prints "sweep cli: ok (N runs)" at the end, or "FAIL: ..." lines and exits 1.
"""
import concurrent.futures
import os
import re
import shutil
import subprocess
import sys

nf, sample, rays, scene, work = (os.path.abspath(a) for a in sys.argv[1:6])
jobs = int(sys.argv[6]) if len(sys.argv) > 6 else 3

HOSTILE = ["nan", "inf", "-inf", "0", "-1", "18446744073709551615", "1e300", "1e-300", "",
           "a\x01b", "abc"]
# For an option that takes a name or a path (not a number): the values that are not numbers.
HOSTILE_TEXT = ["", "a\x01b", "nan"]

# A cheap, valid invocation of each command ({acq}, {wall}: made once below). Values the
# sweep sets replace the baseline's own.
BASE = {
    "info": [sample],
    "check": [sample],
    "simulate": ["--luminaire", "disk", "--rays", "20000", "--screen-pixels", "24,20",
                 "--filter-spacing", "0.2", "--out", "acq"],
    "ground-truth": ["--luminaire", "disk", "--wall-distance", "1.2", "--rays", "20000",
                     "--pixels", "21", "--out", "gt"],
    "convert": ["{acq}/manifest.json", "-o", "c.nfl"],
    "render": [sample, "--wall-distance", "1.2", "--photons", "20000", "--pixels", "21",
               "--out", "r"],
    "luminance": [sample, "--camera", "0,0,3", "--pixels", "16", "-o", "l"],
    "intensity": [sample, "-o", "i.csv"],
    "export": [sample, "--ies", "x.ies", "--efficacy", "683"],
    "import": [rays, "-o", "imp.nfl"],
    "compare": ["{wall}", "{wall}"],
    "profile": ["{wall}", "{wall}", "-o", "p.csv"],
    "version": [],
}
# What an option that "Needs:" another is given with it.
NEEDS = {"--scene": [scene], "--camera": ["0,0,2"], "--compare-to": ["{gt}"],
         "--luminaire-at": ["0,0,0"], "--camera-noise": []}
# C++ runtime and crash texts that are never the tool's own message.
NEVER = ["bad_alloc", "terminate called", "Assertion", "Segmentation", "std::", "what():",
         "basic_string", "vector::"]


def run(args, cwd, timeout=60):
    try:
        p = subprocess.run([nf] + args, cwd=cwd, capture_output=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    return p.returncode, p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace")


def commands():
    out = run(["--help"], work)[1]
    section = out.split("Subcommands:", 1)[1]
    return [m.group(1) for m in re.finditer(r"^  (\S+)\s", section, re.M)]


def options(cmd):
    """(name, count, needs, excludes, numeric) of each option of `cmd` that takes a value, read from
    CLI11's help: the first column is '--name TYPE[=default] [x N] [Needs: ..] [Excludes: ..]';
    a flag has no TYPE."""
    found = []
    for line in run([cmd, "--help"], work)[1].splitlines():
        m = re.match(r"^  (?:-\w,)?(--[\w-]+)(.*)$", line)
        if not m or m.group(1) in ("--help", "--version"):
            continue
        rest = m.group(2)
        # Two spaces after the name: the description column follows, no type (a flag).
        col = "" if not rest.strip() or re.match(r"\s{2,}", rest) else \
            re.split(r"\s{2,}", rest.strip())[0]
        needs = re.findall(r"Needs: ((?:--[\w-]+ ?)+)", col)
        excl = re.findall(r"Excludes: ((?:--[\w-]+ ?)+)", col)
        typ = re.split(r"(?:^| )(?:Needs|Excludes):", col)[0].strip()
        if not typ:
            continue  # a flag
        n = re.search(r" x (\d+)", typ)
        numeric = bool(re.match(r"(FLOAT|INT|UINT|[A-Z0-9]+(,|\[,))", typ))
        found.append((m.group(1), int(n.group(1)) if n else 1,
                      needs[0].split() if needs else [], excl[0].split() if excl else [],
                      numeric))
    return found


def invocation(cmd, opt, count, needs, excludes, value, fill):
    base = [a.format(**fill) for a in BASE[cmd]]
    drop = set(excludes) | {opt}
    args, i = [], 0
    while i < len(base):  # the baseline without the options set or excluded here
        if base[i] in drop:
            i += 2
            continue
        args.append(base[i])
        i += 1
    for need in needs:
        if need not in args:
            args += [need] + [v.format(**fill) for v in NEEDS.get(need, [])]
    return [cmd] + args + [opt, ",".join([value] * count)]


def check(args, numeric, cwd):
    r = run(args, cwd)
    shown = " ".join(repr(a) if (not a or not a.isprintable()) else a for a in args)
    if r is None:
        return "hang (60 s): " + shown
    rc, out, err = r
    if rc < 0 or rc > 1:
        return "exit %d: %s -> %s" % (rc, shown, err.strip()[-300:])
    for text in NEVER:
        if text in err or text in out:
            return "'%s' in the output of %s -> %s" % (text, shown, err.strip()[-300:])
    if rc == 1:
        lines = err.strip().splitlines()
        if len(lines) != 1 or not lines[0].startswith("nearfield"):
            return "not one 'nearfield ...' line: %s -> %r" % (shown, err[-300:])
    elif numeric and re.search(r"(?<![\w.'/])(nan|-?inf)(?![\w'/])", out, re.I) and \
            "written as nan" not in out:
        return "a non-finite result, exit 0: %s -> %s" % (shown, out.strip()[-300:])
    return None


def main():
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    setup = os.path.join(work, "setup")
    os.makedirs(setup)
    for args in (["simulate", "--luminaire", "disk", "--rays", "20000", "--out", "acq"],
                 ["ground-truth", "--luminaire", "disk", "--wall-distance", "1.2", "--rays",
                  "20000", "--pixels", "21", "--out", "gt"]):
        r = run(args, setup)
        if r is None or r[0] != 0:
            print("FAIL: setup %s: %s" % (args, r))
            return 1
    fill = {"acq": os.path.join(setup, "acq"), "gt": os.path.join(setup, "gt"),
            "wall": os.path.join(setup, "gt", "wall_120cm.exr")}
    runs, failures = [], []
    for cmd in commands():
        if cmd not in BASE:
            failures.append("no baseline for the command '%s' (tests/cli/sweep.py BASE)" % cmd)
            continue
        for opt, count, needs, excludes, numeric in options(cmd):
            for value in HOSTILE if numeric else HOSTILE_TEXT:
                runs.append((invocation(cmd, opt, count, needs, excludes, value, fill), numeric))

    def one(k):
        cwd = os.path.join(work, "run%05d" % k)
        os.makedirs(cwd)
        result = check(runs[k][0], runs[k][1], cwd)
        shutil.rmtree(cwd, ignore_errors=True)
        return result

    with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
        failures += [f for f in pool.map(one, range(len(runs))) if f]
    for f in failures:
        print("FAIL: " + f)
    if failures:
        return 1
    print("sweep cli: ok (%d runs)" % len(runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
