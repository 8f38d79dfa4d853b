"""Fixtures shared by several test files."""
import pytest

import nearfield as nf


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "sweep: the hostile-value sweep of the Python API (test_hostile_sweep.py); "
        "`-m sweep` runs it alone, `-m 'not sweep'` leaves it out")


@pytest.fixture(scope="session")
def headlight_nonnegative(tmp_path_factory):
    """The headlight through the small planar rig (8·10^6 rays), converted with the
    non-negative projection: made once for the Mitsuba tests and the Mitsuba example."""
    d = tmp_path_factory.mktemp("headlight")
    sim = nf.simulate("headlight", str(d / "acq"), rays=8_000_000)
    nf.convert(sim.manifest, str(d / "h.nfl"), nonnegative=True)
    return str(d / "h.nfl")
