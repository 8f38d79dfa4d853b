"""A Mitsuba 3 emitter for .nfl light fields: ``import nearfield.mitsuba`` registers the
plugin ``nearfield`` in the current variant (``register()`` registers it in another).

    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")                 # or scalar_rgb, *_mono, *_spectral, cuda_*
    import nearfield.mitsuba                      # registers type "nearfield"
    scene = mi.load_dict({..., "lamp": nearfield.mitsuba.lamp("lamp.nfl", to_world=...)})

``lamp()`` gives the light with its emitting surface (below); ``{"type": "nearfield",
"filename": ...}`` alone gives it without one.

Parameters:

    ==========  ==========================================================================
    filename    the .nfl file (single channel; planar)
    to_world    rigid luminaire-to-world transform (default: identity; origin at the
                source, optical axis +z, metres)
    sampler     ``exact`` or ``cached``: LightSource's sample_li samplers
                (docs/LIGHT_SOURCE.md). Default: ``exact`` in scalar variants (its zero
                per-point variance on a non-negative file beats the cached sampler's
                variance × time there, C++ emitter included), ``cached`` in the vectorized
                ones (a whole wavefront per call: the sampler's µs are the cost).
    ==========  ==========================================================================

Everything is the SDK's ``LightSource`` (light_source.h): ``sample_direction`` is its
next-event estimation (the density of the light arriving at the shading point),
``pdf_direction`` its pdf_li, ``eval_direction`` and ``eval`` its li, ``sample_ray`` its
sample_le (weight = radiance·cos θ / (pdf_pos·pdf_dir)), ``bbox`` its emitting rectangle.

**The emitting surface.** Every ray the file holds leaves the rectangle S of its basis
(``LightSource.surface()``). ``lamp()`` makes that rectangle a Mitsuba ``rectangle`` shape
with the emitter attached: the camera sees the lamp, BSDF-sampled rays that hit it get
``eval`` = li, and the integrators weight both strategies by MIS with ``pdf_direction``. An
emitter not attached to a shape has no surface: rays cannot hit it, so it is flagged like
Mitsuba's point and spot lights (``DeltaPosition``) and its samples carry ``delta = True``,
which gives next-event estimation the whole MIS weight (unbiased, because BSDF sampling can
never reach the light).

**Vectorized variants** (``llvm_*``, ``cuda_*``): each call receives a whole wavefront and
makes one batched SDK call on all cores (no Python per lane). The SDK runs on the CPU, so
the wavefront must be evaluated when the emitter is called: importing this module in (or
``register()``-ing it for) a vectorized variant turns Dr.Jit's symbolic calls, loops and
conditionals off (``dr.JitFlag.SymbolicCalls``, ``SymbolicLoops``,
``SymbolicConditionals``: Mitsuba's wavefront mode), and a call recorded symbolically
anyway is refused with that advice.

**scalar_rgb** gets the C++ emitter (plugins/mitsuba/nearfield_emitter.cpp: the same
light and parameters, no Python call a sample) where this build has it: compiled against
this Mitsuba's headers where the build's Python had Mitsuba and nanobind. ``native_status()``
says whether it is in use and why not; ``register(native=False)`` takes this module's emitter.

Single-channel files are rendered grey (the channel in every colour component, a constant
spectrum in spectral variants); three-channel files and polarized variants are refused. A
signed file (the exact dual) is accepted with a warning: its negative radiance makes every
estimate noisy (~10⁴ × a non-negative file's variance); convert with ``--nonnegative``.
"""
import math
import numbers
import os
import warnings

import numpy as np

import drjit as dr
import mitsuba as mi

from . import LightField, LightSource, LiSamplerSettings, LuminaireTransform

#: Dr.Jit's symbolic modes, which a Python emitter calling numpy cannot run in.
_SYMBOLIC = (dr.JitFlag.SymbolicCalls, dr.JitFlag.SymbolicLoops, dr.JitFlag.SymbolicConditionals)


def _matrix(t):
    """A Mitsuba ScalarTransform4f as a row-major numpy 4×4."""
    return np.array(t.matrix, dtype=float).reshape(4, 4)


