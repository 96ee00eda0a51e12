"""The 24 points of shared/reference/reference_roots.csv (DDE-BIFTOOL, solution-operator
discretisation with Newton correction, confirmed by a pseudospectral computation to 1e-13)
through drillstab.roots, to 1e-10 relative to max(|lambda|, 1)."""

import csv
from collections import OrderedDict

import numpy as np
import pytest

import drillstab
from conftest import REPO

CSV = REPO / "crates" / "drillstab" / "tests" / "data" / "reference_roots.csv"


def reference_points():
    points = OrderedDict()
    with open(CSV) as f:
        for row in csv.DictReader(f):
            key = (int(row["N"]), *(float(row[k]) for k in ("nu", "kappa", "cA", "cT", "Psi", "Omega")))
            points.setdefault(key, []).append(complex(float(row["re"]), float(row["im"])))
    return list(points.items())


def close(a, b):
    return abs(a - b) <= 1e-10 * max(abs(b), 1.0)


def test_there_are_24_points():
    assert len(reference_points()) == 24


@pytest.mark.parametrize("key,ref", reference_points(), ids=lambda v: str(v) if isinstance(v, tuple) else "")
def test_rightmost_roots_match_dde_biftool(key, ref):
    n, nu, kappa, ca, ct, psi, omega = key
    lowest = min(r.real for r in ref)
    r = drillstab.roots(
        n_blades=n, nu=nu, kappa=kappa, c_axial=ca, c_torsional=ct, psi=psi, omega=omega,
        floor=lowest - 1e-3,
    )
    assert r.complete, r.notes
    ours = r.roots
    assert ours.dtype == np.complex128
    assert len(ours) >= len(ref)
    for k, want in enumerate(ref):
        got = ours[k]
        # a conjugate pair may be listed in either order
        matched = close(got, want) or (
            want.imag != 0.0 and close(got.conjugate(), want) and close(ours[k ^ 1], want)
        )
        assert matched, (key, k + 1, got, want)
    assert r.verdict == ("unstable" if ref[0].real > 0 else "stable")
    listed_unstable = sum(1 for z in ours if z.real > 0)
    if r.floor <= 0:  # every unstable root is listed
        assert r.unstable_count == listed_unstable
    else:  # only those right of the floor
        assert r.unstable_count >= listed_unstable
    assert r.spectral_abscissa == ours[0].real
    assert np.all(np.diff(ours.real) <= 0), "by decreasing real part"
