"""The Python API under `mypy --strict`: the package ships typed stubs (`_nearfield.pyi`,
generated from the module by pybind11-stubgen) and `py.typed`, so an application using it
is checked like any typed library. Run as a script it evaluates a light field given on
the command line:

    python examples/typed_api.py disk.nfl
"""
from __future__ import annotations

import sys

import numpy as np
import numpy.typing as npt

import nearfield as nf


def wall_peak(lf: nf.LightField, distance_m: float, half_width_m: float) -> float:
    """The largest irradiance (W/m²) on a square patch of the wall at `distance_m`."""
    xs: npt.NDArray[np.float64] = np.linspace(-half_width_m, half_width_m, 41)
    wall = lf.wall_irradiance(distance_m, xs, xs)
    return float(wall.max())


def on_axis_radiance(lf: nf.LightField) -> float:
    """The radiance along the optical axis through the origin."""
    origins = np.zeros((1, 3))
    directions = np.array([[0.0, 0.0, 1.0]])
    return float(lf.radiance(origins, directions)[0])


def placed_axis(position: list[float], axis: list[float]) -> npt.NDArray[np.float64]:
    """Where a luminaire placed at `position` looking along `axis` points in the world."""
    place = nf.LuminaireTransform.look_at(position, axis)
    world = place.to_world_directions(np.array([[0.0, 0.0, 1.0]]))
    return np.asarray(world[0], dtype=np.float64)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__)
        return 2
    lf = nf.LightField(argv[1])
    print(f"{argv[1]}: flux {lf.flux():.6g}, peak at 1.2 m {wall_peak(lf, 1.2, 0.3):.6g} W/m², "
          f"on-axis radiance {on_axis_radiance(lf):.6g}, "
          f"axis placed {placed_axis([0.0, 1.2, 0.0], [0.0, -0.1, 1.0])}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