class _Lanes:
    """Conversions between a variant's values (Python floats in scalar variants, Dr.Jit arrays
    of n lanes in vectorized ones) and numpy rows of float64."""

    def __init__(self, m):
        self.m = m
        self.jit = dr.is_jit_v(m.Float)
        self.dtype = np.float64 if self.jit and dr.type_v(m.Float) == dr.VarType.Float64 else np.float32

    def width(self, *values):
        return max(dr.width(v) for v in values) if self.jit else 1

    def column(self, c, n):
        return np.broadcast_to(np.asarray(dr.detach(c) if self.jit else c, dtype=np.float64), (n,))

    def rows(self, v, n, k=3):
        """A k-vector of the variant as (n, k)."""
        return np.stack([self.column(v[i], n) for i in range(k)], axis=1)

    def mask(self, active, n):
        if not self.jit or isinstance(active, bool):
            return np.full(n, bool(active))
        return np.broadcast_to(np.asarray(active, dtype=bool), (n,))

    def float(self, a):
        return self.m.Float(np.ascontiguousarray(a, dtype=self.dtype)) if self.jit else float(a[0])

    def vector(self, cls, a):
        if not self.jit:
            return cls(float(a[0, 0]), float(a[0, 1]), float(a[0, 2]))
        return cls(*(self.float(a[:, i]) for i in range(3)))


