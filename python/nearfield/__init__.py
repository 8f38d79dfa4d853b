"""nearfield: measured near-field light sources.

A light field L(u, v, s, t) stored as B-spline coefficients divided by the geometric term
(``.nfl`` files). This package binds the C++ library: the same code as the ``nearfield``
command-line tool, with numpy arrays in and out.

    >>> import nearfield as nf
    >>> nf.simulate("disk", "acq")                      # the virtual acquisition
    >>> nf.convert("acq/manifest.json", "disk.nfl")     # to a .nfl file
    >>> lf = nf.LightField("disk.nfl")
    >>> lf.coefficients().shape                         # a view of the runtime's buffer
    >>> lf.wall_irradiance(1.2, xs, ys)                 # W/m² on a wall at 1.2 m
"""
import pkgutil as _pkgutil

# The compiled module is built into build/python/nearfield/; let this package find it there.
__path__ = _pkgutil.extend_path(__path__, __name__)

from ._nearfield import (  # noqa: E402
    BasisInfo,
    convert,
    ConvertOptions,
    ConvertReport,
    default_threads,
    disk_irradiance,
    EmittingSurface,
    Error,
    OutputError,
    EulumdatExportOptions,
    EulumdatFile,
    IesExportOptions,
    IesFile,
    import_tm25,
    LeSamples,
    LightField,
    LightSource,
    LiSamples,
    LuminaireTransform,
    NflHeader,
    NonnegativeReport,
    NonnegativeSettings,
    ProgressReport,
    project_rays,
    Provenance,
    RayProjectionReport,
    RayProjectionSettings,
    read_eulumdat,
    read_header,
    read_ies,
    RigKnobs,
    set_default_threads,
    simulate,
    SimulationReport,
    WallMap,
    WallWindow,
    WallError,
    CutOff,
    WallProfile,
    IntensityTable,
    NearFarDiscrepancy,
    make_wall,
    read_wall_map,
    write_wall_map,
    write_difference_map,
    compare_walls,
    find_cut_off,
    vertical_profile,
    hot_spot_x_deg,
    bin_wall,
    intensity_table,
    flux_in_cone,
    near_far_discrepancy,
    far_field_distance,
    Tm25Rays,
    read_tm25,
    EmissionSampler,
    __version__,
)

__all__ = [
    "BasisInfo",
    "convert",
    "ConvertOptions",
    "ConvertReport",
    "default_threads",
    "disk_irradiance",
    "EmittingSurface",
    "Error",
    "OutputError",
    "EulumdatExportOptions",
    "EulumdatFile",
    "IesExportOptions",
    "IesFile",
    "import_tm25",
    "LeSamples",
    "LightField",
    "LightSource",
    "LiSamples",
    "LuminaireTransform",
    "NflHeader",
    "NonnegativeReport",
    "NonnegativeSettings",
    "ProgressReport",
    "project_rays",
    "Provenance",
    "RayProjectionReport",
    "RayProjectionSettings",
    "read_eulumdat",
    "read_header",
    "read_ies",
    "RigKnobs",
    "set_default_threads",
    "simulate",
    "SimulationReport",
    "WallMap",
    "WallWindow",
    "WallError",
    "CutOff",
    "WallProfile",
    "IntensityTable",
    "NearFarDiscrepancy",
    "make_wall",
    "read_wall_map",
    "write_wall_map",
    "write_difference_map",
    "compare_walls",
    "find_cut_off",
    "vertical_profile",
    "hot_spot_x_deg",
    "bin_wall",
    "intensity_table",
    "flux_in_cone",
    "near_far_discrepancy",
    "far_field_distance",
    "Tm25Rays",
    "read_tm25",
    "EmissionSampler",
    "__version__",
]

# The progress handler through nearfield.progress, which remembers it (and shows tqdm bars).
from .progress import set_progress_handler  # noqa: E402

__all__ += ["set_progress_handler"]
