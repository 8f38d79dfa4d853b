"""The Python API's hostile-value sweep (issue 33), generated from the bindings' own tables:
every public function of `nearfield` (the compiled module's signatures, read from the
pybind11 docstrings), every method and constructor of its classes, every field a settings
class takes, the functions of `nearfield.progress`, and the helpers of `nearfield.mitsuba`
that take plain values (their `def` lines, read without importing Mitsuba) is called on a
cheap valid baseline with one argument at a time replaced by each hostile value below. A
function added to the package is swept the day it is added; one added without a baseline
in BASE fails the sweep (test_hostile_sweep.py).

Each case runs in a worker process (a pool of them, each reused until it dies): a signal
(segfault, abort) or a case that runs past 60 s is reported with the case. What a case must
do (judge()):
  - refuse with ValueError, TypeError, OverflowError or nearfield.Error, and a message that
    names what was wrong (nearfield's errors carry the field or the file; Python's and
    pybind11's name the argument or the function); or
  - return a result holding no NaN or infinity (arrays, tuples and result classes walked),
    having accepted neither a NaN for a number, nor a value of the wrong type, nor a control
    character in a string that is not a path;
  - and print no "Exception ignored" (a swallowed exception) nor a C++ runtime text.

    python hostile_sweep.py --worker ENV_DIR RESULT_FD   (what the pool starts)
"""
import ast
import contextlib
import importlib.util
import inspect
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
import traceback

import numpy as np

import nearfield as nf
import nearfield.progress

TIMEOUT_S = 60  # a case running longer is a hang

