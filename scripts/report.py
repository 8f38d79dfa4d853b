#!/usr/bin/env python3
"""What accuracy costs in time (issue 17): sweep the knobs of acquisition, conversion, storage
and rendering for the Lambertian disk and the procedural headlight, measure every run against
the direct ground truth where users look (the lit region), and write

    DIR/accuracy.csv   one row per (run, wall): cost, times, errors
    DIR/report.md      the tables, the recommendations computed from them, the plots
    DIR/*.png          error against cost (Pareto front), error against distance (near vs
                       far field), render error against render time

Every number comes from running `build/bin/nearfield` (the library's simulate, convert,
render, compare, with --json records); this script only orchestrates, times and tabulates.
Lab time is the model of plugins/simulator/.../lab_time.h, as `simulate --json` states it.
Same seeds give the same errors on every run (times drift with the machine).

    scripts/report.py --config full|small|tiny --out DIR [--readme]

`full` (scripts/bench report, < 30 min on 2 cores), `small` (scripts/demo, < 2 min), `tiny`
(the test's two rows, seconds). --readme copies the headlight's trade-off picture to
docs/images/tradeoff.png and its near-vs-far plot to tradeoff_distance.png (docs/RESULTS.md shows them).
"""
import argparse
import csv
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NF = ROOT / "build" / "bin" / "nearfield"

COLUMNS = ["case", "knob", "value", "images", "lab_hours", "convert_s", "convert_mb", "file_mb", "render_method", "render_s",
           "distance_m", "rms_lit_pct", "max_pct", "peak_ratio"]

# Walls: the demo's two kinds. Near: ±30° at 0.25° (the CLI's default wall); far: across the
# beam (-15°..15°) and from below it to above the cut-off (-12°..5°) at 0.1°, fine enough to
# locate a cut-off. The disk lights the whole half space but its rigs measure about ±14°:
# its walls are that window, so the table shows the light field, not the rig's edge.
NEAR = []
FAR = ["--window-deg", "-15,-12,15,5", "--pixel-deg", "0.1"]
DISK_WALL = ["--window-deg", "-14,-14,14,14", "--pixel-deg", "0.25"]
CUT_LINES = "-5,-2.5,0,2.5,5"
HEADLIGHT = ["--luminaire", "headlight", "--flux", "10"]
DISK = ["--luminaire", "disk", "--disk-radius", "0.05", "--radiance", "1"]


def knob(name, value, sim=(), conv=(), render=None, only=None):
    """One run: `sim` simulate arguments beyond the case's base (a new acquisition), `conv`
    convert arguments (the base acquisition, another file), `render` a render variant of the
    base file: (method label, extra render arguments); `only` the wall distances it renders
    (default: all the case's)."""
    return dict(knob=name, value=str(value), sim=list(sim), conv=list(conv), render=render, only=only)


def photons(n, k=0):
    """A photon-map knob: n photons a wall, k nearest (0: chosen from the photons, render's default)."""
    label = f"photons {n:.0e} k " + (f"{k:.0e}" if k else "auto")
    return knob("render", label, render=("photons", ["--method", "photons", "--photons", f"{n:g}", "--k", f"{k:g}"]))


FARFIELD = knob("render", "far field", render=("farfield", ["--method", "quadrature", "--far-field"]))


def degrees(*ps):
    """The degree knob: filter and screen bases of degree p (each a new acquisition)."""
    return [knob("degree", p, sim=["--degree", str(p)]) for p in ps]

