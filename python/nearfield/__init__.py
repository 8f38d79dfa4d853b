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
    Error,
    LightField,
    LightSource,
    LuminaireTransform,
    ProgressReport,
    __version__,
    convert,
    disk_irradiance,
    import_tm25,
    project_rays,
    read_header,
    default_threads,
    set_default_threads,
    set_progress_handler,
    simulate,
)

__all__ = ["Error", "LightField", "LightSource", "LuminaireTransform", "ProgressReport", "convert", "disk_irradiance", "import_tm25", "project_rays", "read_header", "set_progress_handler", "set_default_threads", "default_threads", "simulate",
           "__version__"]