# The hostile values: (name, value). "empty" and "wrong type" are made for each parameter's
# kind (values_for()); the numbers fill an array or a sequence parameter's baseline (every
# element), and replace a scalar.
HOSTILE = [("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("0", 0), ("-1", -1),
           ("2**64-1", 2**64 - 1), ("1e300", 1e300), ("1e-300", 1e-300), ("empty", None),
           ("control", "a\x01b"), ("wrong type", None)]

# Parameters that name a file or a folder: any string is a valid name (a control character
# too); what matters is that the call refuses or works. Every other string a call takes is
# written into a file or parsed as a name, and must not accept a control character.
PATHS = {"path", "out", "dir", "manifest", "filename"}

# C++ runtime and crash texts that are never the package's own message.
NEVER = ["bad_alloc", "terminate called", "Assertion", "Segmentation", "std::", "what():",
         "basic_string", "vector::", "Exception ignored"]


class Wrong:
    """A value of no type any parameter takes."""

    def __repr__(self):
        return "<Wrong>"


# -- the surface --------------------------------------------------------------------------

class Param:
    """One argument: its name, kind (float, int, bool, text, vec, list, array, object or any)
    and whether the signature has a default for it (and which, for a Python function)."""

    def __init__(self, name, kind, optional, default=None):
        self.name, self.kind, self.optional, self.default = name, kind, optional, default

    def __repr__(self):
        return "%s:%s%s" % (self.name, self.kind, "?" if self.optional else "")


def kind_of(annotation):
    """A pybind11 signature's annotation as a kind."""
    a = annotation.replace("| None", "").strip()
    if re.search(r"FixedSize\(\d+\)", a):
        return "vec"
    if a.startswith("collections.abc.Sequence"):
        return "list"
    if a == "str":
        return "text"
    if a == "bool":
        return "bool"
    if a.startswith("typing.SupportsFloat"):
        return "float"
    if a.startswith("typing.SupportsInt"):
        return "int"
    if a in ("object",) or a.startswith("numpy") or "ArrayLike" in a:
        return "array"
    if a.startswith("nearfield."):
        return "object"
    return "any"


def split_top(text, sep=","):
    """`text` split at `sep` outside brackets and quotes."""
    out, depth, cur, quote = [], 0, "", None
    for c in text:
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == sep and depth == 0:
            out.append(cur.strip())
            cur = ""
            continue
        cur += c
    if cur.strip():
        out.append(cur.strip())
    return out


def pybind_signatures(fn):
    """The signatures of a pybind11 function (one per overload) as lists of Params, `self`
    left out; None where the docstring holds no signature (a slot inherited from object)."""
    doc = fn.__doc__ or ""
    lines = doc.splitlines()
    if "Overloaded function." in doc:
        heads = [m.group(1) for m in (re.match(r"^\d+\. (\w+\(.*)$", l) for l in lines) if m]
    else:
        heads = lines[:1]
    sigs = []
    for head in heads:
        m = re.match(r"^(\w+)\((.*)\)( -> .*)?$", head)
        if not m:
            return None
        params = []
        for p in split_top(m.group(2)):
            if p in ("*", "/") or p.startswith("self") or p.startswith("**"):
                continue
            name, _, rest = p.partition(":")
            annotation, eq, _ = rest.partition(" = ")
            params.append(Param(name.strip(), kind_of(annotation.strip()), bool(eq)))
        sigs.append(params)
    return sigs


def field_kind(cls, field):
    """The kind of a settable field, from its setter's signature."""
    doc = (getattr(cls, field).fset.__doc__ or "").splitlines()
    m = re.match(r"^\((.*)\) -> None$", doc[0]) if doc else None
    return kind_of(split_top(m.group(1))[-1].partition(":")[2].strip()) if m else "any"


def python_params(fn):
    """The parameters of a Python function as Params (no annotations: kind 'any', made
    concrete by its baseline's value)."""
    empty = inspect.Parameter.empty
    return [Param(p.name, "any", p.default is not empty, None if p.default is empty else p.default)
            for p in inspect.signature(fn).parameters.values()
            if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and p.name != "self"]


def default_value(node):
    try:
        return ast.literal_eval(node)
    except ValueError:
        return None  # an expression: its kind comes from the baseline


def mitsuba_functions():
    """The public functions of nearfield.mitsuba, from its source (importing it needs a
    Mitsuba variant): {name: [Param]}."""
    spec = importlib.util.find_spec("nearfield.mitsuba")
    tree = ast.parse(open(spec.origin).read())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
            a = node.args
            n_required = len(a.args) - len(a.defaults)
            defaults = [None] * n_required + [default_value(d) for d in a.defaults]
            found[node.name] = [Param(x.arg, "any", i >= n_required, defaults[i])
                                for i, x in enumerate(a.args)]
    return found


def is_pybind(obj):
    return type(obj).__name__ in ("builtin_function_or_method", "instancemethod")


def surface():
    """Every target of the sweep: {id: [Param] or None}, None for a target with no
    arguments (called once, its result checked). Ids: 'simulate', 'make_wall[2]' (an
    overload), 'LightField.radiance[1]', 'LightField()' (a constructor), 'RigKnobs.fields'
    (the fields of a settings class), 'progress.bars', 'mitsuba.lamp'."""
    targets = {}

    def add(name, sigs):
        if sigs is None:
            return
        for i, params in enumerate(sigs):
            targets[name + ("[%d]" % (i + 1) if len(sigs) > 1 else "")] = params or None

    for name in nf.__all__:
        obj = getattr(nf, name)
        if inspect.isclass(obj):
            if issubclass(obj, BaseException):
                continue
            init = pybind_signatures(obj.__init__)
            fields = [f for f in getattr(obj, "_fields", ())
                      if getattr(obj, f, None) is not None and getattr(obj, f).fset]
            if init == [[]] and fields and "**kwargs" in (obj.__init__.__doc__ or ""):
                init = None  # T(**fields): swept as its fields
            if init is not None and init != [[]]:
                add(name + "()", init)
            if fields:
                targets[name + ".fields"] = [Param(f, field_kind(obj, f), True) for f in fields]
            for attr, v in obj.__dict__.items():
                if attr.startswith("_") or isinstance(v, property):
                    continue
                add(name + "." + attr, pybind_signatures(getattr(obj, attr)))
        elif is_pybind(obj):
            add(name, pybind_signatures(obj))
        elif callable(obj):
            targets[name] = python_params(obj) or None
    for name, obj in vars(nearfield.progress).items():
        if (not name.startswith("_") and getattr(obj, "__module__", "") == "nearfield.progress"
                and name not in targets):
            targets["progress." + name] = (python_params(obj.__init__) if inspect.isclass(obj)
                                           else python_params(obj)) or None
    if importlib.util.find_spec("mitsuba") is not None:
        for name, params in mitsuba_functions().items():
            targets["mitsuba." + name] = params or None
    return targets


# -- the environment of the baselines ----------------------------------------------------

class Env:
    """The files every worker's baselines read (made once by setup() in ENV_DIR) and the
    objects made from them. A case runs in an empty temporary folder: relative paths are
    where the writers write."""

    def __init__(self, root):
        self.root = root
        self.nfl = os.path.join(root, "sample.nfl")
        self.manifest = os.path.join(root, "acq", "manifest.json")
        self.ies = os.path.join(root, "sample.ies")
        self.ldt = os.path.join(root, "sample.ldt")
        self.tm25 = os.path.join(root, "sample.tm25ray")
        self.wall_dir = os.path.join(root, "wall")
        self._mitsuba = None

    def lf(self):
        return nf.LightField(self.nfl)

    def wall(self):
        return self.lf().wall(nf.make_wall(1.2, 20.0, 9))

    def wall_file(self):
        return os.path.join(self.wall_dir, sorted(os.listdir(self.wall_dir))[0])

    def rays(self):
        r = nf.read_tm25(self.tm25)
        return r.origins, r.directions, r.flux

    def mitsuba(self):
        """nearfield.mitsuba in Mitsuba's scalar_rgb variant, imported on first use."""
        if self._mitsuba is None:
            import mitsuba as mi
            mi.set_variant("scalar_rgb")
            import nearfield.mitsuba as nm
            self._mitsuba = (mi, nm)
        return self._mitsuba


def setup(root):
    """The baselines' files: a disk through the small rig (20 000 rays), its .nfl, its IES,
    EULUMDAT and TM-25 exports (1000 rays) and a 9 x 9 wall map."""
    os.makedirs(root, exist_ok=True)
    e = Env(root)
    sim = nf.simulate("disk", os.path.join(root, "acq"), rays=20_000, screen_pixels=(24, 20),
                      filter_spacing_m=0.2)
    nf.convert(sim.manifest, e.nfl)
    lf = e.lf()
    lf.export_ies(e.ies, nf.IesExportOptions(efficacy_lm_per_w=683))
    lf.export_eulumdat(e.ldt, nf.EulumdatExportOptions(efficacy_lm_per_w=683))
    lf.export_tm25(e.tm25, 1000, allow_signed=True)
    os.makedirs(e.wall_dir)
    nf.write_wall_map(e.wall_dir, e.wall(), "sample")
    return e


# -- the baselines ------------------------------------------------------------------------

class Call:
    """A baseline: fn(E) gives the callable (a bound method for a method), args(E) its
    valid keyword arguments. allow: {(param, value name) or param: why} for a case a rule
    would flag that is right as it is."""

    def __init__(self, fn, args=None, allow=None):
        self.fn, self.args, self.allow = fn, args or (lambda E: {}), allow or {}

    def run(self, E, kwargs):
        return self.fn(E)(**kwargs)


class Fields:
    """A settings class's baseline: make(E, **fields) builds one (its keyword constructor,
    or the default one and setattr), use(E, obj) passes it to the call that reads it."""

    def __init__(self, make, use, base=None, allow=None):
        self.make, self.use, self.allow = make, use, allow or {}
        self.args = base if callable(base) else lambda E: dict(base or {})

    def run(self, E, kwargs):
        return self.use(E, self.make(E, **kwargs))


def assign(obj, fields):
    """`obj` with its fields set one by one (a class without a keyword constructor)."""
    for k, v in fields.items():
        setattr(obj, k, v)
    return obj


def keyword(cls):
    return lambda E, **fields: cls(**fields)


def cheap():
    """Settings of the non-negative projection that make it fast (a hostile flag turns it
    on): no refinement, two iterations."""
    return nf.NonnegativeSettings(refine="none", iterations=2, max_iterations=5)


def ls(E, **kw):
    return nf.LightSource(E.lf(), **kw)


X3 = np.array([[0.0, 0.0, 1.2], [0.05, -0.02, 1.0]])  # points in front of the source
D3 = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 0.995]])
O3 = np.array([[0.0, 0.0, 0.0], [0.01, 0.01, 0.0]])  # origins on the source's plane
U2 = np.array([[0.25, 0.5], [0.75, 0.125]])
U5 = np.array([[0.25, 0.5, 0.5, 0.3, 0.7], [0.75, 0.125, 0.2, 0.6, 0.4]])
EYE4 = [1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
XS = [-0.1, 0.0, 0.1]

BASE = {
    # Module functions.
    "convert": Call(lambda E: nf.convert,
                    lambda E: dict(manifest=E.manifest, out="c.nfl",
                                   options=nf.ConvertOptions(nonnegative_settings=cheap()))),
    "simulate": Call(lambda E: nf.simulate,
                     lambda E: dict(luminaire="disk", out="acq", rays=20_000,
                                    screen_pixels=(24, 20), filter_spacing_m=0.2)),
    "import_tm25": Call(lambda E: nf.import_tm25, lambda E: dict(path=E.tm25, out="i.nfl")),
    "project_rays": Call(lambda E: nf.project_rays,
                         lambda E: dict(zip(("origins", "directions", "flux"), E.rays()),
                                        out="p.nfl")),
    "read_tm25": Call(lambda E: nf.read_tm25, lambda E: dict(path=E.tm25)),
    "read_header": Call(lambda E: nf.read_header, lambda E: dict(path=E.nfl)),
    "read_ies": Call(lambda E: nf.read_ies, lambda E: dict(path=E.ies)),
    "read_eulumdat": Call(lambda E: nf.read_eulumdat, lambda E: dict(path=E.ldt)),
    "disk_irradiance": Call(lambda E: nf.disk_irradiance,
                            lambda E: dict(radius=0.05, radiance=1.0, distance=1.2,
                                           rho=[0.0, 0.1])),
    "set_default_threads": Call(lambda E: nf.set_default_threads, lambda E: dict(threads=1)),
    "set_progress_handler": Call(lambda E: nf.set_progress_handler,
                                 lambda E: dict(handler=None)),
    "make_wall[1]": Call(lambda E: nf.make_wall,
                         lambda E: dict(distance_m=1.2, half_angle_deg=20.0, pixels=9)),
    "make_wall[2]": Call(lambda E: nf.make_wall,
                         lambda E: dict(distance_m=1.2,
                                        window=nf.WallWindow(x_min_deg=-10, x_max_deg=10,
                                                             y_min_deg=-5, y_max_deg=5,
                                                             pixel_deg=2))),
    "read_wall_map": Call(lambda E: nf.read_wall_map, lambda E: dict(path=E.wall_file())),
    "write_wall_map": Call(lambda E: nf.write_wall_map,
                           lambda E: dict(dir=".", wall=E.wall(), title="t")),
    "write_difference_map": Call(lambda E: nf.write_difference_map,
                                 lambda E: dict(dir=".", a=E.wall(), b=E.wall(), title="t")),
    "compare_walls": Call(lambda E: nf.compare_walls,
                          lambda E: dict(a=E.wall(), b=E.wall(), half_angle_deg=20.0,
                                         lit_threshold=0.1)),
    "find_cut_off": Call(lambda E: nf.find_cut_off,
                         lambda E: dict(wall=E.wall(), x_deg=0.0, floor=0.01)),
    "vertical_profile": Call(lambda E: nf.vertical_profile,
                             lambda E: dict(wall=E.wall(), x_deg=0.0)),
    "hot_spot_x_deg": Call(lambda E: nf.hot_spot_x_deg, lambda E: dict(wall=E.wall())),
    "bin_wall": Call(lambda E: nf.bin_wall, lambda E: dict(wall=E.wall(), n=3)),
    "intensity_grid": Call(lambda E: nf.intensity_grid,
                           lambda E: dict(light_field=E.lf(), c_step_deg=45.0,
                                          gamma_step_deg=15.0, gamma_max_deg=90.0, channel=0)),
    "intensity_table": Call(lambda E: nf.intensity_table,
                            lambda E: dict(light_field=E.lf(), c_deg=[0.0, 90.0],
                                           gamma_deg=[0.0, 10.0], channel=0)),
    "flux_in_cone": Call(lambda E: nf.flux_in_cone,
                         lambda E: dict(light_field=E.lf(), axis=(0.0, 0.0, 1.0),
                                        half_angle_deg=30.0, channel=0)),
    "near_far_discrepancy": Call(lambda E: nf.near_far_discrepancy,
                                 lambda E: dict(light_field=E.lf(), distance_m=1.2,
                                                half_angle_deg=20.0, pixels=9)),
    "far_field_distance": Call(lambda E: nf.far_field_distance,
                               lambda E: dict(light_field=E.lf(), tolerance=0.05, d_min=0.5,
                                              d_max=4.0, half_angle_deg=20.0)),
    # Constructors and methods.
    "LightField()": Call(lambda E: nf.LightField, lambda E: dict(path=E.nfl)),
    "LightField.coefficients": Call(lambda E: E.lf().coefficients, lambda E: dict(channel=0)),
    "LightField.flux": Call(lambda E: E.lf().flux, lambda E: dict(channel=0)),
    "LightField.radiance[1]": Call(lambda E: E.lf().radiance,
                                   lambda E: dict(origin=(0.0, 0.0, 0.0),
                                                  direction=(0.0, 0.0, 1.0), channel=0)),
    "LightField.radiance[2]": Call(lambda E: E.lf().radiance,
                                   lambda E: dict(origins=O3, directions=D3, channel=0)),
    "LightField.wall_irradiance": Call(lambda E: E.lf().wall_irradiance,
                                       lambda E: dict(distance=1.2, xs=XS, ys=XS, channel=0)),
    "LightField.far_field_wall": Call(lambda E: E.lf().far_field_wall,
                                      lambda E: dict(distance=1.2, xs=XS, ys=XS, channel=0)),
    "LightField.irradiance": Call(lambda E: E.lf().irradiance,
                                  lambda E: dict(points=X3, normals=-D3, channel=0)),
    "LightField.support_on_s": Call(lambda E: E.lf().support_on_s,
                                    lambda E: dict(share_left_out=1e-3)),
    "LightField.covers_direction": Call(lambda E: E.lf().covers_direction,
                                        lambda E: dict(directions=D3)),
    "LightField.intensity": Call(lambda E: E.lf().intensity,
                                 lambda E: dict(directions=D3, channel=0)),
    "LightField.sample_photons": Call(lambda E: E.lf().sample_photons,
                                      lambda E: dict(n=100, seed=1)),
    "LightField.export_ies": Call(lambda E: E.lf().export_ies,
                                  lambda E: dict(path="x.ies",
                                                 options=nf.IesExportOptions(efficacy_lm_per_w=683))),
    "LightField.export_eulumdat": Call(
        lambda E: E.lf().export_eulumdat,
        lambda E: dict(path="x.ldt", options=nf.EulumdatExportOptions(efficacy_lm_per_w=683))),
    "LightField.export_tm25": Call(lambda E: E.lf().export_tm25,
                                   lambda E: dict(path="x.tm25ray", rays=100, seed=1, name="n",
                                                  allow_signed=True)),
    "LightField.wall": Call(lambda E: E.lf().wall,
                            lambda E: dict(wall=nf.make_wall(1.2, 20.0, 9), channel=0,
                                           far_field=False)),
    "LightSource()": Call(lambda E: nf.LightSource,
                          lambda E: dict(light_field=E.lf(), channel=0, to_world=np.eye(4),
                                         li=nf.LiSamplerSettings())),
    "LightSource.sample_li": Call(lambda E: ls(E).sample_li,
                                  lambda E: dict(x=X3, u=U2, threads=1)),
    "LightSource.pdf_li": Call(lambda E: ls(E).pdf_li, lambda E: dict(x=X3, wi=-D3, threads=1)),
    "LightSource.li": Call(lambda E: ls(E).li, lambda E: dict(x=X3, wi=-D3, threads=1)),
    "LightSource.sample_le": Call(lambda E: ls(E).sample_le, lambda E: dict(u=U5, threads=1)),
    "LightSource.pdf_le": Call(lambda E: ls(E).pdf_le,
                               lambda E: dict(origins=O3, directions=D3)),
    "LightSource.covers": Call(lambda E: ls(E).covers, lambda E: dict(directions=D3)),
    "LuminaireTransform.from_matrix": Call(lambda E: nf.LuminaireTransform.from_matrix,
                                           lambda E: dict(matrix=EYE4)),
    "LuminaireTransform.look_at": Call(lambda E: nf.LuminaireTransform.look_at,
                                       lambda E: dict(position=(0.0, 1.0, 2.0),
                                                      axis=(0.0, 0.0, -1.0))),
    **{"LuminaireTransform." + name: Call(
        lambda E, name=name: getattr(INSTANCES["LuminaireTransform"](E), name),
        lambda E, arg=arg: {arg: X3})
       for name, arg in (("to_world_points", "points"), ("to_world_directions", "directions"),
                         ("to_luminaire_points", "points"),
                         ("to_luminaire_directions", "directions"))},
    "EmissionSampler()": Call(lambda E: nf.EmissionSampler,
                              lambda E: dict(light_field=E.lf(), channel=0)),
    "EmissionSampler.sample": Call(
        lambda E: nf.EmissionSampler(E.lf()).sample,
        lambda E: dict(u=np.full((2, nf.EmissionSampler(E.lf()).dimensions()), 0.5))),
    "render_walls": Call(lambda E: nf.render_walls,
                         lambda E: dict(light_field=E.lf(), out="w", quiet=True,
                                        settings=nf.WallRenderSettings(
                                            distances_m=[1.2], method="quadrature", pixels=9))),
    "EmissionSampler.pdf": Call(lambda E: nf.EmissionSampler(E.lf()).pdf,
                                lambda E: dict(uvst=np.array([[0.0, 0.0, 0.0, 0.0],
                                                              [0.01, 0.0, 0.05, 0.02]]))),
    # Settings classes: each field set alone on the baseline, then used.
    "ConvertOptions.fields": Fields(keyword(nf.ConvertOptions),
                                    lambda E, o: nf.convert(E.manifest, "c.nfl", o),
                                    base=lambda E: dict(nonnegative_settings=cheap())),
    "NonnegativeSettings.fields": Fields(
        keyword(nf.NonnegativeSettings),
        lambda E, s: nf.convert(E.manifest, "c.nfl",
                                nf.ConvertOptions(nonnegative=True, nonnegative_settings=s)),
        base=dict(refine="none", iterations=2, max_iterations=5)),
    "RigKnobs.fields": Fields(keyword(nf.RigKnobs),
                              lambda E, k: nf.simulate("disk", "acq", k),
                              base=dict(rays=20_000, screen_pixels=(24, 20),
                                        filter_spacing_m=0.2)),
    "RayProjectionSettings.fields": Fields(keyword(nf.RayProjectionSettings),
                                           lambda E, s: nf.import_tm25(E.tm25, "i.nfl", s),
                                           base=lambda E: dict(nonnegative_settings=cheap())),
    "IesExportOptions.fields": Fields(keyword(nf.IesExportOptions),
                                      lambda E, o: E.lf().export_ies("x.ies", o),
                                      base=dict(efficacy_lm_per_w=683)),
    "EulumdatExportOptions.fields": Fields(keyword(nf.EulumdatExportOptions),
                                           lambda E, o: E.lf().export_eulumdat("x.ldt", o),
                                           base=dict(efficacy_lm_per_w=683)),
    "LiSamplerSettings.fields": Fields(keyword(nf.LiSamplerSettings),
                                       lambda E, s: nf.LightSource(E.lf(), li=s).sample_li(X3, U2)),
    "WallRenderSettings.fields": Fields(
        keyword(nf.WallRenderSettings), lambda E, s: nf.render_walls(E.lf(), s, quiet=True),
        base=dict(distances_m=[1.2], method="quadrature", pixels=9)),
    "WallWindow.fields": Fields(keyword(nf.WallWindow), lambda E, w: nf.make_wall(1.2, w),
                                base=dict(x_min_deg=-10, x_max_deg=10, y_min_deg=-5,
                                          y_max_deg=5, pixel_deg=2)),
    "WallMap.fields": Fields(lambda E, **f: assign(E.wall(), f),
                             lambda E, w: nf.write_wall_map(".", w, "t"),
                             base=lambda E: dict(values=E.wall().values)),
    # nearfield.progress and nearfield.mitsuba.
    "progress.progress_handler": Call(lambda E: nearfield.progress.progress_handler),
    "progress.bars": Call(lambda E: (lambda **kw: nearfield.progress.bars(**kw).__enter__()
                                     .__exit__(None, None, None))),
    "mitsuba.register": Call(lambda E: E.mitsuba()[1].register,
                             lambda E: dict(variant="scalar_rgb")),
    "mitsuba.native_status": Call(lambda E: E.mitsuba()[1].native_status,
                                  lambda E: dict(variant="scalar_rgb")),
    "mitsuba.lamp": Call(lambda E: E.mitsuba()[1].lamp,
                         lambda E: dict(filename=E.nfl, to_world=E.mitsuba()[0].ScalarTransform4f(),
                                        sampler="cached")),
    "mitsuba.wall_patch_scene": Call(
        lambda E: E.mitsuba()[1].wall_patch_scene,
        lambda E: dict(lamp={"type": "nearfield", "filename": E.nfl}, centre=(0.0, 0.0),
                       half=0.005, pixels=4, spp=1, seed=0, distance=1.2,
                       integrator={"type": "direct"}, camera="perspective")),
}

# The instance a method without arguments is called on (its baseline is the call).
INSTANCES = {
    "LightField": lambda E: E.lf(),
    "LightSource": lambda E: ls(E),
    "EmissionSampler": lambda E: nf.EmissionSampler(E.lf()),
    "LuminaireTransform": lambda E: nf.LuminaireTransform.look_at((0.0, 1.0, 2.0), (0, 0, -1.0)),
    "WallMap": lambda E: E.wall(),
}


def baseline(tid, targets):
    """The baseline of a target: BASE's, or for one without arguments the call itself (on
    INSTANCES' object for a method); None where there is none."""
    if tid in BASE:
        return BASE[tid]
    if targets.get(tid) is not None:
        return None
    owner, _, name = tid.rpartition(".")
    if not owner:
        return Call(lambda E: getattr(nf, tid))
    if owner in INSTANCES:
        return Call(lambda E: getattr(INSTANCES[owner](E), name))
    if owner == "progress":
        return Call(lambda E: getattr(nearfield.progress, name))
    return None


# -- the cases ------------------------------------------------------------------------------

def concrete_kind(param, value):
    """A parameter's kind, from its baseline value where the signature gives none."""
    if param.kind != "any":
        return param.kind
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "text"
    if isinstance(value, np.ndarray):
        return "array"
    if isinstance(value, (tuple, list)) and value and all(isinstance(v, (int, float))
                                                           for v in value):
        return "vec"
    return "any" if value is None else "object"


def values_for(kind, base):
    """[(value name, value)] of the hostile values as a parameter of `kind` with baseline
    value `base` gets them."""
    out = []
    for name, v in HOSTILE:
        if kind in ("vec", "list", "array") and base is not None and name not in (
                "empty", "control", "wrong type"):
            if kind == "array" or isinstance(base, np.ndarray):
                b = np.asarray(base, dtype=float)
                v = np.full(b.shape, float(v))
            else:
                v = [v] * len(base)
        elif name == "empty":
            v = "" if kind not in ("vec", "list", "array") else (
                np.zeros((0,) + np.shape(base)[1:]) if isinstance(base, np.ndarray) else [])
        elif name == "wrong type":
            v = 1.5 if kind == "text" else "abc" if kind in ("float", "int", "bool") else Wrong()
        out.append((name, v))
    return out


def cases(targets):
    """Every case of the targets that have a baseline: (target id, param name or None for
    the baseline, value name)."""
    out = []
    for tid in sorted(t for t in targets if baseline(t, targets)):
        out.append((tid, None, None))
        for p in targets[tid] or []:
            for name, _ in HOSTILE:
                out.append((tid, p.name, name))
    return out


def wrong_type(kind, name, value):
    """Whether a hostile value is of a type the parameter must not take."""
    if name == "wrong type":
        return True
    if kind == "bool":  # True or False only: a number's truth value is not a choice made
        return not isinstance(value, (bool, np.bool_))
    if kind in ("float", "int"):
        return isinstance(value, str)
    if kind == "text":
        return not isinstance(value, str)
    if kind == "object":
        return value is not None
    return False


# -- judging one case (in the worker) -----------------------------------------------------

def non_finite(x, where="result", depth=0):
    """Where `x` holds a NaN or an infinity ('result.values[3, 1]'), or None."""
    if depth > 4 or x is None or isinstance(x, (str, bytes, bool)):
        return None
    if isinstance(x, float):
        return None if math.isfinite(x) else "%s = %r" % (where, x)
    if isinstance(x, np.ndarray):
        if x.dtype.kind in "fc" and not np.all(np.isfinite(x)):
            i = np.argwhere(~np.isfinite(x))[0]
            return "%s[%s] = %r" % (where, ", ".join(map(str, i)), x[tuple(i)])
        return None
    if isinstance(x, (tuple, list)):
        for i, v in enumerate(x):
            r = non_finite(v, "%s[%d]" % (where, i), depth + 1)
            if r:
                return r
        return None
    if isinstance(x, dict):
        for k, v in x.items():
            r = non_finite(v, "%s[%r]" % (where, k), depth + 1)
            if r:
                return r
        return None
    if type(x).__module__.startswith("nearfield"):
        names = getattr(type(x), "_fields", None) or [
            k for k, v in vars(type(x)).items() if isinstance(v, property)]
        for k in names:
            r = non_finite(getattr(x, k), where + "." + k, depth + 1)
            if r:
                return r
    return None


def clear_message(exc, tid, param):
    """Whether a refusal names what was wrong: nearfield's errors their field or file;
    Python's and pybind11's the argument, the field or the function."""
    msg = str(exc).split("Invoked with:")[0]  # pybind11's list of the values given
    field, file = getattr(exc, "field", ""), getattr(exc, "file", "")
    if field or file:
        return bool((field and field in msg) or (file and file in msg))
    names = {param, tid.split("[")[0].split(".")[-1].rstrip("()")}
    if tid.endswith("()"):
        names.add("__init__")
    return any(n and re.search(r"(?<!\w)%s(?!\w)" % re.escape(n), msg) for n in names)


def show(v):
    r = repr(v)
    return r if len(r) < 60 else r[:57] + "..."


def judge(E, targets, case):
    """Run one case in the current folder: None when it is handled well, else what went
    wrong."""
    tid, pname, vname = case
    base = baseline(tid, targets)
    kwargs = base.args(E)
    if pname is None:
        label = "%s (baseline)" % tid
        value, kind = None, None
    else:
        param = next(p for p in targets[tid] if p.name == pname)
        given = kwargs.get(pname, param.default)
        kind = concrete_kind(param, given)
        value = dict(values_for(kind, given))[vname]
        kwargs[pname] = value
        label = "%s(%s=%s) [%s]" % (tid, pname, show(value), vname)
    allowed = base.allow.get((pname, vname)) or base.allow.get(pname)
    try:
        result = base.run(E, kwargs)
    except (ValueError, TypeError, OverflowError, nf.Error) as e:
        if pname is None:
            return "%s raised %s: %s" % (label, type(e).__name__, e)
        if not clear_message(e, tid, pname):
            return "%s: the message names neither the argument, the field nor the call: " \
                   "%s: %s" % (label, type(e).__name__, str(e)[:300])
        return None
    except BaseException as e:  # noqa: B036 (KeyboardInterrupt from a hostile handler too)
        return "%s raised %s (not a refusal the package makes): %s" % (
            label, type(e).__name__, "".join(traceback.format_exception_only(type(e), e))[:300])
    where = non_finite(result)
    if where:
        return "%s returned a non-finite value: %s" % (label, where)
    if pname is None or allowed:
        return None
    if wrong_type(kind, vname, value):
        return "%s accepted a value of the wrong type" % label
    if vname == "nan" and kind in ("float", "int"):
        return "%s accepted NaN" % label
    if vname == "control" and kind == "text" and pname not in PATHS:
        return "%s accepted a control character in a string that is not a path" % label
    return None


# -- the worker ----------------------------------------------------------------------------

@contextlib.contextmanager
def captured_output():
    """fd 1 and 2 into a file for the duration (what C++ prints too); yields a list that
    holds the text afterwards."""
    text = []
    with tempfile.TemporaryFile() as f:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        os.dup2(f.fileno(), 1)
        os.dup2(f.fileno(), 2)
        try:
            yield text
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            f.seek(0)
            text.append(f.read().decode("utf-8", "replace"))


def worker(root, result_fd):
    """Cases by index on stdin, one JSON line each on result_fd: {"failure": text or None,
    "seconds": s}."""
    E = Env(root)
    targets = surface()
    all_cases = cases(targets)
    nf.set_default_threads(1)  # two workers share two cores
    out = os.fdopen(result_fd, "w", buffering=1)
    unraisable = []
    sys.unraisablehook = lambda u: unraisable.append(repr(u.exc_value))
    for line in sys.stdin:
        k = int(line)
        t = time.monotonic()
        run_dir = tempfile.mkdtemp(dir=root, prefix="run")
        cwd = os.getcwd()
        del unraisable[:]
        try:
            os.chdir(run_dir)
            with captured_output() as printed:
                try:
                    failure = judge(E, targets, all_cases[k])
                finally:
                    nf.set_progress_handler(None)
                    nf.set_default_threads(1)
            text = printed[0] + "".join(unraisable)
            for never in NEVER:
                if never in text:
                    failure = (failure or "") + " printed %r: %s" % (never, text.strip()[-300:])
                    break
        except BaseException as e:  # noqa: B036
            failure = "the sweep itself failed on %r: %s" % (all_cases[k], e)
        finally:
            os.chdir(cwd)
            shutil.rmtree(run_dir, ignore_errors=True)
        out.write(json.dumps({"failure": failure, "seconds": time.monotonic() - t}) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--worker":
        worker(sys.argv[2], int(sys.argv[3]))
    else:
        sys.exit(__doc__)
