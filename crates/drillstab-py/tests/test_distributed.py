"""The distributed (wave) string from Python: parity with the CLI's `roots`, `critical`, `map`,
`simulate` and `convert --config` on the same rig files (`model = "distributed"`), in both
damping forms (`damping="exact"`, the default, and "high-frequency", the CLI's `--damping`),
closed forms of the wave string computed here from the rig file's geometry, and bad input.

Rig files: examples/well_a_distributed.toml (Well A, axial and torsional waves coupled through
the bit) and variants written by `rig_file` (torsion only, a soft-torque top drive, a uniform
pipe-only string under a matched top)."""

import csv
import json
import math

import numpy as np
import pytest

import drillstab
from conftest import REPO, cli_error, cli_json, run_cli

WELL_A = REPO / "examples" / "well_a_distributed.toml"
TEXT = WELL_A.read_text()

TORSION = ("axial_damping_per_s = 0.398\n", "axial_damping_per_s = 0.398\naxial = false\n")
SOFT_TORQUE = ("[distributed]", '[top_drive]\ncontroller = "soft_torque"\ninertia_kg_m2 = 2900.0\n\n[distributed]')
# the collars as the pipe: one uniform section of 2500 m
UNIFORM = ("outer_diameter_m = 0.1778\ninner_diameter_m = 0.10763", "outer_diameter_m = 0.146529\ninner_diameter_m = 0.123024")
MATCHED = ("top_reflection = 1.0", "top_reflection = 0.0")
UNDAMPED = [
    ("torsional_damping_per_s = 0.398", "torsional_damping_per_s = 0.0"),
    ("axial_damping_per_s = 0.398", "axial_damping_per_s = 0.0"),
]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The variants of Well A as rig files (the CLI reads files)."""
    folder = tmp_path_factory.mktemp("rigs")

    def write(name, *replacements):
        text = TEXT
        for old, new in replacements:
            assert old in text, old
            text = text.replace(old, new)
        path = folder / f"{name}.toml"
        path.write_text(text)
        return path

    return {
        "well_a": WELL_A,
        "torsion": write("torsion", TORSION),
        "soft_torque": write("soft_torque", TORSION, SOFT_TORQUE),
        "uniform": write("uniform", UNIFORM),
        "matched": write("matched", TORSION, UNIFORM, MATCHED, *UNDAMPED),
    }


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(s):
    return float(s) if s else math.nan


# ---- the rig and its waves (`convert`) ------------------------------------------------------


def test_model_and_with_model_follow_the_file():
    rig = drillstab.Rig.from_toml(WELL_A)
    assert rig.model == "distributed"
    assert rig.to_dict()["model"] == "distributed"
    assert rig.to_dict()["distributed"]["top_reflection"] == 1.0
    lumped = rig.with_model("lumped")
    assert lumped.model == "lumped" and rig.model == "distributed"
    assert lumped.with_model("distributed").to_dict() == rig.to_dict()
    assert drillstab.Rig.from_dict(rig.to_dict()).model == "distributed"
    assert drillstab.Rig.from_toml(REPO / "examples" / "rgd_oil_well.toml").model == "lumped"


def test_waves_equal_cli_convert(files):
    for key in ("well_a", "uniform"):
        want = cli_json("convert", "--config", files[key], "--json")
        rig = drillstab.Rig.from_toml(files[key])
        assert want["model"] == rig.model == "distributed"
        assert rig.waves() == want["waves"]
        # the lumped groups of the same file are convert's too
        assert rig.dimensionless() == want["dimensionless"]


def test_uniform_string_rings_at_4L_over_c(files):
    """A uniform string (the collars as the pipe) with a free bit: fixed top f_k = (2k-1)c/(4L),
    free top f_k = k c/(2L), c = sqrt(G/rho) or sqrt(E/rho); impedances J sqrt(G rho), A sqrt(E rho),
    all from the rig file's numbers here."""
    d = drillstab.Rig.from_toml(files["uniform"]).to_dict()
    m, pipe = d["material"], d["pipe"]
    length = pipe["length_m"] + d["collars"]["length_m"]
    rho, g, e = m["density_kg_per_m3"], m["shear_modulus_pa"], m["youngs_modulus_pa"]
    od, id_ = pipe["outer_diameter_m"], pipe["inner_diameter_m"]
    polar, area = math.pi * (od**4 - id_**4) / 32, math.pi * (od**2 - id_**2) / 4
    c_t, c_a = math.sqrt(g / rho), math.sqrt(e / rho)
    w = drillstab.Rig.from_toml(files["uniform"]).waves(count=6)
    k = np.arange(1, 7)
    np.testing.assert_allclose(w["torsional_fixed_top_hz"], (2 * k - 1) * c_t / (4 * length), rtol=1e-12)
    np.testing.assert_allclose(w["torsional_free_top_hz"], k * c_t / (2 * length), rtol=1e-12)
    np.testing.assert_allclose(w["axial_fixed_top_hz"], (2 * k - 1) * c_a / (4 * length), rtol=1e-12)
    np.testing.assert_allclose(w["axial_free_top_hz"], k * c_a / (2 * length), rtol=1e-12)
    # the period 4L/c within 0.2 % (the check; here to 1e-12)
    assert 1 / w["torsional_fixed_top_hz"][0] == pytest.approx(4 * length / c_t, rel=2e-3)
    for s in w["sections"]:
        assert s["torsional_wave_speed_m_per_s"] == pytest.approx(c_t, rel=1e-15)
        assert s["torsional_travel_time_s"] == pytest.approx(s["length_m"] / c_t, rel=1e-15)
        assert s["torsional_impedance_n_m_s"] == pytest.approx(polar * math.sqrt(g * rho), rel=1e-14)
        assert s["axial_impedance_n_s_per_m"] == pytest.approx(area * math.sqrt(e * rho), rel=1e-14)
    # Well A's BHA lengthens the period beyond 4L/c (deep_strings.md §1.2)
    well_a = drillstab.Rig.from_toml(WELL_A).waves()
    assert 1 / well_a["torsional_fixed_top_hz"][0] > 4 * length / c_t