CONFIGS = {
    # The full sweep: every knob of issue 17 around each case's base rig, one at a time.
    "full": {
        "headlight": dict(
            lum=HEADLIGHT,
            base=["--rig", "planar", "--preset", "headlight"],
            walls=[(1.2, NEAR), (3.0, FAR), (10.0, FAR), (25.0, FAR)],
            gt_rays={1.2: "1e8", 3.0: "2e8", 10.0: "2e8", 25.0: "2e8"},
            knobs=[
                knob("filter_spacing_mm", 10, sim=["--filter-spacing", "0.010"]),
                knob("filter_spacing_mm", 22.5, sim=["--filter-spacing", "0.0225"]),
                knob("screen_distance_m", 1.5, sim=["--screen-distance", "1.5", "--screen-size", "1.4,0.8", "--screen-pixels", "420,240"]),
                knob("screen_distance_m", 5, sim=["--screen-distance", "5", "--screen-size", "4.667,2.667", "--screen-pixels", "1400,800"]),
                knob("screen_spacing_mm", 20, sim=["--screen-spacing", "0.020"]),
                *degrees(1, 3, 4, 5),
                knob("margin", 0, sim=["--margin", "0"]),
                knob("rays", "1e7", sim=["--rays", "1e7"]),
                # The cylindrical quadrature of a headlight wall takes about a minute (Gauss-Legendre
                # over every S node): the near walls only, to keep the sweep under 30 minutes.
                knob("rig", "cylindrical", sim=["--rig", "cylindrical", "--preset", "small"], only=[1.2]),
                knob("dual", "taps=2", conv=["--dual", "taps=2"]),
                knob("dual", "nonnegative", conv=["--nonnegative"]),
                knob("storage", "half", conv=["--storage", "half"]),
                photons(3e7), photons(1e8),
                FARFIELD,
            ],
        ),
        "disk": dict(
            lum=DISK,
            intensity=(0.05, 1.0),  # radius, radiance of DISK: the closed-form intensity
            base=["--rig", "planar", "--preset", "small"],
            walls=[(1.2, DISK_WALL), (3.0, DISK_WALL), (10.0, DISK_WALL), (25.0, DISK_WALL)],
            gt_rays={},  # the closed form
            knobs=[
                knob("filter_spacing_mm", 22.75, sim=["--filter-spacing", "0.02275"]),
                knob("filter_spacing_mm", 91, sim=["--filter-spacing", "0.091"]),
                knob("screen_spacing_mm", 8.19, sim=["--screen-spacing", "0.00819"]),
                knob("screen_spacing_mm", 32.8, sim=["--screen-spacing", "0.0328"]),
                knob("screen_pixels", "120x100", sim=["--screen-pixels", "120,100"]),
                knob("screen_pixels", "480x400", sim=["--screen-pixels", "480,400"]),
                *degrees(1, 3, 4, 5),
                knob("margin", 0, sim=["--margin", "0"]),
                knob("rays", "1e7", sim=["--rays", "1e7"]),
                # The cylindrical quadrature costs ~20 s a disk wall: the near wall only (30 minutes).
                knob("rig", "cylindrical", sim=["--rig", "cylindrical", "--preset", "small"], only=[1.2]),
                knob("dual", "taps=2", conv=["--dual", "taps=2"]),
                knob("dual", "nonnegative", conv=["--nonnegative"]),
                knob("storage", "half", conv=["--storage", "half"]),
                photons(1e7), photons(3e7, 3e4),
                FARFIELD,
            ],
        ),
    },
    # The demo's version: both cases, four distances, five knobs on the headlight (filter
    # spacing, dual, storage, photon map, far field), on small rigs (< 2 min).
    "small": {
        "headlight": dict(
            lum=HEADLIGHT,
            base=["--rig", "planar", "--preset", "small", "--rays", "1e7"],
            # The demo's walls, so that it can pass its own ground truth (--ground-truth).
            walls=[(1.2, NEAR), (3.0, FAR), (10.0, FAR), (25.0, FAR)],
            gt_rays={1.2: "2e7", 3.0: "3e7", 10.0: "3e7", 25.0: "3e7"},
            knobs=[
                knob("filter_spacing_mm", 22.75, sim=["--filter-spacing", "0.02275"]),
                knob("dual", "taps=2", conv=["--dual", "taps=2"]),
                knob("storage", "half", conv=["--storage", "half"]),
                photons(3e6),
                FARFIELD,
            ],
        ),
        # The disk's closed form checks the chain on one knob and the rendering (the rest
        # are the full sweep's).
        "disk": dict(
            lum=DISK,
            intensity=(0.05, 1.0),
            base=["--rig", "planar", "--preset", "small", "--rays", "1e7"],
            walls=[(d, ["--window-deg", "-14,-14,14,14", "--pixel-deg", "0.5"]) for d in (1.2, 3.0, 10.0, 25.0)],
            gt_rays={},
            knobs=[
                knob("filter_spacing_mm", 91, sim=["--filter-spacing", "0.091"]),
                photons(3e6),
                FARFIELD,
            ],
        ),
    },
    # The test's: the disk's base and its far field at one distance (python/tests/test_report.py).
    "tiny": {
        "disk": dict(
            lum=DISK,
            base=["--rig", "planar", "--preset", "small", "--rays", "4e6"],
            walls=[(1.2, ["--window-deg", "-14,-14,14,14", "--pixel-deg", "0.5"])],
            gt_rays={},
            knobs=[FARFIELD],
        ),
    },
}


