"""The built-in headlight rendered by Mitsuba 3's own `path` integrator through the nearfield
emitter plugin: its beam on a wall 3 m ahead, and the lamp in Mitsuba's Cornell box.

    .venv/bin/python examples/mitsuba_headlight.py --out out/mitsuba [--nfl LAMP.nfl]
        [--spp N] [--width W] [--preset headlight|small] [--rays N] [--variant V]

Without --nfl it simulates the headlight through the rig and converts the acquisition with
the non-negative projection (the file a path tracer should sample: next-event estimation is
exact per sample on it, see docs/LIGHT_SOURCE.md). Writes wall.exr, cornell.exr (linear radiance,
W/(m^2 sr)), a tone-mapped PNG of each and mitsuba_headlight.png (both side by side), and
prints the wall's brightest pixel against the SDK's own quadrature at the point it sees,
and the Cornell box's noise: two renders of different seeds, their relative difference over
the lit back wall.

The default variant is llvm_ad_rgb (the plugin gets whole wavefronts, one SDK call each);
scalar variants call it once per sample from Python (minutes instead of seconds).
"""
import argparse
import math
import os
import time

import numpy as np

import importlib

import mitsuba as mi

import nearfield
import nearfield as nf

WALL_Z = 3.0  # the wall's distance from the lamp along its axis, m
CAMERA = ([0.0, 0.35, -0.6], [0.0, -0.1, WALL_Z])  # behind and above the lamp, looking at the wall
WALL_FOV = 50.0  # degrees, horizontal
T = None  # mi.ScalarTransform4f, once the variant is set (main)


def light_field(args):
    """The .nfl to render: --nfl, or the headlight simulated and converted (non-negative)."""
    if args.nfl:
        return args.nfl
    work = os.path.join(args.out, "acquisition")
    sim = nf.simulate("headlight", work, preset=args.preset, rays=args.rays)
    path = os.path.join(args.out, "headlight-nonnegative.nfl")
    nf.convert(sim.manifest, path, nonnegative=True)
    return path


def wall_scene(path, width, height, spp):
    """A white diffuse wall (reflectance 0.8) at WALL_Z, 6 x 4 m, the lamp at the origin
    aimed along +z, a perspective camera behind it."""
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 2},
        "sensor": {"type": "perspective", "fov": WALL_FOV, "fov_axis": "x",
                   "to_world": T().look_at(origin=CAMERA[0], target=CAMERA[1], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp}},
        "wall": {"type": "rectangle",
                 "to_world": T().translate([0, 0, WALL_Z]) @ T().rotate([1, 0, 0], 180) @ T().scale([3, 2, 1]),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.8}}},
        "lamp": {"type": "nearfield", "filename": path},  # no surface: the camera is behind S
    })


def cornell_scene(path, width, spp, seed=0):
    """Mitsuba's Cornell box (a 2 x 2 x 2 room, read as metres) with its ceiling light taken
    out and the headlight at the open front, 0.9 m above the floor, aimed at the back wall
    and slightly down."""
    d = mi.cornell_box()
    del d["light"]
    d["integrator"] = {"type": "path", "max_depth": 6}
    d["sensor"]["film"]["width"] = d["sensor"]["film"]["height"] = width
    d["sensor"]["sampler"]["sample_count"] = spp
    d["sensor"]["sampler"]["seed"] = seed
    origin = [0.0, -0.1, 0.9]
    # The light without its surface: S lies 0.3 m ahead of the lamp, between the camera and
    # the beam's spot, and its rectangle (dark from behind) would hide the spot.
    d["lamp"] = {"type": "nearfield", "filename": path,
                 "to_world": T().look_at(origin=origin, target=[0.0, -0.35, -1.0], up=[0, 1, 0])}
    return mi.load_dict(d)


