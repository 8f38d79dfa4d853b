"""Walls lit by a light field, plotted with matplotlib: the irradiance at a near and a far
distance with isolines at 10, 50 and 90 % of each wall's peak, the far-field (point-source)
prediction of the near wall, their difference (near minus far, % of the near peak), and a
profile through the near wall's brightest point.

    python examples/plot_walls.py FILE.nfl [--near 0.5] [--far 3] [--half-angle 20] -o walls.png

Walls are in angle (degrees from the optical axis) so that near and far compare; values
are exact integrals of the light field (LightField.wall_irradiance), no sampling.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")  # files, no display
import matplotlib.pyplot as plt  # noqa: E402

import nearfield as nf  # noqa: E402


def wall(lf: nf.LightField, distance: float, deg: np.ndarray, far: bool = False) -> np.ndarray:
    """E (W/m² or lx) on the wall at `distance` over the angles `deg` on both axes."""
    xs = distance * np.tan(np.radians(deg))
    return (lf.far_field_wall if far else lf.wall_irradiance)(distance, xs, xs)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("nfl")
    p.add_argument("--near", type=float, default=0.5, help="near wall distance, m (default %(default)s)")
    p.add_argument("--far", type=float, default=3.0, help="far wall distance, m (default %(default)s)")
    p.add_argument("--half-angle", type=float, default=15.0, help="walls cover ±this, degrees (default %(default)s)")
    p.add_argument("--pixels", type=int, default=121, help="samples per axis (default %(default)s)")
    p.add_argument("-o", "--out", required=True, help="the PNG to write")
    a = p.parse_args(argv)

    lf = nf.LightField(a.nfl)
    unit = "W/m²" if nf.read_header(a.nfl).units == "radiometric" else "lx"
    deg = np.linspace(-a.half_angle, a.half_angle, a.pixels)
    near, far = wall(lf, a.near, deg), wall(lf, a.far, deg)
    near_ff = wall(lf, a.near, deg, far=True)
    diff = 100 * (near - near_ff) / near.max()
    extent = [deg[0], deg[-1], deg[0], deg[-1]]

    fig, ax = plt.subplots(2, 3, figsize=(15, 9.5))
    for axis, e, title in ((ax[0, 0], near, f"near field at {a.near:g} m"),
                           (ax[0, 1], far, f"near field at {a.far:g} m"),
                           (ax[0, 2], near_ff, f"far field (point source) at {a.near:g} m")):
        im = axis.imshow(e, origin="lower", extent=extent, cmap="inferno")
        cs = axis.contour(deg, deg, e, levels=[0.1 * e.max(), 0.5 * e.max(), 0.9 * e.max()],
                          colors=["#4fc3f7", "#81c784", "white"], linewidths=0.8)
        axis.clabel(cs, fmt={lv: f"{f}%" for lv, f in zip(cs.levels, (10, 50, 90))}, fontsize=7)
        axis.set_title(f"{title}\npeak {e.max():.4g} {unit}")
        axis.set_xlabel("horizontal (deg)")
        axis.set_ylabel("vertical (deg)")
        fig.colorbar(im, ax=axis, label=unit, shrink=0.8)
    lim = max(abs(diff.min()), abs(diff.max()), 1e-9)
    im = ax[1, 0].imshow(diff, origin="lower", extent=extent, cmap="RdBu_r", vmin=-lim, vmax=lim)
    ax[1, 0].set_title(f"near − far field at {a.near:g} m (% of the near peak)\n"
                       f"range {diff.min():+.1f} … {diff.max():+.1f} %")
    fig.colorbar(im, ax=ax[1, 0], label="%", shrink=0.8)
    # The profile through the near wall's brightest point, vertical, both walls normalised.
    iy, ix = np.unravel_index(np.argmax(near), near.shape)
    for e, label in ((near, f"near field {a.near:g} m"), (near_ff, f"far field {a.near:g} m"),
                     (far, f"near field {a.far:g} m")):
        ax[1, 1].plot(deg, e[:, ix] / e.max(), label=label)
    ax[1, 1].set_title(f"vertical profile at {deg[ix]:+.1f}° (through the near peak)")
    ax[1, 1].set_xlabel("vertical (deg)")
    ax[1, 1].set_ylabel("E / peak")
    ax[1, 1].legend(fontsize=8)
    ax[1, 1].grid(alpha=0.3)
    # Lit area: the share of the wall above 5 % of its peak, as the distance grows.
    ax[1, 2].axis("off")
    lit = lambda e: 100 * float(np.mean(e > 0.05 * e.max()))  # noqa: E731
    ax[1, 2].text(0.0, 0.9, "\n".join([
        f"file: {a.nfl.rsplit('/', 1)[-1]}",
        f"flux {lf.flux():.5g} {'W' if unit == 'W/m²' else 'lm'}",
        f"lit share (> 5 % of peak): {lit(near):.1f} % near, {lit(far):.1f} % far",
        f"near − far over the lit region: max |·| "
        f"{float(np.abs(diff[near > 0.05 * near.max()]).max()):.1f} % of the peak",
        f"peak × d²: {near.max() * a.near**2:.4g} near, {far.max() * a.far**2:.4g} far",
    ]), va="top", fontsize=10, family="monospace")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}: near peak {near.max():.6g} {unit} at ({deg[ix]:+.2f}, {deg[iy]:+.2f}) deg, "
          f"far peak {far.max():.6g} {unit}, near-far range {diff.min():+.2f} .. {diff.max():+.2f} % of the near peak")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