# ---- roots ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key,kw,flags",
    [
        ("torsion", {}, []),
        ("torsion", {"damping": "high-frequency"}, ["--damping", "high-frequency"]),
        ("torsion", {"count": 1}, ["--count", 1]),
        ("torsion", {"count": 1, "damping": "high-frequency"}, ["--count", 1, "--damping", "high-frequency"]),
        ("torsion", {"exact_damping": True, "floor": -0.1}, ["--exact-damping", "--floor", -0.1]),
        ("torsion", {"damping": "exact", "exact_damping": True, "count": 1}, ["--damping", "exact", "--exact-damping", "--count", 1]),
        ("well_a", {"floor": 0.8}, ["--floor", 0.8]),
        ("well_a", {"floor": 0.8, "damping": "high-frequency"}, ["--floor", 0.8, "--damping", "high-frequency"]),
        ("well_a", {"floor": 0.5, "axial_boundary": "hook_load"}, ["--floor", 0.5, "--axial-boundary", "hook_load"]),
        ("soft_torque", {"exact_damping": True, "floor": -0.1}, ["--exact-damping", "--floor", -0.1]),
        ("soft_torque", {"damping": "high_frequency", "floor": -0.1}, ["--damping", "high_frequency", "--floor", -0.1]),
    ],
    ids=repr,
)
def test_roots_equal_cli_json(files, key, kw, flags):
    rig = drillstab.Rig.from_toml(files[key])
    r = rig.roots(**kw)
    want = cli_json("roots", "--config", files[key], "--json", *flags)
    assert isinstance(r, drillstab.DistributedRoots)
    assert r.to_dict() == want
    assert want["model"] == "distributed" and want["roots"]
    # the default is the CLI's: the exact form, the high-frequency answer beside it
    exact = kw.get("damping", "exact") == "exact"
    assert r.damping == want["damping"] == ("exact" if exact else "high_frequency")
    assert r.high_frequency == want.get("high_frequency")
    if exact:
        hf = want["high_frequency"]
        np.testing.assert_array_equal(r.high_frequency_roots, [complex(x["re"], x["im"]) for x in hf["roots"]])
        assert hf["verdict"] in ("stable", "unstable") and hf["complete"]
    else:
        assert r.high_frequency_roots is None and "high_frequency" not in want
    # the arrays are the JSON's numbers
    np.testing.assert_array_equal(r.roots.real, [x["re"] for x in want["roots"]])
    np.testing.assert_array_equal(r.roots.imag, [x["im"] for x in want["roots"]])
    np.testing.assert_array_equal(r.residuals, [x["residual"] for x in want["roots"]])
    np.testing.assert_array_equal(r.delays, want["delays"])
    assert (r.verdict, r.unstable_count, r.floor, r.complete, len(r)) == (
        want["verdict"], want["unstable_count"], want["floor"], want["complete"], len(want["roots"]),
    )
    assert r.essential_abscissa == want["essential_abscissa"]
    assert r.time_unit_s == want["time_unit_s"]
    np.testing.assert_array_equal(r.roots_per_s, r.roots / want["time_unit_s"])
    if "exact_damping_roots" in want:
        # paired with the high-frequency roots, all of them whatever the count (as the CLI)
        continued = r.exact_damping_roots
        assert len(continued) == len(want["exact_damping_roots"]) == len(want["high_frequency"]["roots"])
        for z, ref in zip(continued, want["exact_damping_roots"]):
            assert (z.real, z.imag) == (ref["re"], ref["im"])
    else:
        assert r.exact_damping_roots is None and not kw.get("exact_damping")
    if key == "soft_torque":
        assert r.top_drive == want["top_drive"] and r.top_drive["controller"]["kind"] == "pi"
    else:
        assert r.top_drive is None and "top_drive" not in want


