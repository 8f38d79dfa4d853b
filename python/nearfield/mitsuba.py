"""A Mitsuba 3 emitter for .nfl light fields: ``import nearfield.mitsuba`` registers the
plugin ``nearfield`` (parameters ``filename``, ``to_world``) with the variant already set.

    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    import nearfield.mitsuba                      # registers type "nearfield"
    scene = mi.load_dict({..., "lamp": {"type": "nearfield", "filename": "lamp.nfl",
                                        "to_world": mi.ScalarTransform4f().translate([0, 1, 0])}})

Parameters:

    ==========  ==========================================================================
    filename    the .nfl file (single channel; planar)
    to_world    rigid luminaire-to-world transform (default: identity; origin at the
                source, optical axis +z, metres)
    sampler     ``exact`` (default) or ``cached``: LightSource's sample_li samplers
                (docs/LIGHT_SOURCE.md). Through this scalar, per-sample Python emitter the
                round trip dominates a cached sample's few µs, and the cached sampler's
                per-point variance (relative std ~0.2 on the disk) costs more than it saves
                on a wall facing the lamp; ``cached`` pays off where the exact sampler's
                0.1–0.9 ms a fresh point dominates.
    ==========  ==========================================================================

Everything is the SDK's ``LightSource`` (light_source.h): ``sample_direction`` is its
next-event estimation (the density of the light arriving at the shading point: zero variance
on a non-negative file for surfaces facing the lamp), ``pdf_direction`` its pdf_li,
``eval_direction`` its li, ``sample_ray`` its sample_le (weight = radiance·cos θ /
(pdf_pos·pdf_dir)), ``bbox`` its emitting rectangle on S.

The emitter has no shape: rays cannot hit it, so it is flagged like Mitsuba's point and spot
lights (``DeltaPosition``) and its samples carry ``delta = True``, which gives next-event
estimation the whole MIS weight — the estimate stays unbiased because BSDF sampling can never
reach the light. Single-channel files are rendered grey (the channel in every colour
component); three-channel files are refused until sampling per channel is designed.
Scalar variants only (one call per sample, through the Python bindings).
"""
import numpy as np

import mitsuba as mi

from . import LightField, LightSource, LiSamplerSettings

if not mi.variant() or not mi.variant().startswith("scalar"):
    raise ImportError(f"nearfield.mitsuba: set a scalar Mitsuba variant first (mi.set_variant('scalar_rgb')); "
                      f"the variant is {mi.variant()!r}")


def _matrix(t):
    """A Mitsuba ScalarTransform4f as a row-major numpy 4×4."""
    return np.array(t.matrix, dtype=float).reshape(4, 4)


class NearfieldEmitter(mi.Emitter):
    def __init__(self, props):
        super().__init__(props)
        if "filename" not in props:
            raise ValueError("nearfield emitter: the parameter 'filename' (a .nfl file) is required")
        self.filename = str(props["filename"])
        self.lf = LightField(self.filename)
        if len(self.lf.channels) != 1:
            raise ValueError(f"nearfield emitter: {self.filename}: {len(self.lf.channels)} channels; this plugin renders "
                             "single-channel files only")
        m = _matrix(props["to_world"]) if "to_world" in props else np.eye(4)
        sampler = str(props["sampler"]) if "sampler" in props else "exact"
        self.ls = LightSource(self.lf, 0, m, li=LiSamplerSettings(method=sampler))
        self.m_flags = mi.EmitterFlags.DeltaPosition
        b = self.ls.bounds()
        self._bbox = mi.BoundingBox3f(mi.Point3f(b[0], b[1], b[2]), mi.Point3f(b[3], b[4], b[5]))

    def sample_direction(self, it, sample, active=True):
        x = np.array([[it.p[0], it.p[1], it.p[2]]])
        q = self.ls.sample_li(x, np.array([[sample[0], sample[1]]]))
        ds = mi.DirectionSample3f()
        pdf = float(q.pdf[0])
        if not pdf > 0:
            ds.pdf = 0.0
            return ds, mi.Color3f(0.0)
        p, wi = q.point[0], q.wi[0]
        n = self.ls.surface().normal
        ds.p = mi.Point3f(p[0], p[1], p[2])
        ds.n = mi.Normal3f(n[0], n[1], n[2])
        ds.d = mi.Vector3f(wi[0], wi[1], wi[2])
        ds.dist = float(q.distance[0])
        ds.pdf = pdf
        ds.delta = True
        ds.time = it.time
        ds.emitter = self
        return ds, mi.Color3f(float(q.radiance[0]) / pdf)

    def pdf_direction(self, it, ds, active=True):
        x = np.array([[it.p[0], it.p[1], it.p[2]]])
        return float(self.ls.pdf_li(x, np.array([[ds.d[0], ds.d[1], ds.d[2]]]))[0])

    def eval_direction(self, it, ds, active=True):
        x = np.array([[it.p[0], it.p[1], it.p[2]]])
        return mi.Color3f(float(self.ls.li(x, np.array([[ds.d[0], ds.d[1], ds.d[2]]]))[0]))

    def eval(self, si, active=True):
        return mi.Color3f(0.0)  # no surface: rays never hit this emitter

    def sample_ray(self, time, sample1, sample2, sample3, active=True):
        e = self.ls.sample_le(np.array([[sample1, sample2[0], sample2[1], sample3[0], sample3[1]]]))
        o, d = e.origin[0], e.direction[0]
        ray = mi.Ray3f(mi.Point3f(o[0], o[1], o[2]), mi.Vector3f(d[0], d[1], d[2]), time)
        return ray, mi.Color3f(float(e.weight[0]))

    def bbox(self):
        return self._bbox

    def traverse(self, callback):
        pass

    def to_string(self):
        return f"NearfieldEmitter[filename={self.filename!r}, power={self.ls.power():.6g}]"


mi.register_emitter("nearfield", lambda props: NearfieldEmitter(props))


def wall_patch_scene(lamp, centre=(0.0, 0.0), half=0.005, pixels=48, spp=1, seed=0, distance=1.2):
    """A scene that measures an emitter's irradiance: a diffuse wall (reflectance 1, so its
    radiance is E/π) at z = `distance` facing the lamp, seen by an orthographic camera over
    the square of half-width `half` (m) around `centre`, with Mitsuba's `direct` integrator
    (one emitter sample per pixel sample, no BSDF samples: next-event estimation only).
    `lamp` is the emitter's scene dict, e.g. {"type": "nearfield", "filename": path}."""
    T = mi.ScalarTransform4f
    cx, cy = centre
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {"type": "orthographic",
                   "to_world": T().look_at(origin=[cx, cy, distance - 0.7], target=[cx, cy, distance], up=[0, 1, 0])
                   @ T().scale([half, half, 1]),
                   "film": {"type": "hdrfilm", "width": pixels, "height": pixels, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": spp, "seed": seed}},
        "wall": {"type": "rectangle", "to_world": T().translate([0, 0, distance]) @ T().rotate([1, 0, 0], 180) @ T().scale(0.5),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}},
        "lamp": lamp,
    })
