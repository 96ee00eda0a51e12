"""roots_many / chart_many equal the single calls; the GIL is released during computations."""

import threading
import time

import numpy as np
import pytest

import drillstab


def grid(n):
    rng = np.random.default_rng(7)
    return [
        drillstab.Point(kappa=float(k), psi=float(p), omega=float(o))
        for k, p, o in zip(rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 5.0, n), rng.uniform(0.2, 8.0, n))
    ]


def test_roots_many_equals_roots_one_by_one():
    pts = grid(40)
    many = drillstab.roots_many(pts, count=4)
    assert len(many) == len(pts)
    for p, r in zip(pts, many):
        assert r.to_dict() == drillstab.roots(p, count=4).to_dict()


def test_roots_many_takes_dicts_and_structured_arrays():
    dtype = [("kappa", "f8"), ("psi", "f8"), ("omega", "f8"), ("n_blades", "i4")]
    arr = np.array([(0.5, 2.0, 1.0, 4), (1.0, 0.3, 3.0, 3), (0.01, 0.5, 1.0, 5)], dtype=dtype)
    from_array = drillstab.roots_many(arr)
    from_dicts = drillstab.roots_many(
        [{n: (int(row[n]) if n == "n_blades" else float(row[n])) for n in arr.dtype.names} for row in arr]
    )
    for a, b, row in zip(from_array, from_dicts, arr):
        assert a.to_dict() == b.to_dict()
        p = a.point
        assert (p.kappa, p.psi, p.omega, p.n_blades) == tuple(row.tolist())
        assert (p.nu, p.c_axial, p.c_torsional) == (0.1, 0.05, 0.05)  # CLI defaults


def test_batch_errors_name_the_index():
    with pytest.raises(ValueError, match=r"^points\[1\]: omega must be > 0, got -1$"):
        drillstab.roots_many([drillstab.Point(), {"omega": -1.0}])
    arr = np.array([(1.5,)], dtype=[("n_blades", "f8")])
    with pytest.raises(ValueError, match="blades must be an integer >= 1, got 1.5"):
        drillstab.roots_many(arr)
    with pytest.raises(TypeError, match="unknown point field"):
        drillstab.roots_many(np.array([(1.0,)], dtype=[("speed", "f8")]))
    with pytest.raises(ValueError, match="errors must be one of raise, none"):
        drillstab.roots_many([], errors="ignore")
    assert drillstab.roots_many([]) == []


def test_chart_many_equals_chart():
    pts = [drillstab.Point(kappa=1.0), drillstab.Point(kappa=0.5, nu=0.2)]
    x, y = ("omega", 0.5, 6.0, 12), ("psi", 0.0, 3.0, 8)
    many = drillstab.chart_many(pts, x=x, y=y)
    for p, c in zip(pts, many):
        assert c.to_dict() == drillstab.chart(p, x=x, y=y).to_dict()


def test_the_gil_is_released_while_computing():
    """A Python thread keeps running while another one is inside a computation."""
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.05)
    start = time.perf_counter()
    drillstab.roots_many(grid(300))
    end = time.perf_counter()
    done.set()
    t.join()
    during = [s for s in ticks if start < s < end]
    # with the GIL held the counter could not tick at all until the call returned
    assert end - start > 0.05
    assert len(during) >= 5, (len(during), end - start)