def test_with_model_lumped_equals_cli_model_lumped():
    rig = drillstab.Rig.from_toml(WELL_A).with_model("lumped")
    want = cli_json("roots", "--config", WELL_A, "--model", "lumped", "--json")
    got = rig.roots().to_dict()
    assert isinstance(rig.roots(), drillstab.Roots)
    assert got == want
    assert drillstab.roots(rig).to_dict() == want


def _bit_impedance(sections, top, k, s, exact):
    """T(L) = -Z Omega(L) at the bit (high-frequency or exact damping form), the sections
    (travel time, impedance) top to bottom under the top impedance top = (num, den)."""
    v = np.array([-top[0], top[1]], dtype=complex)
    for t, z0 in sections:
        if exact:
            gamma, z = t * np.sqrt(s * (s + k)), z0 * np.sqrt((s + k) / s)
        else:
            gamma, z = t * (s + k / 2), z0
        ch, sh = np.cosh(gamma), np.sinh(gamma)
        v = np.array([ch * v[0] - z * sh * v[1], -sh / z * v[0] + ch * v[1]])
    return -v[0] / v[1]


def characteristic(rig, s, exact=False, top_drive=None):
    """The closed loop D(s) (drillstab::distributed::linear, module doc) from the rig file's
    numbers alone: A_a A_t + E (K_c A_t - g K_t A_a), or A_t - g K_t E for an axially rigid bit,
    with A = s Z_bit(s) (no bit lumps), E = 1 - exp(-s t_N); the torsional top the reflection
    eta, or a PI top drive's Z = I s + K_p + K_i/s (`top_drive`: the gains it was tuned to).
    Returns D and the size of its terms."""
    d = rig.to_dict()
    mat, bit, rock, dist = d["material"], d["bit"], d["rock"], d["distributed"]
    rho, g_mod, e_mod = mat["density_kg_per_m3"], mat["shear_modulus_pa"], mat["youngs_modulus_pa"]
    phys = rig.physical()  # the operating point's feed V0 and speed Omega0
    omega0, v0 = phys["rotary_speed_rad_per_s"], phys["feed_velocity_m_per_s"]
    a, n = bit["radius_m"], bit["blades"]
    eps, zeta_r = rock["intrinsic_specific_energy_pa"], rock["cutting_force_ratio"]
    k_c, k_t, g = zeta_r * eps * a * n, eps * a * a * n / 2, v0 / omega0
    t_n = 2 * math.pi / (n * omega0)
    tors, axial = [], []
    for sec in (d["pipe"], d["collars"]):
        od, id_ = sec["outer_diameter_m"], sec["inner_diameter_m"]
        polar, area = math.pi * (od**4 - id_**4) / 32, math.pi * (od**2 - id_**2) / 4
        tors.append((sec["length_m"] / math.sqrt(g_mod / rho), polar * math.sqrt(g_mod * rho)))
        axial.append((sec["length_m"] / math.sqrt(e_mod / rho), area * math.sqrt(e_mod * rho)))
    eta = dist["top_reflection"]
    top_t = (tors[0][1] * (1 + eta), 1 - eta)  # Z = zeta (1 + eta)/(1 - eta)
    if top_drive is not None:
        pi = top_drive["controller"]
        assert pi["kind"] == "pi"
        top_t = (pi["ki"] + pi["kp"] * s + top_drive["inertia_kg_m2"] * s * s, s)
    a_t = s * _bit_impedance(tors, top_t, dist["torsional_damping_per_s"], s, exact)
    e = 1 - np.exp(-s * t_n)
    if not dist["axial"]:
        return a_t - g * k_t * e, abs(a_t) + abs(g * k_t * e)
    a_a = s * _bit_impedance(axial, (1.0, 0.0), dist["axial_damping_per_s"], s, exact)  # feed imposed
    terms = [a_a * a_t, e * k_c * a_t, e * g * k_t * a_a]
    return terms[0] + terms[1] - terms[2], sum(map(abs, terms))


@pytest.mark.parametrize("key,floor", [("torsion", None), ("well_a", 0.8), ("uniform", 0.4), ("soft_torque", -0.1)])
def test_roots_satisfy_the_characteristic_equation(files, key, floor):
    """The exact form's roots (the default) are zeros of the exact D, the high-frequency roots
    beside them zeros of the high-frequency D, and each continuation pairs the two."""
    rig = drillstab.Rig.from_toml(files[key])
    r = rig.roots(floor=floor, exact_damping=True)
    assert r.damping == "exact" and len(r) >= 2
    top = r.top_drive

    def is_root(lam, exact, tolerance):
        s = lam / r.time_unit_s
        value, size = characteristic(rig, s, exact=exact, top_drive=top)
        assert abs(value) <= tolerance * size, (lam, exact, abs(value) / size)
        # not vacuous: a small step off the root is far from zero
        off, size_off = characteristic(rig, s * (1 + 1e-3), exact=exact, top_drive=top)
        assert abs(off) > 1e-5 * size_off, (lam, exact)

    for lam in r.roots:
        is_root(lam, True, 1e-8)
    hf = r.high_frequency_roots
    assert len(hf) >= 2
    for lam, exact in zip(hf, r.exact_damping_roots):
        is_root(lam, False, 1e-9)
        is_root(exact, True, 1e-8)
        assert exact != lam  # the damping forms differ (k = 0.398 1/s)
    # the listed exact roots are the continuations of the high-frequency ones
    for lam in r.roots:
        assert np.min(np.abs(r.exact_damping_roots - lam)) <= 1e-9 * abs(lam), lam