def lit_back_wall_noise(a, b):
    """Relative noise of one render from two of different seeds, over the lit back wall:
    the image's central half (the back wall in Mitsuba's Cornell view) where the mean is
    above 5 % of its peak there. RMS over those pixels of |a − b| / √2 over the mean."""
    la, lb = a[..., :3].mean(axis=2), b[..., :3].mean(axis=2)
    n = la.shape[0]
    c = slice(n // 4, 3 * n // 4)
    la, lb = la[c, c], lb[c, c]
    mean = 0.5 * (la + lb)
    lit = mean > 0.05 * mean.max()
    rel = (la - lb)[lit] / np.sqrt(2) / mean[lit]
    return float(np.sqrt(np.mean(rel ** 2))), int(lit.sum())


def render(scene, name, out):
    t0 = time.perf_counter()
    img = np.array(mi.render(scene))
    seconds = time.perf_counter() - t0
    mi.util.write_bitmap(os.path.join(out, name + ".exr"), img)
    return img, seconds


def tone_map(img):
    """Linear radiance to 8-bit sRGB: the 90th percentile of the lit pixels' luminance at
    the curve's middle grey, x / (1 + x) above it (a beam's hot spot and its dim spill
    both stay readable)."""
    lum = img[..., :3].mean(axis=2)
    lit = lum[lum > 0]
    x = img[..., :3] / max(np.percentile(lit, 90) if lit.size else 1.0, 1e-30)
    y = np.clip(x / (1 + x), 0, 1)
    srgb = np.where(y <= 0.0031308, 12.92 * y, 1.055 * np.power(y, 1 / 2.4) - 0.055)
    return (255 * srgb + 0.5).astype(np.uint8)


def wall_point(width, height, i, j, di=0.5, dj=0.5):
    """Where the camera's ray through the centre of pixel (row i, column j) meets the wall
    (Mitsuba's perspective camera: +x of the image to the left of the look direction)."""
    o, t = np.array(CAMERA[0]), np.array(CAMERA[1])
    f = (t - o) / np.linalg.norm(t - o)
    left = np.cross([0, 1, 0], f)
    left /= np.linalg.norm(left)
    up = np.cross(f, left)
    tx = math.tan(math.radians(WALL_FOV) / 2)
    ty = tx * height / width
    sx = (1 - 2 * (j + dj) / width) * tx
    sy = (1 - 2 * (i + di) / height) * ty
    d = f + sx * left + sy * up
    k = (WALL_Z - o[2]) / d[2]
    return o + k * d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--nfl", help="the light field to render (default: simulate and convert the headlight)")
    ap.add_argument("--spp", type=int, default=64, help="samples a pixel (default 64)")
    ap.add_argument("--width", type=int, default=192, help="image width in pixels (default 192)")
    ap.add_argument("--preset", default="headlight", help="rig preset when simulating (default headlight)")
    ap.add_argument("--rays", type=int, default=0, help="rays when simulating (default: the preset's)")
    ap.add_argument("--variant", default="llvm_ad_rgb", help="Mitsuba variant (default llvm_ad_rgb)")
    args = ap.parse_args()
    mi.set_variant(args.variant)
    importlib.import_module("nearfield.mitsuba")  # registers the emitter "nearfield" in the variant
    global T
    T = mi.ScalarTransform4f
    os.makedirs(args.out, exist_ok=True)
    path = light_field(args)

    w, h = args.width, args.width * 2 // 3
    wall, t_wall = render(wall_scene(path, w, h, args.spp), "wall", args.out)
    cornell, t_cornell = render(cornell_scene(path, args.width, args.spp), "cornell", args.out)
    second = np.array(mi.render(cornell_scene(path, args.width, args.spp, seed=1)))
    noise, lit = lit_back_wall_noise(cornell, second)
    mi.util.write_bitmap(os.path.join(args.out, "wall.png"), tone_map(wall))
    mi.util.write_bitmap(os.path.join(args.out, "cornell.png"), tone_map(cornell))
    # Side by side, the Cornell box scaled to the wall's height.
    rows = np.linspace(0, cornell.shape[0] - 1, h).astype(int)
    both = np.concatenate([tone_map(wall), np.zeros((h, 8, 3), np.uint8), tone_map(cornell)[rows][:, rows]], axis=1)
    mi.util.write_bitmap(os.path.join(args.out, "mitsuba_headlight.png"), both)

    # The wall's brightest pixel against the quadrature: radiance = 0.8 E / pi averaged over
    # the pixel's footprint (8 x 8 points; E from the SDK's exact wall integral of the same
    # file), and the point its centre sees.
    lum = wall[..., :3].mean(axis=2)
    i, j = np.unravel_index(np.argmax(lum), lum.shape)
    p = wall_point(w, h, i, j)
    lf = nf.LightField(path)
    offsets = (np.arange(8) + 0.5) / 8
    pts = np.array([wall_point(w, h, i, j, di, dj) for di in offsets for dj in offsets])
    e = np.mean([lf.wall_irradiance(WALL_Z, np.array([q[0]]), np.array([q[1]]))[0, 0] for q in pts])
    print(f"mitsuba_headlight: wall {w}x{h} at {args.spp} spp in {t_wall:.1f} s, Cornell box "
          f"{args.width}x{args.width} in {t_cornell:.1f} s ({args.variant})")
    print(f"mitsuba_headlight: Cornell box relative noise over the lit back wall (two seeds, {lit} pixels): "
          f"{100 * noise:.2f} %")
    print(f"mitsuba_headlight: brightest wall pixel ({i}, {j}) sees ({p[0]:.3f}, {p[1]:.3f}) m: "
          f"Mitsuba {lum[i, j]:.6g}, quadrature 0.8 E/pi {0.8 * e / math.pi:.6g} W/(m^2 sr) (the pixel's mean)")
    print(f"mitsuba_headlight: wrote {args.out}/wall.exr, cornell.exr, their PNGs and mitsuba_headlight.png")


if __name__ == "__main__":
    main()
