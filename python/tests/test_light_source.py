"""nearfield.LightSource: next-event estimation and emitted rays from Python, on the disk's
light field, against the exact wall quadrature; threads at once; bad arguments raise
ValueError (the bindings map InvalidArgument to it)."""
import math
import threading

import numpy as np
import pytest

import nearfield as nf


@pytest.fixture(scope="module")
def disk(tmp_path_factory):
    d = tmp_path_factory.mktemp("ls")
    sim = nf.simulate("disk", str(d / "acq"), rays=4_000_000)
    nf.convert(sim.manifest, str(d / "disk.nfl"))
    return nf.LightField(str(d / "disk.nfl"))


def test_nee_mean_is_the_wall(disk):
    ls = nf.LightSource(disk)
    rng = np.random.default_rng(3)
    x = np.array([[0.05, -0.02, 1.2]])
    q = ls.sample_li(x, rng.random((20000, 2)))
    f = np.where(q.pdf > 0, q.radiance * -q.wi[:, 2] / np.where(q.pdf > 0, q.pdf, 1), 0)
    e = disk.wall_irradiance(1.2, [0.05], [-0.02])[0, 0]
    # Unbiased on the signed exact dual: within 4 standard errors.
    assert abs(f.mean() - e) < 4 * f.std() / math.sqrt(len(f))
    # The density seen from the direction alone (MIS) is the sample's, to rounding.
    p = ls.pdf_li(np.repeat(x, 50, 0), q.wi[:50])
    np.testing.assert_allclose(p, q.pdf[:50], rtol=1e-9)


def test_world_placement_and_emission(disk):
    m = np.eye(4)
    m[:3, 3] = [1.0, 2.0, 3.0]
    ls = nf.LightSource(disk, to_world=m)
    s = ls.surface()
    assert s.corner[2] == pytest.approx(3.0 + disk.header.s_z_m)
    e = ls.sample_le(np.random.default_rng(1).random((50000, 5)))
    assert np.all(e.pdf_pos > 0) and np.all(e.pdf_dir > 0)
    # Mean photon weight = flux (4 standard errors).
    assert abs(e.weight.mean() - ls.power()) < 4 * e.weight.std() / math.sqrt(50000)
    np.testing.assert_allclose(ls.pdf_le(e.origin[:20], e.direction[:20]),
                               np.stack([e.pdf_pos[:20], e.pdf_dir[:20]], 1), rtol=1e-12)


def test_threads_at_once(disk):
    # Four threads in sample_li at once (the GIL released inside): the results of one thread.
    ls = nf.LightSource(disk)
    u = np.random.default_rng(2).random((3000, 2))
    x = np.array([[0.0, 0.0, 1.5]])
    want = ls.sample_li(x, u).pdf
    got = [None] * 4

    def run(i):
        got[i] = ls.sample_li(x, u).pdf

    ts = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=120)
    assert all(g is not None and np.array_equal(g, want) for g in got)


def test_bad_arguments(disk):
    with pytest.raises(ValueError):
        nf.LightSource(disk, channel=3)
    ls = nf.LightSource(disk)
    with pytest.raises(ValueError):
        ls.sample_li(np.zeros((2, 3)), np.zeros((5, 2)))
    with pytest.raises(ValueError):
        ls.sample_le(np.zeros((5, 4)))
    with pytest.raises(ValueError):
        nf.LightSource(disk, to_world=np.ones(3))


def test_samplers_cached_and_exact(disk):
    # The default sampler is the cached one; the exact one is a setting away. Both unbiased at
    # fresh points (one sample each, the way a path tracer calls it): within 4 standard
    # errors of the exact quadrature averaged over the same points.
    cached = nf.LightSource(disk)
    exact = nf.LightSource(disk, li=nf.LiSamplerSettings(method="exact"))
    assert cached.li_settings.method == "cached" and exact.li_settings.method == "exact"
    rng = np.random.default_rng(8)
    n = 4000
    x = np.column_stack([rng.uniform(-0.05, 0.05, n), rng.uniform(-0.05, 0.05, n), np.full(n, 1.2)])
    u = rng.random((n, 2))
    e = np.array([disk.wall_irradiance(1.2, [p[0]], [p[1]])[0, 0] for p in x[:200]])
    for ls in (cached, exact):
        q = ls.sample_li(x[:200], u[:200])
        f = np.where(q.pdf > 0, q.radiance * -q.wi[:, 2] / np.where(q.pdf > 0, q.pdf, 1), 0)
        assert abs((f - e).mean()) < 4 * (f - e).std() / math.sqrt(200) + 1e-12
    q = cached.sample_li(x, u)
    ok = q.pdf > 0
    np.testing.assert_allclose(cached.pdf_li(x[ok][:100], q.wi[ok][:100]), q.pdf[ok][:100],
                               rtol=1e-9)
    st = cached.cache_stats()
    assert st.nodes > 0 and st.lit_nodes > 0 and st.bytes > 0 and st.transient == 0
    assert exact.cache_stats().nodes == 0
    with pytest.raises(ValueError):
        nf.LiSamplerSettings(method="fast")
    with pytest.raises(ValueError):
        nf.LightSource(disk, li=nf.LiSamplerSettings(cell=0.0))
    with pytest.raises(TypeError):
        nf.LiSamplerSettings(cells=1.0)


def test_batched_calls_on_threads(disk):
    # One batch on all cores (threads=0, the default), on 1 and on 3 threads: the same arrays
    # bit for bit (each chunk of rows is one thread's); a thread count out of range refused.
    ls = nf.LightSource(disk)
    rng = np.random.default_rng(4)
    n = 9000
    x = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), np.full(n, 1.2)])
    u = rng.random((n, 2))
    wi = -x / np.linalg.norm(x, axis=1)[:, None]
    ref = ls.sample_li(x, u, threads=1)
    for threads in (0, 3):
        q = ls.sample_li(x, u, threads=threads)
        assert np.array_equal(q.pdf, ref.pdf) and np.array_equal(q.point, ref.point)
        assert np.array_equal(ls.li(x, wi, threads=threads), ls.li(x, wi, threads=1))
        assert np.array_equal(ls.pdf_li(x, wi, threads=threads), ls.pdf_li(x, wi, threads=1))
        e = rng.random((n, 5))
        assert np.array_equal(ls.sample_le(e, threads=threads).weight, ls.sample_le(e, threads=1).weight)
    with pytest.raises(ValueError, match="threads"):
        ls.sample_li(x, u, threads=-1)