# ---- critical -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key,vary,start,stop,scan,damping",
    [
        ("torsion", "wob", 33e3, 80e3, None, None),
        ("torsion", "wob", 33e3, 80e3, None, "high-frequency"),
        ("torsion", "rpm", 30.0, 200.0, 17, None),
        ("torsion", "rpm", 30.0, 200.0, 17, "high-frequency"),
        ("torsion", "torsional_damping_per_s", 0.1, 1.0, None, "exact"),
        ("torsion", "torsional_damping_per_s", 0.1, 1.0, None, "high-frequency"),
    ],
)
def test_critical_equals_cli_json(files, key, vary, start, stop, scan, damping):
    rig = drillstab.Rig.from_toml(files[key])
    kw = {} if scan is None else {"scan": scan}
    flags = [] if scan is None else ["--scan", scan]
    if damping is not None:
        kw["damping"] = damping
        flags += ["--damping", damping]
    got = rig.critical(vary=vary, start=start, stop=stop, **kw)
    want = cli_json("critical", "--config", files[key], "--vary", vary, "--from", start, "--to", stop, "--json", *flags)
    assert got == want
    assert got["damping"] == ("high_frequency" if damping == "high-frequency" else "exact")
    assert got["critical"], "a change of stability on the line"


@pytest.mark.parametrize("damping,onset", [("exact", 41227.7), ("high-frequency", 41353.9)])
def test_critical_wob_is_where_a_root_crosses(files, damping, onset):
    # Well A torsion only at 60 RPM: the stick-slip onset 41.23 kN in the exact damping form,
    # 41.35 kN in the high-frequency one (README, docs/distributed_string.md)
    rig = drillstab.Rig.from_toml(files["torsion"])
    c = rig.critical(vary="wob", start=33e3, stop=80e3, damping=damping)
    w = c["first_instability"]
    assert w == pytest.approx(onset, abs=0.05)
    below, above = (
        drillstab.Rig.from_dict(_with_wob(rig, x)).roots(damping=damping) for x in (w - 1.0, w + 1.0)
    )
    assert (below.verdict, above.verdict) == ("stable", "unstable")
    assert below.spectral_abscissa < 0 < above.spectral_abscissa


def _with_wob(rig, wob):
    d = rig.to_dict()
    d["operating"]["weight_on_bit_n"] = wob
    return d


def test_matched_top_onset_is_the_closed_form(files):
    """A uniform undamped string under a matched top (eta = 0), torsion only: the bit sees the
    impedance zeta_t, D(s) = s zeta_t - g K_t (1 - e^{-s t_N}), unstable once g K_t t_N/zeta_t =
    T_c0/(zeta_t Omega0) > 1 (deep_strings.md; K_crit t_N = 1), i.e. at the cutting weight
    W_c0 = 2 zeta_r zeta_t Omega0 / a, WOB = W_f + W_c0 with W_f = sigma a N l."""
    rig = drillstab.Rig.from_toml(files["matched"])
    d = rig.to_dict()
    mat, bit, rock, pipe = d["material"], d["bit"], d["rock"], d["pipe"]
    polar = math.pi * (pipe["outer_diameter_m"] ** 4 - pipe["inner_diameter_m"] ** 4) / 32
    zeta_t = polar * math.sqrt(mat["shear_modulus_pa"] * mat["density_kg_per_m3"])
    a, omega0 = bit["radius_m"], d["operating"]["rpm"] * 2 * math.pi / 60
    w_f = rock["contact_strength_pa"] * a * bit["blades"] * bit["wear_flat_length_m"]
    closed_form = w_f + 2 * rock["cutting_force_ratio"] * zeta_t * omega0 / a
    c = rig.critical(vary="wob", start=w_f + 1e3, stop=w_f + 3 * (closed_form - w_f), scan=9)
    assert c["first_instability"] == pytest.approx(closed_form, rel=1e-9)
    assert c["critical"][0]["before"][0] == "stable"