def _emitter_class(m, spectral):
    """The emitter class of variant module `m` (mitsuba.scalar_rgb, mitsuba.llvm_ad_rgb …)."""

    class NearfieldEmitter(m.Emitter):
        def __init__(self, props):
            super().__init__(props)
            self.lanes = lanes = _Lanes(m)
            if "filename" not in props:
                raise ValueError("nearfield emitter: the parameter 'filename' (a .nfl file) is required")
            self.filename = str(props["filename"])
            self.lf = LightField(self.filename)
            if len(self.lf.channels) != 1:
                raise ValueError(f"nearfield emitter: {self.filename}: {len(self.lf.channels)} channels; this plugin "
                                 "renders single-channel files only")
            if self.lf.min_coefficient() < 0:
                warnings.warn(f"nearfield emitter: {self.filename} is a signed light field (the exact dual): its "
                              "negative radiance makes every estimate noisy (~1e4 x a non-negative file's variance); "
                              "convert it with --nonnegative for rendering", stacklevel=2)
            matrix = _matrix(props["to_world"]) if "to_world" in props else np.eye(4)
            sampler = str(props["sampler"]) if "sampler" in props else ("cached" if lanes.jit else "exact")
            self.ls = LightSource(self.lf, 0, matrix, li=LiSamplerSettings(method=sampler))
            self.surface = bool(props["surface"]) if "surface" in props else False
            self.m_flags = mi.EmitterFlags.Surface if self.surface else mi.EmitterFlags.DeltaPosition
            s = self.ls.surface()
            self.normal = np.asarray(s.normal, dtype=float)
            self.corner, self.edge_u, self.edge_v = (np.asarray(v, dtype=float) for v in (s.corner, s.edge_u, s.edge_v))
            b = self.ls.bounds()
            self._bbox = m.BoundingBox3f(m.Point3f(b[0], b[1], b[2]), m.Point3f(b[3], b[4], b[5]))
            # Spectral variants: wavelengths drawn as Mitsuba's own uniform spectra draw them.
            self._unit = mi.load_dict({"type": "uniform", "value": 1.0}) if spectral else None

        # -- helpers ---------------------------------------------------------------------
        def _check(self):
            if self.lanes.jit and dr.flag(dr.JitFlag.SymbolicScope):
                raise RuntimeError("nearfield emitter: called while Dr.Jit records symbolically; the SDK needs "
                                   "evaluated wavefronts: dr.set_flag(dr.JitFlag.SymbolicCalls, False) (and "
                                   "SymbolicLoops, SymbolicConditionals), as nearfield.mitsuba.register() does")

        def _spectrum(self, v, active):
            """Grey radiance (n,) as the variant's Spectrum, zero where not active."""
            L = self.lanes
            return L.m.Spectrum(L.float(np.where(active, v, 0.0)))

        def _li_leaving(self, p, d, n):
            """li of the light leaving points p (n, 3) of S in directions d (n, 3)."""
            return self.ls.li(p + 0.01 * d, -d)

        # -- next-event estimation -------------------------------------------------------
        def sample_direction(self, it, sample, active=True):
            self._check()
            L = self.lanes
            n = L.width(it.p, sample)
            on = L.mask(active, n)
            q = self.ls.sample_li(L.rows(it.p, n), L.rows(sample, n, 2))
            ok = on & (q.pdf > 0)
            pdf = np.where(ok, q.pdf, 0.0)
            weight = np.where(ok, q.radiance / np.where(ok, q.pdf, 1.0), 0.0)
            ds = dr.zeros(m.DirectionSample3f, n) if L.jit else m.DirectionSample3f()
            ds.p = L.vector(m.Point3f, q.point)
            ds.n = L.vector(m.Normal3f, np.broadcast_to(self.normal, (n, 3)))
            ds.d = L.vector(m.Vector3f, q.wi)
            ds.dist = L.float(q.distance)
            ds.pdf = L.float(pdf)
            ds.delta = m.Bool(not self.surface) if L.jit else not self.surface
            ds.time = it.time
            ds.emitter = m.EmitterPtr(self) if L.jit else self
            return ds, self._spectrum(weight, ok)

        def pdf_direction(self, it, ds, active=True):
            self._check()
            L = self.lanes
            n = L.width(it.p, ds.d)
            on = L.mask(active, n)
            return L.float(np.where(on, self.ls.pdf_li(L.rows(it.p, n), L.rows(ds.d, n)), 0.0))

        def eval_direction(self, it, ds, active=True):
            self._check()
            L = self.lanes
            n = L.width(it.p, ds.d)
            return self._spectrum(self.ls.li(L.rows(it.p, n), L.rows(ds.d, n)), L.mask(active, n))

        # -- the emitting surface --------------------------------------------------------
        def eval(self, si, active=True):
            """The radiance a ray sees where it hits the surface: the light leaving si.p
            towards the ray's origin (si.wi, local)."""
            self._check()
            if not self.surface:
                return dr.zeros(m.Spectrum) if self.lanes.jit else m.Spectrum(0.0)
            L = self.lanes
            d = si.to_world(si.wi)
            n = L.width(si.p, d)
            return self._spectrum(self._li_leaving(L.rows(si.p, n), L.rows(d, n), n), L.mask(active, n))

        def sample_position(self, time, sample, active=True):
            """A point of S, uniform by area (the particle tracer's visible-emitter step)."""
            self._check()
            L = self.lanes
            n = L.width(sample)
            u = L.rows(sample, n, 2)
            p = self.corner + u[:, :1] * self.edge_u + u[:, 1:2] * self.edge_v
            area = float(np.linalg.norm(np.cross(self.edge_u, self.edge_v)))
            on = L.mask(active, n) & self.surface
            ps = dr.zeros(m.PositionSample3f, n) if L.jit else m.PositionSample3f()
            ps.p = L.vector(m.Point3f, p)
            ps.n = L.vector(m.Normal3f, np.broadcast_to(self.normal, (n, 3)))
            ps.uv = m.Point2f(L.float(u[:, 0]), L.float(u[:, 1]))
            ps.pdf = L.float(np.where(on, 1.0 / area, 0.0))
            ps.delta = m.Bool(False) if L.jit else False
            ps.time = time
            return ps, L.float(np.where(on, area, 0.0))

        def pdf_position(self, ps, active=True):
            L = self.lanes
            area = float(np.linalg.norm(np.cross(self.edge_u, self.edge_v)))
            n = L.width(ps.p)
            return L.float(np.where(L.mask(active, n) & self.surface, 1.0 / area, 0.0))

        def sample_wavelengths(self, si, sample, active=True):
            """Wavelengths (spectral variants: as a uniform spectrum samples them) and their
            weight: the radiance leaving si.p towards si.wi (world, as the particle tracer
            sets it)."""
            self._check()
            L = self.lanes
            n = L.width(si.p, si.wi, sample)
            on = L.mask(active, n) & self.surface
            radiance = self._li_leaving(L.rows(si.p, n), L.rows(si.wi, n), n) if self.surface else np.zeros(n)
            if self._unit is not None:
                wavelengths, unit = self._unit.sample_spectrum(si, mi.sample_shifted(sample), active)
                return wavelengths, unit * self._spectrum(radiance, on)
            return (dr.zeros(m.Color0f, n) if L.jit else m.Color0f()), self._spectrum(radiance, on)

        # -- light tracing ---------------------------------------------------------------
        def sample_ray(self, time, sample1, sample2, sample3, active=True):
            self._check()
            L = self.lanes
            n = L.width(sample1, sample2, sample3)
            u = np.concatenate([L.column(sample1, n)[:, None], L.rows(sample2, n, 2), L.rows(sample3, n, 2)], axis=1)
            e = self.ls.sample_le(u)
            on = L.mask(active, n) & (e.weight != 0)
            # The origin lies on S; the rays start a hair beyond it so that they do not hit
            # the emitting surface itself (the lamp's shape in lamp()).
            origin = e.origin + 1e-6 * e.direction
            ray = m.Ray3f(L.vector(m.Point3f, origin), L.vector(m.Vector3f, e.direction), time)
            weight = self._spectrum(e.weight, on)
            if self._unit is not None:
                si = dr.zeros(m.SurfaceInteraction3f, n) if L.jit else m.SurfaceInteraction3f()
                wavelengths, unit = self._unit.sample_spectrum(si, mi.sample_shifted(sample1), active)
                ray.wavelengths = wavelengths
                weight = unit * weight
            return ray, weight

        def bbox(self):
            return self._bbox

        def traverse(self, callback):
            pass

        def to_string(self):
            return f"NearfieldEmitter[filename={self.filename!r}, power={self.ls.power():.6g}]"

    return NearfieldEmitter