class Runner:
    """Runs nearfield commands, each logged, timed (wall clock) and measured (peak resident
    memory of the child, from wait4)."""

    def __init__(self, out: Path, verbose: bool):
        self.out, self.verbose, self.t0, self.steps = out, verbose, time.monotonic(), 0

    def __call__(self, what, args, log: Path):
        self.steps += 1
        print(f"report: [{time.monotonic() - self.t0:6.0f} s] {what}", flush=True)
        with open(log, "a") as f:
            f.write("$ nearfield " + " ".join(map(str, args)) + "\n")
            f.flush()
            t = time.monotonic()
            p = subprocess.Popen([str(NF), *map(str, args)], stdout=f, stderr=subprocess.STDOUT)
            _, status, usage = os.wait4(p.pid, 0)
            p.returncode = os.waitstatus_to_exitcode(status)
            seconds = time.monotonic() - t
        if p.returncode != 0:
            sys.stderr.write(Path(log).read_text()[-3000:])
            raise SystemExit(f"report: `{what}` failed (exit {p.returncode}); log {log}")
        return seconds, usage.ru_maxrss / 1024.0  # ru_maxrss: KiB on Linux


def wall_args_by_group(walls):
    """Distances sharing one wall window, in order: one render / ground-truth call each."""
    groups = []
    for d, w in walls:
        for g in groups:
            if g[1] == w:
                g[0].append(d)
                break
        else:
            groups.append(([d], w))
    return groups


def cm(d):
    return f"wall_{int(round(d * 100))}cm.exr"


def ground_truth(run, case, spec, work, reuse=None):
    """The case's ground-truth walls, traced once (the rig does not enter them), or taken
    from `reuse` (a folder of walls of the same lamp on the same grids, e.g. the demo's)."""
    gt = work / "ground-truth"
    if reuse:
        gt.mkdir(parents=True, exist_ok=True)
        for d, _ in spec["walls"]:
            src = Path(reuse) / cm(d)
            if not src.exists():
                raise SystemExit(f"report: --ground-truth {case}={reuse}: {src} missing")
            shutil.copy(src, gt / cm(d))
    for ds, w in wall_args_by_group(spec["walls"]):
        rays = max((float(spec["gt_rays"].get(d, "1e8")) for d in ds), default=1e8)
        if all((gt / cm(d)).exists() for d in ds):
            continue
        run(f"{case}: ground truth at {', '.join(f'{d:g}' for d in ds)} m" + ("" if spec["gt_rays"] else " (closed form)"),
            ["ground-truth", *spec["lum"], "--wall-distance", ",".join(f"{d:g}" for d in ds), *w, "--rays", f"{rays:g}",
             "--out", gt], work / "ground-truth.log")
    return gt


def luminous_size_m(manifest):
    """The luminaire's largest luminous dimension from the simulator's model in the manifest:
    the disk's diameter, the headlight's reflector aperture (for the five-times rule)."""
    model = json.loads(Path(manifest).read_text())["luminaire"].get("model", {})
    for key in ("aperture_radius_m", "radius_m"):
        if key in model:
            return 2 * float(model[key])
    return float("nan")


def render_and_compare(run, case, spec, nfl, method_args, label, outdir: Path, gt: Path, log: Path, headlight: bool, only=None):
    """Render the case's walls (those in `only`, if given) with one method and compare each
    with the ground truth; returns [(distance, render_s, compare record)]."""
    rows = []
    walls = [(d, w) for d, w in spec["walls"] if only is None or d in only]
    for ds, w in wall_args_by_group(walls):
        rec = outdir / f"render-{ds[0]:g}.json"
        # The near-field renders without their far-field difference maps (the far field is a
        # run of its own here): half the work of a cylindrical wall.
        method = method_args if "--far-field" in method_args else [*method_args, "--near-field", "--no-difference"]
        # Each wall compared with the ground truth's of the same name by render itself
        # (`--compare-to`: the record `compare` would write, without a process a wall).
        extra = ["--cut-off", CUT_LINES] if headlight and min(ds) >= 3 else []
        run(f"{case}: render and compare {label} at {', '.join(f'{d:g}' for d in ds)} m",
            ["render", nfl, "--wall-distance", ",".join(f"{d:g}" for d in ds), *w, *method, "--compare-to", gt,
             "--within-deg", "30", *extra, "--out", outdir, "--json", rec], log)
        walls = {round(x["distance_m"], 6): x for x in json.loads(rec.read_text())["walls"]}
        for d in ds:
            wall = walls[round(d, 6)]
            rows.append((d, wall["render_s"], wall["compare"]))
    return rows