# ---- map ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key,rpm,wob,cells,damping",
    [("torsion", (20, 200), (33e3, 80e3), (12, 8), None), ("torsion", (20, 200), (33e3, 80e3), (12, 8), "high-frequency"),
     ("well_a", (40, 120), (35e3, 80e3), (2, 2), None), ("well_a", (40, 120), (35e3, 80e3), (2, 2), "high-frequency"),
     ("soft_torque", (40, 120), (35e3, 80e3), (4, 3), "exact"), ("soft_torque", (40, 120), (35e3, 80e3), (4, 3), "high-frequency")],
)
def test_map_equals_cli_json_and_csv(tmp_path, files, key, rpm, wob, cells, damping):
    js, cells_csv = tmp_path / "map.json", tmp_path / "map.csv"
    flags = [] if damping is None else ["--damping", damping]
    out = run_cli(
        "map", "--config", files[key], "--rpm", f"{rpm[0]}:{rpm[1]}", "--wob", f"{wob[0] / 1e3}:{wob[1] / 1e3}kN",
        "--cells", f"{cells[0]}x{cells[1]}", "--json", js, "--csv", cells_csv, "--quiet", *flags,
    )
    assert out.returncode == 0, out.stderr
    kw = {} if damping is None else {"damping": damping}
    m = drillstab.Rig.from_toml(files[key]).map(rpm=rpm, wob=wob, cells=cells, **kw)
    want = json.loads(js.read_text())
    assert isinstance(m, drillstab.DistributedMap)
    assert m.to_dict() == want
    assert m.damping == want["map"]["damping"] == ("high_frequency" if damping == "high-frequency" else "exact")
    assert m.high_frequency_disagreements == want["map"]["high_frequency_disagreements"]
    assert (m.high_frequency_disagreements is None) == (damping == "high-frequency")
    nx, ny = cells
    assert m.verdict.shape == m.unstable_count.shape == (ny, nx)
    np.testing.assert_array_equal(m.x, want["map"]["rpm"])
    np.testing.assert_array_equal(m.wob_n, want["map"]["wob_n"])
    rows = read_csv(cells_csv)
    assert len(rows) == nx * ny
    for k, row in enumerate(rows):
        j, i = divmod(k, nx)
        assert float(row["rpm"]) == m.x[i]
        assert float(row["wob_kn"]) == m.y[j]
        assert row["state"] == m.verdict[j, i]
        assert (int(row["count"]) if row["count"] else -1) == m.unstable_count[j, i]
    assert m.essential_abscissa == want["map"]["essential_abscissa"]
    assert m.undetermined == sum(r["state"] == "marginal" for r in rows)
    assert (m.top_drive is None) == ("top_drive" not in want)


@pytest.mark.parametrize("damping", ["exact", "high-frequency"])
def test_map_cells_agree_with_roots(files, damping):
    # each cell's verdict is the roots' verdict at that operating point (torsion only), in
    # the same damping form
    rig = drillstab.Rig.from_toml(files["torsion"])
    m = rig.map(rpm=(20, 200), wob=(33e3, 80e3), cells=(3, 3), damping=damping)
    verdicts = set()
    for j, w in enumerate(m.wob_n):
        for i, r in enumerate(m.x):
            d = _with_wob(rig, w)
            d["operating"]["rpm"] = r
            roots = drillstab.Rig.from_dict(d).roots(damping=damping)
            assert roots.verdict == m.verdict[j, i]
            assert roots.unstable_count == m.unstable_count[j, i]
            verdicts.add(roots.verdict)
    assert verdicts == {"stable", "unstable"}


def test_map_disagreements_are_the_cells_the_forms_differ_in(files):
    """Between the two forms' onsets at 60 RPM (41.23 and 41.35 kN, torsion only) the exact
    form is unstable and the high-frequency one stable: the exact map's
    high_frequency_disagreements counts exactly the cells where the high-frequency map differs,
    and each is where the roots' own high-frequency answer differs."""
    rig = drillstab.Rig.from_toml(files["torsion"])
    kw = {"rpm": (40, 80), "wob": (41.2e3, 41.4e3), "cells": (3, 3)}
    exact, hf = rig.map(**kw), rig.map(damping="high-frequency", **kw)
    differ = (exact.verdict != hf.verdict) | (exact.unstable_count != hf.unstable_count)
    assert exact.high_frequency_disagreements == differ.sum() >= 1
    assert hf.high_frequency_disagreements is None
    for j, w in enumerate(exact.wob_n):
        for i, r in enumerate(exact.x):
            d = _with_wob(rig, w)
            d["operating"]["rpm"] = r
            roots = drillstab.Rig.from_dict(d).roots()
            other = (roots.high_frequency["verdict"], roots.high_frequency["unstable_count"])
            assert other == (hf.verdict[j, i], hf.unstable_count[j, i])
            assert differ[j, i] == (other != (roots.verdict, roots.unstable_count))
    # the cell at 60 RPM, 41.3 kN is one of them
    assert (exact.verdict[1, 1], hf.verdict[1, 1]) == ("unstable", "stable")