def _number(call, name, value, lo, hi, whole=False):
    """`value` checked as a helper's plain argument: a number (a whole one if `whole`) in
    [lo, hi], else TypeError or ValueError naming the call and the argument."""
    kind = "a whole number" if whole else "a finite number"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral if whole else numbers.Real):
        raise TypeError(f"{call}: {name} must be {kind} in [{lo}, {hi}], not {type(value).__name__} {value!r}")
    if not (lo <= value <= hi):  # NaN fails too
        raise ValueError(f"{call}: {name} must be {kind} in [{lo}, {hi}], found {value!r}")
    return value


#: The variants the C++ emitter provides (plugins/mitsuba/nearfield_emitter.cpp).
NATIVE_VARIANTS = ("scalar_rgb",)

_native = {}  # "lib": the loaded C++ emitter or None, "why": why it is None


def _native_library():
    """The C++ emitter of the scalar variants (libnearfield_mitsuba_scalar.so beside the
    extension module), loaded once; None when this build has none or it was compiled against
    another Mitsuba than the one imported (``native_status()`` says which)."""
    if "lib" in _native:
        return _native["lib"]
    import ctypes
    from . import _nearfield
    path = os.path.join(os.path.dirname(_nearfield.__file__), "libnearfield_mitsuba_scalar.so")
    lib, why = None, ""
    if not os.path.exists(path):
        why = (f"not built ({os.path.basename(path)} is not beside {os.path.basename(_nearfield.__file__)}: the "
               "build's Python had no Mitsuba, Dr.Jit and nanobind)")
    else:
        try:
            lib = ctypes.CDLL(path)
            lib.nearfield_mitsuba_version.restype = ctypes.c_char_p
            lib.nearfield_mitsuba_error.restype = ctypes.c_char_p
            lib.nearfield_mitsuba_register.argtypes = [ctypes.c_char_p]
            lib.nearfield_mitsuba_probe.argtypes = [ctypes.c_char_p]
            built = lib.nearfield_mitsuba_version().decode()
            if built != mi.__version__:
                lib, why = None, f"compiled against Mitsuba {built}, this is {mi.__version__}"
        except (OSError, AttributeError) as e:
            lib, why = None, f"{path} does not load: {e}"
    _native.update(lib=lib, why=why)
    return lib


def _variant(call, variant):
    """`variant` checked as a call's argument: a Mitsuba variant's name of this Mitsuba, or
    None for the current one (ImportError when none is set)."""
    if variant is not None and not isinstance(variant, str):
        raise TypeError(f"{call}: variant must be a Mitsuba variant's name (str) or None, "
                        f"not {type(variant).__name__} {variant!r}")
    if variant is not None and variant not in mi.variants():
        raise ValueError(f"{call}: variant {variant!r} is not one of this Mitsuba's ({', '.join(mi.variants())})")
    variant = variant or mi.variant()
    if not variant:
        raise ImportError("nearfield.mitsuba: set a Mitsuba variant first, e.g. mi.set_variant('llvm_ad_rgb')")
    return variant