def intensity_error(run, case, spec, nfl, d: Path, log: Path):
    """`nearfield intensity` of the file on 1° × 15° (γ ≤ 14°, where the disk's rigs measure)
    against the Lambertian disk's I(γ) = L·πr²·cos γ: RMS and max of the difference and the
    peak ratio, in the shape of a compare record; directions the file did not measure (nan)
    are left out."""
    radius, radiance = spec["intensity"]
    table = d / "intensity.csv"
    seconds, _ = run(f"{case}: intensity", ["intensity", nfl, "--c-step", "15", "--gamma-step", "1", "--gamma-max", "14", "-o", table], log)
    with open(table) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    i0 = radiance * math.pi * radius * radius
    diffs, peak = [], 0.0
    for r in rows[1:]:
        g = math.radians(float(r[0]))
        for v in map(float, r[1:]):
            if v == v:
                diffs.append((v - i0 * math.cos(g)) / i0)
                peak = max(peak, v)
    rms = 100 * math.sqrt(sum(x * x for x in diffs) / len(diffs)) if diffs else float("nan")
    mx = 100 * max(map(abs, diffs)) if diffs else float("nan")
    return math.inf, seconds, {"lit": {"rms_lit_pct": rms, "max_lit_pct": mx, "peak_ratio": peak / i0}}


def sweep(config, out: Path, reuse_gt=None, verbose=False, acquisitions=None):
    out.mkdir(parents=True, exist_ok=True)
    run = Runner(out, verbose)
    rows, details = [], []
    for case, spec in CONFIGS[config].items():
        work = out / "runs" / case
        work.mkdir(parents=True, exist_ok=True)
        headlight = "headlight" in spec["lum"]
        gt = ground_truth(run, case, spec, work, (reuse_gt or {}).get(case))
        base_acq = None
        variants = [knob("base", "base")] + spec["knobs"]
        # A rig measured elsewhere (scripts/demo's acquisition, --acquisition): converted and
        # rendered like the others, so the recommendations weigh the rig the demo uses too.
        for label, folder, record in (acquisitions or {}).get(case, []):
            variants.append(dict(knob("rig", label), acq=(Path(folder), Path(record))))
        for i, kb in enumerate(variants):
            name = f"{i:02d}-{kb['knob']}-{kb['value']}".replace(" ", "_").replace("/", "_")
            d = work / name
            d.mkdir(exist_ok=True)
            log = d / "log.txt"
            log.write_text("")
            # The acquisition: the base one unless the knob changes the rig.
            if kb.get("acq"):
                acq = kb["acq"][0]
                sim = json.loads(kb["acq"][1].read_text())
            elif kb["sim"] or base_acq is None:
                acq = d / "acquisition"
                sim_args = list(spec["base"])
                # A later --rig/--preset replaces the base's (the cylindrical rig has its own preset).
                if "--rig" in kb["sim"]:
                    sim_args = [a for a in sim_args if a not in ("--rig", "planar", "--preset", "headlight", "small")]
                run(f"{case} {kb['knob']} {kb['value']}: simulate", ["simulate", *spec["lum"], *sim_args, *kb["sim"], "--seed", "1",
                                                                      "--out", acq, "--json", d / "simulate.json"], log)
                sim = json.loads((d / "simulate.json").read_text())
                if base_acq is None:
                    base_acq = (acq, sim)
            else:
                acq, sim = base_acq
            # The file: the base one for render variants.
            if kb["render"] and i > 0:
                nfl, conv, conv_s, conv_mb = base_file
            else:
                nfl = d / f"{case}.nfl"
                conv_s, conv_mb = run(f"{case} {kb['knob']} {kb['value']}: convert",
                                      ["convert", acq / "manifest.json", "-o", nfl, *kb["conv"], "--json", d / "convert.json"], log)
                conv = json.loads((d / "convert.json").read_text())
                if i == 0:
                    base_file = (nfl, conv, conv_s, conv_mb)
            method, margs = kb["render"] or ("quadrature", ["--method", "quadrature"])
            results = render_and_compare(run, case, spec, nfl, margs, f"{kb['knob']} {kb['value']}", d, gt, log, headlight,
                                         kb["only"])
            file_mb = nfl.stat().st_size / 1e6
            if spec.get("intensity") and not kb["render"]:
                # The far-field intensity against the disk's closed form (distance: infinity).
                results.append(intensity_error(run, case, spec, nfl, d, log))
            for dist, render_s, c in results:
                lit = c["lit"]
                row = dict(case=case, knob=kb["knob"], value=kb["value"], images=sim["images"],
                           lab_hours=sim["lab_seconds"] / 3600, convert_s=conv["convert_s"], convert_mb=conv_mb, file_mb=file_mb,
                           render_method="intensity" if math.isinf(dist) else method, render_s=render_s, distance_m=dist, rms_lit_pct=lit["rms_lit_pct"],
                           max_pct=lit["max_lit_pct"], peak_ratio=lit["peak_ratio"])
                rows.append(row)
                details.append(dict(row, camera_pixels=sim["camera_pixels"], run=str(d.relative_to(out)),
                                    cut_off_error_deg=c.get("cut_off", {}).get("max_position_error_deg"),
                                    measured_rms_lit_pct=c.get("measured_part", {}).get("rms_lit_pct"),
                                    luminous_size_m=luminous_size_m(acq / "manifest.json")))
            # What a run leaves: its walls, records and log; the acquisition and the file are
            # large (the headlight's: ~1 GB and ~100 MB) and remade from the seeds on demand.
            if config == "full" and i > 0:
                if kb["sim"]:
                    shutil.rmtree(d / "acquisition", ignore_errors=True)
                if not kb["render"] and nfl != base_file[0]:
                    nfl.unlink(missing_ok=True)
        if config == "full":
            shutil.rmtree(base_acq[0], ignore_errors=True)
    return rows, details, time.monotonic() - run.t0


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in COLUMNS})