# ---- simulate -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key,kw,flags",
    [
        ("well_a", {"seconds": 20.0}, ["--seconds", 20]),
        ("torsion", {"seconds": 10.0, "perturb": 0.05, "time_step": 2e-3}, ["--seconds", 10, "--perturb", 0.05, "--time-step", 2e-3]),
        ("torsion", {"duration": 10.0}, ["--duration", 10]),
        ("soft_torque", {"seconds": 10.0, "perturb": 0.1}, ["--seconds", 10, "--perturb", 0.1]),
    ],
    ids=repr,
)
def test_simulate_equals_cli_json_and_csv(tmp_path, files, key, kw, flags):
    path = tmp_path / "run.csv"
    want = cli_json("simulate", "--config", files[key], "--json", "--out", path, *flags)
    run = drillstab.Rig.from_toml(files[key]).simulate(**kw)
    assert isinstance(run, drillstab.DistributedSimulation)
    assert run.to_dict() == want
    for name, value in run.measures.items():
        assert want[name] == value, name
    assert run.energy == want["energy"] and run.energy_residual == want["energy_residual"]
    assert run.stop_info == want["stop"] and len(run.events) == want["events"]
    assert (run.steps, run.time_step_s) == (want["steps"], want["time_step_s"])
    assert run.torsional_period_s == want["torsional_period_s"]
    # the time series: the CLI's CSV column by column (its t_s is the column t)
    rows = read_csv(path)
    header = open(path).readline().strip().split(",")
    assert run.column_names == ["t" if h == "t_s" else h for h in header]
    assert len(run.t) == len(rows) and run.t[-1] == want["duration_s"]
    for name, col in zip(header, run.column_names):
        if name == "regime":
            assert list(run.column(col)) == [r[name] for r in rows]
        else:
            np.testing.assert_array_equal(run.column(col), [number(r[name]) for r in rows], err_msg=name)
    np.testing.assert_array_equal(run.bit_speed, run.bit_speed_rad_per_s / run.rotary_speed_rad_per_s)
    # the energy balance of the run closes (library: <= 1e-8)
    e = run.energy
    residual = e["stored_end"] - e["stored_start"] - e["top_work"] + e["bit_work"] + e["damping_loss"]
    assert abs(residual) <= 1e-8 * max(map(abs, e.values()))


def test_simulate_rings_at_the_roots_frequency(files):
    """Torsion only, stable (60 RPM, 40 kN): a small disturbance of the steady state rings down
    at the rightmost root of the exact damping form (the simulation's damping; `roots`'
    default) — the wave simulation against the linear analysis, two separate parts of the
    library. After 80 s the next mode (Re s = -0.13 1/s) is down by e^{-0.1 * 80} = 3e-4
    against it (after 40 s only by 1.6e-2, which biased the fit's growth rate by 3.5 %); a
    two-term linear prediction x[n+1] = a x[n] + b x[n-1] over the rest gives r e^{+-i theta}:
    frequency theta/h and growth rate ln(r)/h."""
    rig = drillstab.Rig.from_toml(files["torsion"])
    root = rig.roots()
    s = root.roots[0] / root.time_unit_s
    high_frequency = root.high_frequency_roots[0] / root.time_unit_s
    assert root.damping == "exact" and root.verdict == "stable" and s.real < 0
    run = rig.simulate(seconds=120.0, perturb=1e-2)
    keep = run.t > 80.0
    x, t = (run.bit_speed - 1.0)[keep][::20], run.t[keep][::20]
    h = t[1] - t[0]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([x[1:-1], x[:-2]]), x[2:], rcond=None)
    r = math.sqrt(-b)
    frequency, growth = math.acos(a / (2 * r)) / h, math.log(r) / h
    assert frequency == pytest.approx(s.imag, rel=1e-3)  # measured 4.1e-4
    # the growth rate to 1 % (measured -0.027080 against -0.027003 1/s, 2.9e-3: the grid
    # string's travel times are quantised, travel_time_error about 1e-3 s, and the fit sees
    # what is left of the other modes); the high-frequency form's root (-0.02951 1/s) is
    # 8 % away, and the fit tells them apart
    assert growth == pytest.approx(s.real, rel=1e-2)
    assert abs(growth - high_frequency.real) > 5e-2 * abs(high_frequency.real)


# ---- lumped routing ---------------------------------------------------------------------------


def test_lumped_rig_methods_are_the_functions():
    rig = drillstab.Rig.from_toml(REPO / "examples" / "rgd_oil_well.toml")
    assert rig.roots().to_dict() == drillstab.roots(rig).to_dict()
    assert rig.roots(axial_boundary="hook_load").to_dict() == cli_json(
        "roots", "--config", REPO / "examples" / "rgd_oil_well.toml", "--axial-boundary", "hook_load", "--json"
    )
    assert rig.critical(vary="psi", start=0.0, stop=3.0) == drillstab.critical(rig, vary="psi", start=0.0, stop=3.0)
    a, b = rig.simulate(duration=5.0), drillstab.simulate(rig, duration=5.0)
    assert a.measures == b.measures
    np.testing.assert_array_equal(a.bit_speed, b.bit_speed)
    assert isinstance(rig.map(cells=(4, 3)), drillstab.Map)