def _native_usable(variant):
    """Why the C++ emitter cannot serve `variant` ("" when it can): the library loads, is of
    this Mitsuba, and its records read back as Mitsuba writes them (the library's layout
    probe, run once a variant)."""
    if variant not in NATIVE_VARIANTS:
        return f"{variant} is not one of the C++ emitter's variants ({', '.join(NATIVE_VARIANTS)})"
    lib = _native_library()
    if lib is None:
        return _native["why"]
    probes = _native.setdefault("probe", {})
    if variant not in probes:
        rc = lib.nearfield_mitsuba_probe(variant.encode())
        probes[variant] = ("" if rc == 0 else
                           "its layout of Mitsuba's records differs from this Mitsuba's (compile flags)" if rc == 1
                           else f"its layout probe failed: {lib.nearfield_mitsuba_error().decode()}")
    return probes[variant]


def native_status(variant=None):
    """Whether ``nearfield`` in `variant` (default: the current one) can be the C++ emitter —
    built, of this Mitsuba, its layout probe passed — and why not: (True, "") or
    (False, reason). ``register()`` uses it there unless told otherwise."""
    variant = _variant("nearfield.mitsuba.native_status", variant)
    why = _native_usable(variant)
    return not why, why


def _register_native(variant):
    """Registers the C++ emitter in `variant`; the reason when it cannot."""
    why = _native_usable(variant)
    if why:
        return why
    lib = _native_library()
    name = variant.encode()
    if lib.nearfield_mitsuba_register(name) != 0:
        return f"registration failed: {lib.nearfield_mitsuba_error().decode()}"
    return ""


def register(variant=None, native=None):
    """Registers the plugin ``nearfield`` in `variant` (default: the current one). In a
    vectorized variant it turns Dr.Jit's symbolic modes off (the module's comment).

    In ``scalar_rgb`` the plugin is the C++ emitter where this build has
    it (``native=None``, the default; ``True`` requires it, ``False`` takes the Python one):
    the same light without a Python call per sample. Returns the Python emitter's class, or
    None where the C++ emitter was registered."""
    variant = _variant("nearfield.mitsuba.register", variant)
    if "polarized" in variant:
        raise ImportError(f"nearfield.mitsuba: the variant {variant!r} is polarized; the light field holds "
                          "unpolarized radiance (use a non-polarized variant)")
    if native is not None and not isinstance(native, bool):
        raise TypeError(f"nearfield.mitsuba.register: native must be None, True or False, not "
                        f"{type(native).__name__} {native!r}")
    if native is not False and variant in NATIVE_VARIANTS:
        why = _register_native(variant)
        if not why:
            return None
        if native:
            raise ImportError(f"nearfield.mitsuba: no C++ emitter in {variant}: {why}")
        if not why.startswith("not built") and not _native.get("warned"):
            # Built, but unusable with this Mitsuba: say so once (a build without it is silent).
            _native["warned"] = True
            warnings.warn(f"nearfield.mitsuba: the C++ emitter is not used in {variant} ({why}); the Python "
                          "emitter serves it, ~100 µs a sample slower: rebuild nearfield against this Mitsuba",
                          stacklevel=2)
    elif native:
        raise ImportError(f"nearfield.mitsuba: no C++ emitter in {variant}: {native_status(variant)[1]}")
    m = getattr(mi, variant)
    if not variant.startswith("scalar"):
        for flag in _SYMBOLIC:
            dr.set_flag(flag, False)
    cls = _emitter_class(m, "spectral" in variant)
    m.register_emitter("nearfield", lambda props: cls(props))
    return cls


register()


