"""Issue 31, deciding by measuring: how a wide source (the green LED ray file of
../shared/data/tm25, which emits into a hemisphere) is best held. Each row projects the LED's
own rays (the exact dual, `nf.project_rays`) either onto one planar file (the import's
default: the rays within 45° of the axis) or onto cube-face slabs: one planar file per face of
a cube around the LED, rotated so that its +z is the face's axis, holding exactly the rays
whose largest direction component is along that axis (every ray in one slab, no seam gap,
no double count). Against the rays themselves splatted on three walls (blocks of flux per
area; the reference nothing of ours computed): the flux the files hold, their size, and per
wall the RMS of (field − rays) over the rays' shot noise and in % of each block.

    .venv/bin/python bench/bench_wide.py [--ray-file F] [--m-spacing A,B,...] [--out DIR]

The light field of a slab at a point is LightField.irradiance (Gauss–Legendre over its S)
at the point and normal rotated into the slab's frame; the slabs' irradiances add.
"""
import argparse
import math
import os
import tempfile
import time

import numpy as np

import nearfield as nf

LED = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data", "tm25",
                   "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY")
FACES = {"+z": (0, 0, 1), "+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "-z": (0, 0, -1)}


def rotation(axis):
    """A proper rotation R (rows: the slab's x, y, z in the source frame) with R·axis = +z."""
    z = np.asarray(axis, float)
    x = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.5 else np.array([1.0, 0.0, 0.0])
    x = x - z * (x @ z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z])


def cube_faces(o, d, f, out, m_spacing):
    """One slab per face that receives rays: [(face, R, LightField, path)]."""
    ax = np.argmax(np.abs(d), 1)
    sign = np.sign(d[np.arange(len(d)), ax])
    parts = []
    for name, axis in FACES.items():
        a = int(np.argmax(np.abs(axis)))
        sel = (ax == a) & (sign == np.sign(axis[a]))
        if not sel.any():
            continue
        R = rotation(axis)
        path = os.path.join(out, f"face{name}.nfl")
        # 54.8° > atan(√2): the whole square pyramid of the face's directions.
        nf.project_rays(o[sel] @ R.T, d[sel] @ R.T, f[sel], path, half_angle_deg=54.8, m_spacing_m=m_spacing,
                        photometric=True, threads=0)
        parts.append((name, R, nf.LightField(path), path))
    return parts


def splat(o, d, f, p0, normal, u, v, half, blocks):
    """The rays' flux per block area on the plane through p0 with `normal` (facing the
    source), over the square of half-width `half` spanned by u, v; and the rays per block."""
    den = d @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((p0 - o) @ normal) / den
    ok = (den < 0) & (t > 0)
    hit = o[ok] + t[ok, None] * d[ok]
    a, b = (hit - p0) @ u, (hit - p0) @ v
    rng = [[-half, half], [-half, half]]
    E, _, _ = np.histogram2d(a, b, bins=blocks, range=rng, weights=f[ok])
    N, _, _ = np.histogram2d(a, b, bins=blocks, range=rng)
    return E / (2 * half / blocks) ** 2, N


def field(parts, p0, normal, u, v, half, blocks, sub=4):
    """Each block's mean irradiance from the slabs (sub × sub points a block)."""
    n = blocks * sub
    c = -half + (np.arange(n) + 0.5) * 2 * half / n
    A, B = np.meshgrid(c, c, indexing="ij")
    pts = (p0 + A[..., None] * u + B[..., None] * v).reshape(-1, 3)
    E = np.zeros(len(pts))
    for R, lf in parts:
        E += lf.irradiance(pts @ R.T, np.ascontiguousarray(np.broadcast_to(normal @ R.T, pts.shape)))
    return E.reshape(blocks, sub, blocks, sub).mean(axis=(1, 3))


I3 = np.eye(3)
WALLS = [("axial 0.1 m", np.array([0, 0, 0.1]), np.array([0, 0, -1.0]), I3[0], I3[1], 0.15, 10),
         ("axial 0.5 m", np.array([0, 0, 0.5]), np.array([0, 0, -1.0]), I3[0], I3[1], 0.6, 10),
         ("side x = 0.3 m", np.array([0.3, 0, 0.2]), np.array([-1.0, 0, 0]), I3[1], I3[2], 0.25, 5)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ray-file", default=LED, help="a TM-25 ray file (default: the green LED)")
    ap.add_argument("--m-spacing", default="0.01638,0.0328,0.0655",
                    help="M knot spacings to try, m at the M plane 1.05 m from S (default 0.01638 (the import's), 0.0328, 0.0655)")
    ap.add_argument("--out", default=None, help="folder for the files (default: a temporary one)")
    args = ap.parse_args()
    r = nf.read_tm25(args.ray_file)
    o, d, f = (np.asarray(a) for a in (r.origins, r.directions, r.flux))
    out = args.out or tempfile.mkdtemp(prefix="bench_wide-")
    os.makedirs(out, exist_ok=True)
    total = f.sum()
    print(f"# {os.path.basename(args.ray_file)}: {len(f)} rays, {total:.4g} {'lm' if r.photometric else 'W'}; walls "
          "against the rays splatted in blocks (blocks of >= 50 rays): RMS of (field - rays)/shot noise, and in % of "
          "the block")
    walls = [(w, *splat(o, d, f, *w[1:])) for w in WALLS]
    head = " ".join(f"{w[0]:>22s}" for w in WALLS)
    print(f"{'coverage':12s} {'M spacing':>9s} {'flux %':>7s} {'MB':>6s} {'s':>5s} {head}")
    for spacing in (float(s) for s in args.m_spacing.split(",")):
        for coverage in ("cone 45°", "cube faces"):
            folder = os.path.join(out, f"{coverage.split()[0]}-{spacing:g}")
            os.makedirs(folder, exist_ok=True)
            t0 = time.perf_counter()
            if coverage == "cube faces":
                parts = cube_faces(o, d, f, folder, spacing)
            else:
                path = os.path.join(folder, "cone.nfl")
                nf.project_rays(o, d, f, path, m_spacing_m=spacing, photometric=True, threads=0)
                parts = [("+z", I3, nf.LightField(path), path)]
            seconds = time.perf_counter() - t0
            flux = sum(p[2].flux(0) for p in parts)
            mb = sum(os.path.getsize(p[3]) for p in parts) / 1e6
            cells = []
            for (name, p0, n, u, v, half, blocks), E_rays, N in walls:
                E = field([(p[1], p[2]) for p in parts], p0, n, u, v, half, blocks)
                lit = N >= 50
                z = (E - E_rays)[lit] / (E_rays[lit] / np.sqrt(N[lit]))
                rel = np.sqrt(np.mean(((E - E_rays) / E_rays)[lit] ** 2))
                cells.append(f"z {np.sqrt(np.mean(z ** 2)):5.2f}, {100 * rel:5.1f}%".rjust(22))
            print(f"{coverage:12s} {spacing:9.4g} {100 * flux / total:7.2f} {mb:6.1f} {seconds:5.1f} {' '.join(cells)}",
                  flush=True)
    shot = " ".join(f"{'shot ' + format(100 * np.sqrt(np.mean(1 / N[N >= 50])), '.1f') + '%':>22s}" for _, _, N in walls)
    print(f"{'(rays)':12s} {'':9s} {'':7s} {'':6s} {'':5s} {shot}")


if __name__ == "__main__":
    main()