def pareto(points):
    """Indices of the non-dominated points (cost, error): nothing else is both cheaper (or as
    cheap) and more accurate."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def is_rig_row(r):
    """Rows that vary the acquisition or the conversion (rendered by quadrature)."""
    return r["render_method"] == "quadrature"


KNOB_COLORS = {"base": "black", "filter_spacing_mm": "tab:blue", "screen_distance_m": "tab:orange", "screen_spacing_mm": "tab:green",
               "screen_pixels": "tab:olive", "degree": "tab:red", "margin": "tab:purple", "rays": "tab:brown", "rig": "tab:pink",
               "dual": "tab:cyan", "storage": "tab:gray"}


def plot_pareto(plt, rows, case, path):
    dists = sorted({r["distance_m"] for r in rows if r["case"] == case and math.isfinite(r["distance_m"])})
    cols = min(2, len(dists))
    nrow = (len(dists) + cols - 1) // cols
    fig, axes = plt.subplots(nrow, cols, figsize=(6.2 * cols, 4.6 * nrow), squeeze=False)
    for ax in axes.flat[len(dists):]:
        ax.set_visible(False)
    for ax, dist in zip(axes.flat, dists):
        sel = [r for r in rows if r["case"] == case and r["distance_m"] == dist and is_rig_row(r)]
        seen = set()
        for r in sel:
            c = KNOB_COLORS.get(r["knob"], "tab:gray")
            ax.scatter(r["lab_hours"], r["rms_lit_pct"], color=c, s=36, zorder=3,
                       label=r["knob"] if r["knob"] not in seen else None, edgecolor="black" if r["knob"] == "base" else "none")
            seen.add(r["knob"])
            ax.annotate(r["value"] if r["knob"] != "base" else "base", (r["lab_hours"], r["rms_lit_pct"]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
        front = pareto([(r["lab_hours"], r["rms_lit_pct"]) for r in sel])
        fx = [sel[i]["lab_hours"] for i in front]
        fy = [sel[i]["rms_lit_pct"] for i in front]
        if fx:
            ax.step(fx + [max(r["lab_hours"] for r in sel) * 1.3], fy + [fy[-1]], where="post", color="black", lw=1, ls="--",
                    label="Pareto front", zorder=2)
        for target in (1.0, 2.0):
            ax.axhline(target, color="0.6", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("modelled lab time (hours)")
        ax.set_ylabel("RMS over the lit region (% of peak)")
        ax.set_title(f"{case}, wall at {dist:g} m")
        ax.grid(True, which="both", alpha=0.25)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    fig.suptitle(f"{case}: error of the quadrature wall against the ground truth vs. what the acquisition costs\n"
                 "(one knob varied from the base rig at a time; dotted: 1 % and 2 %)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_distance(plt, rows, details, path):
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(6.2 * len(cases), 4.4), squeeze=False)
    for ax, case in zip(axes.flat, cases):
        for method, style, label in (("quadrature", dict(color="tab:blue", marker="o"), "near field (quadrature)"),
                                     ("farfield", dict(color="tab:red", marker="s"), "far field (point source)")):
            sel = sorted((r for r in rows if r["case"] == case and r["knob"] in ("base", "render") and r["render_method"] == method
                          and (method != "quadrature" or r["knob"] == "base")), key=lambda r: r["distance_m"])
            ax.plot([r["distance_m"] for r in sel], [r["rms_lit_pct"] for r in sel], label=label, **style)
        size = next((d["luminous_size_m"] for d in details if d["case"] == case and d["knob"] == "base"), float("nan"))
        if size == size:
            ax.axvline(5 * size, color="0.4", ls="--", lw=1)
            ax.annotate(f"five-times rule\n5 × {size * 1000:.0f} mm", (5 * size, ax.get_ylim()[1]), fontsize=8, va="top",
                        xytext=(4, -4), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall distance (m)")
        ax.set_ylabel("RMS over the lit region (% of peak)")
        ax.set_title(f"{case}: near field vs. far field, base rig")
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_render(plt, rows, path):
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(6.2 * len(cases), 4.4), squeeze=False)
    markers = {"quadrature": "o", "photons": "^", "farfield": "s"}
    for ax, case in zip(axes.flat, cases):
        sel = [r for r in rows if r["case"] == case and (r["knob"] == "render" or r["knob"] == "base")
               and r["render_method"] != "intensity"]
        dists = sorted({r["distance_m"] for r in sel})
        colors = dict(zip(dists, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]))
        for r in sel:
            ax.scatter(r["render_s"], r["rms_lit_pct"], marker=markers[r["render_method"]], color=colors[r["distance_m"]], s=36)
            if r["render_method"] == "photons":
                ax.annotate(r["value"].replace("photons ", ""), (r["render_s"], r["rms_lit_pct"]), fontsize=6, xytext=(3, 2),
                            textcoords="offset points")
        for d, c in colors.items():
            ax.scatter([], [], color=c, label=f"{d:g} m")
        for m, mk in markers.items():
            ax.scatter([], [], color="0.4", marker=mk, label=m)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time of one wall (s, this machine)")
        ax.set_ylabel("RMS over the lit region (% of peak)")
        ax.set_title(f"{case}: render error vs. render time (base file)")
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fmt_cost(r):
    return (f"{r['images']} images, {r['lab_hours']:.2f} lab hours, convert {r['convert_s']:.1f} s / {r['convert_mb']:.0f} MB, "
            f"file {r['file_mb']:.1f} MB")


def recommendations(rows, details):
    """Computed from the table: for each case, distance and target, the cheapest rig (lab
    time, then file size) whose quadrature wall meets it, with the peak within 3 %; then the
    fastest render method that does; then where the far field is good enough."""
    out = []
    for case in sorted({r["case"] for r in rows}):
        out.append(f"### {case}")
        out.append("")
        for dist in sorted({r["distance_m"] for r in rows if r["case"] == case and math.isfinite(r["distance_m"])}):
            rig = [r for r in rows if r["case"] == case and r["distance_m"] == dist and is_rig_row(r)]
            for target in (2.0, 1.0, 0.5):
                ok = [r for r in rig if r["rms_lit_pct"] <= target and abs(r["peak_ratio"] - 1) <= 0.03]
                if ok:
                    b = min(ok, key=lambda r: (r["lab_hours"], r["file_mb"], r["rms_lit_pct"]))
                    what = "the base rig" if b["knob"] == "base" else f"{b['knob']} = {b['value']}"
                    out.append(f"- for ≤ {target:g} % RMS at {dist:g} m, peak within 3 %: {what} — {fmt_cost(b)}; measured {b['rms_lit_pct']:.2f} % "
                               f"(max {b['max_pct']:.1f} %, peak ratio {b['peak_ratio']:.3f})")
                else:
                    b = min(rig, key=lambda r: r["rms_lit_pct"])
                    what = "the base rig" if b["knob"] == "base" else f"{b['knob']} = {b['value']}"
                    why = ("" if b["rms_lit_pct"] > target else
                           f" (its RMS does, but no run with it holds the peak within 3 %)")
                    out.append(f"- for ≤ {target:g} % RMS at {dist:g} m, peak within 3 %: no configuration tried reaches it{why}; "
                               f"the closest is {what} at {b['rms_lit_pct']:.2f} % (peak ratio {b['peak_ratio']:.3f}) — {fmt_cost(b)}")
                    break
            rend = [r for r in rows if r["case"] == case and r["distance_m"] == dist and r["knob"] in ("base", "render")]
            base = next(r for r in rend if r["knob"] == "base")
            near_ok = [r for r in rend if r["render_method"] != "farfield" and r["rms_lit_pct"] <= 1.3 * base["rms_lit_pct"]]
            fast = min(near_ok, key=lambda r: r["render_s"])
            slower = [r for r in rend if r["render_method"] == "photons"]
            best_ph = min(slower, key=lambda r: r["rms_lit_pct"]) if slower else None
            line = (f"- rendering at {dist:g} m: {fast['render_method']} ({fast['value']}) is the fastest within 1.3× of the "
                    f"quadrature's error: {fast['rms_lit_pct']:.2f} % in {fast['render_s']:.2f} s")
            if best_ph:
                line += (f"; the best photon map tried ({best_ph['value']}) reaches {best_ph['rms_lit_pct']:.2f} % in "
                         f"{best_ph['render_s']:.1f} s ({best_ph['rms_lit_pct'] / max(base['rms_lit_pct'], 1e-9):.1f}× the quadrature's error)")
            out.append(line)
        inten = [r for r in rows if r["case"] == case and r["render_method"] == "intensity"]
        if inten:
            base = next((r for r in inten if r["knob"] == "base"), inten[0])
            best = min(inten, key=lambda r: (r["rms_lit_pct"], r["lab_hours"]))
            what = "the base rig" if best["knob"] == "base" else f"{best['knob']} = {best['value']}"
            out.append(f"- far-field intensity against the closed form (γ ≤ 14°): the base rig {base['rms_lit_pct']:.2f} % RMS of "
                       f"I₀ (peak ratio {base['peak_ratio']:.4f}); the best run, {what}, {best['rms_lit_pct']:.2f} % — "
                       f"{fmt_cost(best)}")
        far = sorted((r for r in rows if r["case"] == case and r["render_method"] == "farfield"), key=lambda r: r["distance_m"])
        size = next((d["luminous_size_m"] for d in details if d["case"] == case and d["knob"] == "base"), float("nan"))
        for target in (2.0, 1.0):
            first = next((r for r in far if r["rms_lit_pct"] <= target and all(q["rms_lit_pct"] <= target for q in far
                                                                                if q["distance_m"] >= r["distance_m"])), None)
            rule = f"5 × {size * 1000:.0f} mm = {5 * size:.2f} m" if size == size else "unknown size"
            if first:
                out.append(f"- far field within {target:g} % RMS from {first['distance_m']:g} m on (of the walls measured; the "
                           f"five-times rule says {rule})")
            else:
                worst = far[-1] if far else None
                out.append(f"- far field within {target:g} % RMS: at none of the walls measured (at {worst['distance_m']:g} m still "
                           f"{worst['rms_lit_pct']:.2f} %, peak ratio {worst['peak_ratio']:.3f}); the five-times rule ({rule}) "
                           f"does not hold for this lamp" if worst else "- no far-field rows")
        out.append("")
    return out


def write_report(out: Path, config, rows, details, seconds):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = sorted({r["case"] for r in rows})
    pictures = []
    for case in cases:
        p = f"pareto_{case}.png"
        plot_pareto(plt, rows, case, out / p)
        pictures.append((p, f"{case}: lit-region RMS of the quadrature wall against the ground truth, one panel per wall "
                            "distance, against the modelled lab time of the acquisition; each point one knob varied from the "
                            "base rig (labels: its value); dashed: the Pareto front (nothing cheaper is more accurate)."))
    plot_distance(plt, rows, details, out / "distance.png")
    pictures.append(("distance.png", "Near field (quadrature of the base file) and far field (the same file's intensity as a "
                                     "point source) against the ground truth at each wall distance; dashed: five times the "
                                     "luminous size, the photometric rule of thumb for the far field."))
    plot_render(plt, rows, out / "render.png")
    pictures.append(("render.png", "Render error against render time for the base file: exact quadrature, photon maps "
                                   "(photon count and k in the labels), far field; colour = wall distance."))
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    L = [f"# What accuracy costs in time ({config} sweep)", "",
         f"Generated by `scripts/report.py --config {config}` in {seconds / 60:.1f} min on {os.cpu_count()} cores ({cpu}), "
         f"{time.strftime('%Y-%m-%d', time.gmtime())}. Every number is measured by `build/bin/nearfield` (`--json` records "
         "in `runs/`); errors are reproducible (fixed seeds), times are this machine's.", "",
         "**Errors**: `nearfield compare` against the direct ground truth (the simulator's traced walls; the disk's closed "
         "form), over the lit region (ground truth > 5 % of its peak): RMS and maximum in % of the peak, and the peak ratio.",
         "**Cost**: images (filter positions), the lab-time model of `lab_time.h` (each image: 2 s to step and settle the "
         "filter stage + the camera's exposure bracket 1 + 1/16 + 1/256 s), conversion time and peak memory (the convert "
         "process's resident set), file size. **Render**: one wall's time inside `nearfield render`.", "",
         "## Recommendations (computed from the table below)", ""]
    L += recommendations(rows, details)
    L += ["## Pictures", ""]
    for p, cap in pictures:
        L += [f"![{p}]({p})", "", f"*{cap}*", ""]
    L += ["## Every run", "", "`accuracy.csv` holds these rows; the cut-off column is the largest position error of the "
          "headlight's cut-off on vertical lines at " + CUT_LINES + "° (`compare --cut-off`).", "",
          "| case | knob | value | images | lab h | convert s | convert MB | file MB | render | render s | wall m | RMS lit % | "
          "max % | peak ratio | cut-off error ° |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in details:
        cut = r["cut_off_error_deg"]
        L.append(f"| {r['case']} | {r['knob']} | {r['value']} | {r['images']} | {r['lab_hours']:.2f} | {r['convert_s']:.1f} | "
                 f"{r['convert_mb']:.0f} | {r['file_mb']:.1f} | {r['render_method']} | {r['render_s']:.2f} | {r['distance_m']:g} | "
                 f"{r['rms_lit_pct']:.3f} | {r['max_pct']:.2f} | {r['peak_ratio']:.4f} | "
                 f"{'—' if cut is None else f'{cut:.3f}'} |")
    (out / "report.md").write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", choices=sorted(CONFIGS), default="full", help="which sweep (default: full)")
    ap.add_argument("--out", required=True, type=Path, help="output folder")
    ap.add_argument("--readme", action="store_true", help="also copy the headlight's trade-off picture and the near-vs-far plot to docs/images/ (the pictures docs/RESULTS.md shows)")
    ap.add_argument("--ground-truth", action="append", default=[], metavar="CASE=DIR",
                    help="take CASE's ground-truth walls from DIR (same lamp, same walls: scripts/demo passes its own)")
    ap.add_argument("--acquisition", action="append", default=[], metavar="CASE=LABEL,DIR,RECORD",
                    help="also a row of CASE from the acquisition in DIR (its simulate --json RECORD), labelled 'rig = LABEL': "
                         "scripts/demo passes its own, so the sweep weighs the rig the demo uses")
    a = ap.parse_args()
    acquisitions = {}
    for g in a.acquisition:
        case, _, rest = g.partition("=")
        parts = rest.split(",")
        if case not in CONFIGS[a.config] or len(parts) != 3 or not all(parts):
            raise SystemExit(f"report: --acquisition {g!r}: expected CASE=LABEL,DIR,RECORD with CASE one of "
                             f"{sorted(CONFIGS[a.config])}")
        for f in (Path(parts[1]) / "manifest.json", Path(parts[2])):
            if not f.is_file():
                raise SystemExit(f"report: --acquisition {g!r}: {f} is not a file")
        acquisitions.setdefault(case, []).append(tuple(parts))
    reuse = {}
    for g in a.ground_truth:
        case, _, folder = g.partition("=")
        if case not in CONFIGS[a.config] or not folder:
            raise SystemExit(f"report: --ground-truth {g!r}: expected CASE=DIR with CASE one of {sorted(CONFIGS[a.config])}")
        reuse[case] = folder
    if not NF.exists():
        raise SystemExit(f"report: {NF} not found: build first (scripts/build)")
    rows, details, seconds = sweep(a.config, a.out, reuse, acquisitions=acquisitions)
    write_csv(a.out / "accuracy.csv", rows)
    (a.out / "details.json").write_text(json.dumps(details, indent=1))
    write_report(a.out, a.config, rows, details, seconds)
    if a.readme:
        # The pictures docs/RESULTS.md shows (the report itself stays in --out: it is generated).
        shutil.copy(a.out / "pareto_headlight.png", ROOT / "docs" / "images" / "tradeoff.png")
        shutil.copy(a.out / "distance.png", ROOT / "docs" / "images" / "tradeoff_distance.png")
    print(f"report: {a.out}/report.md, accuracy.csv ({len(rows)} rows) and plots in {seconds / 60:.1f} min")


if __name__ == "__main__":
    main()