def lamp(filename, to_world=None, sampler=None):
    """The scene-dict entry of the light with its emitting surface: a Mitsuba ``rectangle``
    on the file's S plane over the support of its light (``support_on_s(0)``: every ray
    the file holds starts inside it), placed by `to_world` (a ScalarTransform4f), carrying
    the ``nearfield`` emitter. The camera and BSDF-sampled rays see the lamp; MIS weighs them
    against next-event estimation. S is the file's first plane, in front of the source (the
    rig's S, 0.3 m ahead for the built-in presets): what lies between the source and S is the
    luminaire as measured, so keep cameras and objects beyond it; seen from behind, the
    rectangle is dark, like a lamp's housing."""
    T = mi.ScalarTransform4f
    if not isinstance(filename, (str, os.PathLike)):
        raise TypeError(f"nearfield.mitsuba.lamp: filename must be the .nfl file's path, not "
                        f"{type(filename).__name__} {filename!r}")
    if to_world is not None and not isinstance(to_world, T):
        raise TypeError(f"nearfield.mitsuba.lamp: to_world must be a mitsuba.ScalarTransform4f or None, not "
                        f"{type(to_world).__name__} {to_world!r}")
    if sampler is not None:
        if not isinstance(sampler, str):
            raise TypeError(f"nearfield.mitsuba.lamp: sampler must be 'exact', 'cached' or None, not "
                            f"{type(sampler).__name__} {sampler!r}")
        LiSamplerSettings(method=sampler)  # the library's refusal of another name
    to_world = to_world if to_world is not None else T()
    # The library's rule for a luminaire's placement (finite, rigid), as the emitter applies it.
    LuminaireTransform.from_matrix(_matrix(to_world).ravel().tolist())
    lf = LightField(str(filename))
    u0, v0, u1, v1 = lf.support_on_s(0.0)
    zs = lf.s_distance
    m = _matrix(to_world)
    centre = m @ np.array([0.5 * (u0 + u1), 0.5 * (v0 + v1), zs, 1.0])
    # Mitsuba's rectangle spans [-1, 1]² in its local xy plane, its normal +z.
    frame = np.eye(4)
    frame[:3, :3] = m[:3, :3] @ np.diag([0.5 * (u1 - u0), 0.5 * (v1 - v0), 1.0])
    frame[:3, 3] = centre[:3]
    emitter = {"type": "nearfield", "filename": str(filename), "to_world": to_world, "surface": True}
    if sampler is not None:
        emitter["sampler"] = sampler
    return {"type": "rectangle", "to_world": T(frame.tolist()), "emitter": emitter}


def wall_patch_scene(lamp, centre=(0.0, 0.0), half=0.005, pixels=48, spp=1, seed=0, distance=1.2,
                     integrator=None, camera="orthographic"):
    """A scene that measures an emitter's irradiance: a diffuse wall (reflectance 1, so its
    radiance is E/π) at z = `distance` facing the lamp, seen by an orthographic camera over
    the square of half-width `half` (m) around `centre`, with Mitsuba's `direct` integrator
    (one emitter sample per pixel sample, no BSDF samples: next-event estimation only) unless
    `integrator` (a dict) says otherwise. `lamp` is the emitter's scene dict, e.g.
    {"type": "nearfield", "filename": path}. `camera` "perspective" sees the same square from
    0.7 m (the particle tracer needs a camera it can connect to; the orthographic one is not)."""
    T = mi.ScalarTransform4f
    call = "nearfield.mitsuba.wall_patch_scene"
    if not isinstance(lamp, dict):
        raise TypeError(f"{call}: lamp must be an emitter's scene dict, not {type(lamp).__name__} {lamp!r}")
    if isinstance(centre, (str, bytes)) or not hasattr(centre, "__len__") or len(centre) != 2:
        raise TypeError(f"{call}: centre must be a pair (x, y) in m, not {centre!r}")
    cx, cy = (_number(call, "centre", c, -1e6, 1e6) for c in centre)
    _number(call, "half", half, 1e-9, 1e6)
    _number(call, "distance", distance, 1e-6, 1e6)
    _number(call, "pixels", pixels, 1, 8192, whole=True)
    _number(call, "spp", spp, 1, 2**20, whole=True)
    _number(call, "seed", seed, 0, 2**32 - 1, whole=True)
    if integrator is not None and not isinstance(integrator, dict):
        raise TypeError(f"{call}: integrator must be an integrator's scene dict or None, not "
                        f"{type(integrator).__name__} {integrator!r}")
    look = T().look_at(origin=[cx, cy, distance - 0.7], target=[cx, cy, distance], up=[0, 1, 0])
    film = {"type": "hdrfilm", "width": pixels, "height": pixels, "rfilter": {"type": "box"}}
    sampler = {"type": "independent", "sample_count": spp, "seed": seed}
    if camera == "orthographic":
        sensor = {"type": "orthographic", "to_world": look @ T().scale([half, half, 1])}
    elif camera == "perspective":
        sensor = {"type": "perspective", "to_world": look, "fov_axis": "x", "fov": 2 * math.degrees(math.atan(half / 0.7))}
    else:
        raise ValueError(f"wall_patch_scene: camera {camera!r}; expected 'orthographic' or 'perspective'")
    sensor.update(film=film, sampler=sampler)
    return mi.load_dict({
        "type": "scene",
        "integrator": integrator or {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": sensor,
        "wall": {"type": "rectangle", "to_world": T().translate([0, 0, distance]) @ T().rotate([1, 0, 0], 180) @ T().scale(0.5),
                 "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 1.0}}},
        "lamp": lamp,
    })