# ---- bad input ---------------------------------------------------------------------------------


def raises_like_cli(cli_args, call):
    """ValueError whose message is the CLI's, or its tail (the CLI prefixes the file's name and
    what it was building)."""
    # the flags' names are the keywords' (`--seconds` is `seconds=`)
    want = cli_error(*cli_args).replace("--", "")
    with pytest.raises(ValueError) as e:
        call()
    got = str(e.value)
    assert want == got or want.endswith(": " + got), (want, got)
    return got


def write(tmp_path, old, new):
    assert old in TEXT
    path = tmp_path / "bad.toml"
    path.write_text(TEXT.replace(old, new))
    return path


@pytest.mark.parametrize(
    "old,new,key",
    [
        ("top_reflection = 1.0", "top_reflection = 2.0", "distributed.top_reflection"),
        ("torsional_damping_per_s = 0.398", "torsional_damping_per_s = -1", "distributed.torsional_damping_per_s"),
        ('model = "distributed"', 'model = "wave"', "model"),
        ("axial_damping_per_s = 0.398\n", "axial_damping_per_s = 0.398\ncolour = 1\n", "colour"),
    ],
)
def test_bad_distributed_rig_files_name_the_key(tmp_path, old, new, key):
    path = write(tmp_path, old, new)
    got = raises_like_cli(["roots", "--config", path], lambda: drillstab.Rig.from_toml(path))
    assert key in got


@pytest.mark.parametrize(
    "flags,call,name",
    [
        (["roots", "--count", 0], lambda r: r.roots(count=0), "count"),
        (["roots", "--floor", "NaN"], lambda r: r.roots(floor=math.nan), "floor"),
        (["roots", "--axial-boundary", "sideways"], lambda r: r.roots(axial_boundary="sideways"), "axial boundary"),
        (["roots", "--model", "wave"], lambda r: r.with_model("wave"), "model"),
        (["critical", "--vary", "speed", "--from", 0, "--to", 1], lambda r: r.critical(vary="speed", start=0, stop=1), "vary"),
        (["critical", "--vary", "wob", "--from", 10, "--to", 4e4], lambda r: r.critical(vary="wob", start=10, stop=4e4), "weight_on_bit_n"),
        (["critical", "--vary", "rpm", "--from", 50, "--to", 50], lambda r: r.critical(vary="rpm", start=50, stop=50), "rpm"),
        (["critical", "--vary", "rpm", "--from", 50, "--to", 60, "--scan", 1], lambda r: r.critical(vary="rpm", start=50, stop=60, scan=1), "scan"),
        (["map", "--rpm", "0:100", "--wob", "40:80kN"], lambda r: r.map(rpm=(0, 100), wob=(40e3, 80e3)), "rpm"),
        (["map", "--rpm", "100:50", "--wob", "40:80kN"], lambda r: r.map(rpm=(100, 50), wob=(40e3, 80e3)), "rpm"),
        (["map", "--wob", "0:150kN"], lambda r: r.map(), "wob"),
        (["map", "--wob", "40:80kN", "--cells", "0x3"], lambda r: r.map(wob=(40e3, 80e3), cells=(0, 3)), "cells"),
        (["roots", "--damping", "bogus"], lambda r: r.roots(damping="bogus"), "damping"),
        (["critical", "--vary", "wob", "--from", 33e3, "--to", 8e4, "--damping", "exact-ish"], lambda r: r.critical(vary="wob", start=33e3, stop=8e4, damping="exact-ish"), "damping"),
        (["map", "--wob", "40:80kN", "--damping", "none"], lambda r: r.map(wob=(40e3, 80e3), damping="none"), "damping"),
        (["simulate", "--seconds", -1], lambda r: r.simulate(seconds=-1.0), "duration"),
        (["simulate", "--seconds", "NaN"], lambda r: r.simulate(seconds=math.nan), "duration"),
        (["simulate", "--seconds", 1, "--time-step", -1], lambda r: r.simulate(seconds=1.0, time_step=-1.0), "time_step"),
        (["simulate", "--seconds", 1, "--perturb", "inf"], lambda r: r.simulate(seconds=1.0, perturb=math.inf), "perturbation"),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_bad_parameters_name_the_parameter(files, flags, call, name):
    command, rest = flags[0], flags[1:]
    rig = drillstab.Rig.from_toml(files["torsion"])
    got = raises_like_cli([command, "--config", files["torsion"], *rest], lambda: call(rig))
    assert name in got


def test_python_only_refusals_name_the_parameter():
    well_a = drillstab.Rig.from_toml(WELL_A)
    lumped_file = drillstab.Rig.from_toml(REPO / "examples" / "rgd_oil_well.toml")
    lumped_params = drillstab.Rig.from_toml(REPO / "crates" / "drillstab-cli" / "tests" / "data" / "rig.toml")
    soft_lumped = drillstab.Rig.from_toml(REPO / "examples" / "rgd_top_drive.toml")
    cases = [
        (lambda: drillstab.roots(well_a), "^point: the rig's model is distributed"),
        (lambda: drillstab.simulate(well_a, duration=1.0), "^point: the rig's model is distributed"),
        (lambda: drillstab.chart(well_a), "^point: the rig's model is distributed"),
        (lambda: drillstab.roots_many([well_a]), "^point: the rig's model is distributed"),
        (lambda: well_a.map(wob=(40e3, 80e3), rop=(0, 100)), "^rop is not available for the distributed model"),
        (lambda: well_a.map(wob=(40e3, 80e3), axial_boundary="feed"), "^axial_boundary: the distributed map"),
        (lambda: well_a.critical(vary="wob", start=4e4, stop=5e4, mode="torsional"), "^mode applies to the lumped model"),
        (lambda: well_a.waves(count=0), "^count must be >= 1, got 0"),
        (lambda: lumped_file.roots(exact_damping=True), "^exact_damping applies to the distributed model"),
        # --damping is refused for the lumped model whatever its value, as by the CLI
        (lambda: lumped_file.roots(damping="exact"), "^damping applies to the distributed model"),
        (lambda: lumped_file.critical(vary="psi", start=0, stop=1, damping="high-frequency"), "^damping applies to the distributed model"),
        (lambda: lumped_file.map(cells=(4, 3), damping="exact"), "^damping applies to the distributed model"),
        (lambda: lumped_params.map(damping="exact"), "^damping applies to the distributed model"),
        (lambda: well_a.with_model("lumped").roots(damping="exact"), "^damping applies to the distributed model"),
        (lambda: well_a.roots(exact_damping=True, damping="high-frequency"), "^exact_damping=True and damping=\"high-frequency\" contradict each other"),
        (lambda: lumped_file.simulate(seconds=1.0), "^seconds and time_step apply to the distributed model"),
        (lambda: lumped_file.simulate(axial_boundary="hook_load"), "^axial_boundary applies to the distributed run"),
        (lambda: lumped_file.critical(vary="psi", start=0, stop=1, scan=9), "^scan applies to the distributed model"),
        (lambda: lumped_params.with_model("distributed"), "^model distributed needs a rig description"),
        (lambda: lumped_params.waves(), "^waves need a rig description"),
        (lambda: soft_lumped.roots(), "^top_drive.controller: rig.roots\\(\\) of the lumped model takes a rigid top"),
        (lambda: soft_lumped.critical(vary="psi", start=0, stop=1), "^top_drive.controller: rig.critical"),
        (lambda: soft_lumped.simulate(duration=1.0), "^top_drive.controller: rig.simulate"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    # the lumped functions take the distributed file's lumped model explicitly
    assert drillstab.roots(well_a.with_model("lumped")).verdict in ("stable", "unstable")
    assert drillstab.roots(well_a.point()).to_dict() == drillstab.roots(well_a.with_model("lumped")).to_dict()


WEIRD = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-300, 1e300, 10**30, "x", None, [1.0], True]
OK = (ValueError, TypeError, OverflowError, drillstab.NumericalError)


def survives(call):
    try:
        call()
    except OK:
        pass


@pytest.mark.parametrize("value", WEIRD, ids=repr)
def test_distributed_methods_never_crash(files, value):
    rig = drillstab.Rig.from_toml(files["torsion"])
    survives(lambda: rig.roots(count=value))
    survives(lambda: rig.waves(count=value if not isinstance(value, float) or value < 1e4 else 3))
    survives(lambda: rig.critical(vary="wob", start=value, stop=5e4, scan=3))
    survives(lambda: rig.critical(vary="rpm", start=60.0, stop=61.0, scan=value))
    survives(lambda: rig.map(rpm=(20.0, value), wob=(40e3, 5e4), cells=(2, 2)))
    survives(lambda: rig.map(wob=(40e3, 5e4), cells=(value, 2)))
    survives(lambda: rig.simulate(seconds=1.0, perturb=value))
    survives(lambda: rig.with_model(value))
    survives(lambda: rig.roots(damping=value))
    survives(lambda: rig.critical(vary="rpm", start=60.0, stop=61.0, scan=3, damping=value))
    survives(lambda: rig.map(wob=(40e3, 5e4), cells=(2, 2), damping=value))
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and (abs(value) >= 1e20 or 0 < abs(value) < 1e-6)):
        survives(lambda: rig.roots(floor=value))
        survives(lambda: rig.simulate(seconds=value))
        survives(lambda: rig.simulate(seconds=1.0, time_step=value))
