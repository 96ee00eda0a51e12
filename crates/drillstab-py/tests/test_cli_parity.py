"""The package against the `drillstab` command line: same numbers, same JSON names."""

import csv
import io
import json
import math

import numpy as np
import pytest

import drillstab
from conftest import REPO, cli_json, point_flags, run_cli

RIG = REPO / "examples" / "rgd_oil_well.toml"

POINTS = [
    drillstab.Point(),
    drillstab.Point(kappa=0.01, psi=0.5, omega=1.0),
    drillstab.Point(kappa=0.0),  # drift root set aside
    drillstab.Point(kappa=1.0, psi=0.05, omega=3.0, n_blades=3),
    drillstab.Point(nu=0.01, kappa=0.01, psi=10.0, omega=0.2),  # many roots, windows
]


@pytest.mark.parametrize("p", POINTS, ids=repr)
def test_roots_to_dict_equals_cli_json(p):
    assert drillstab.roots(p).to_dict() == cli_json("roots", "--json", *point_flags(p))


def test_roots_count_and_floor_equal_cli():
    p = drillstab.Point(kappa=0.01, psi=0.5)
    flags = point_flags(p)
    assert drillstab.roots(p, count=3).to_dict() == cli_json("roots", "--json", "--count", 3, *flags)
    got = drillstab.roots(p, floor=-0.5).to_dict()
    assert got == cli_json("roots", "--json", "--floor", -0.5, *flags)
    assert all(r["re"] > -0.5 for r in got["roots"])


def test_roots_keywords_override_point():
    p = drillstab.Point(kappa=0.2)
    a = drillstab.roots(p, psi=0.7).to_dict()
    b = cli_json("roots", "--json", *point_flags(p.replace(psi=0.7)))
    assert a == b and a["parameters"]["psi"] == 0.7


def test_roots_of_a_rig_equal_cli_config():
    rig = drillstab.Rig.from_toml(RIG)
    assert drillstab.roots(rig).to_dict() == cli_json("roots", "--json", "--config", RIG)


def test_roots_arrays_are_the_json_roots():
    r = drillstab.roots(count=6)
    d = r.to_dict()
    assert len(r) == 6 and r.roots.shape == (6,)
    np.testing.assert_array_equal(r.roots.real, [x["re"] for x in d["roots"]])
    np.testing.assert_array_equal(r.roots.imag, [x["im"] for x in d["roots"]])
    np.testing.assert_array_equal(r.residuals, [x["residual"] for x in d["roots"]])
    assert r.modes == [x["mode"] for x in d["roots"]]
    assert (r.verdict, r.unstable_count, r.spectral_abscissa) == (
        d["verdict"], d["unstable_count"], d["spectral_abscissa"],
    )


@pytest.mark.parametrize(
    "vary,start,stop,mode,kw",
    [
        ("psi", 0.0, 30.0, "all", {}),
        ("psi", 3.0, 0.0, "torsional", {"kappa": 1.0}),
        ("omega", 0.5, 10.0, "axial", {"kappa": 0.01}),
        ("ca", 0.0, 0.3, "all", {}),
    ],
)
def test_critical_equals_cli_transitions(vary, start, stop, mode, kw):
    p = drillstab.Point(**kw)
    got = drillstab.critical(p, vary=vary, start=start, stop=stop, mode=mode)
    want = cli_json(
        "critical", "--json", "--vary", vary, "--from", start, "--to", stop, "--mode", mode,
        *point_flags(p),
    )
    assert got == want["transitions"]
    for t in got:
        assert {"value", "direction", "frequency", "mode", "lobe", "l1", "criticality"} <= set(t)
        # the sign of the first Lyapunov coefficient is the criticality (docs/criticality.md)
        if t["l1"] is not None and t["criticality"] != "degenerate":
            assert (t["l1"] < 0) == (t["criticality"] == "supercritical")


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def opt_int(s):
    return -1 if s == "" else int(s)


@pytest.mark.parametrize(
    "x,y,kw",
    [
        (("omega", 0.1, 20.0, 40), ("psi", 0.0, 15.0, 30), {}),
        (("omega", 0.5, 6.0, 24), ("psi", 0.0, 3.0, 16), {"kappa": 1.0}),
        (("kappa", 0.0, 1.0, 20), ("nu", 0.02, 0.3, 12), {"psi": 0.5}),
    ],
)
def test_chart_equals_cli_csv_cell_for_cell(tmp_path, x, y, kw):
    p = drillstab.Point(**kw)
    c = drillstab.chart(p, x=x, y=y)
    path = tmp_path / "cells.csv"
    spec = lambda a: ":".join(map(str, a))
    out = run_cli("chart", "--x", spec(x), "--y", spec(y), "--csv", path, "--quiet", *point_flags(p))
    assert out.returncode == 0, out.stderr
    rows = read_csv(path)
    nx, ny = x[3], y[3]
    assert len(rows) == nx * ny
    assert c.unstable_count.shape == (ny, nx) and c.verdict.shape == (ny, nx)
    assert c.unstable_count.dtype == np.int64
    for k, row in enumerate(rows):
        j, i = divmod(k, nx)
        assert float(row[x[0]]) == c.x[i]
        assert float(row[y[0]]) == c.y[j]
        assert row["state"] == c.verdict[j, i]
        assert opt_int(row["unstable_count"]) == c.counts[j, i]
        assert opt_int(row["implied_count"]) == c.implied_count[j, i]
        want = -1 if row["state"] == "undetermined" else opt_int(row["unstable_count"])
        assert c.unstable_count[j, i] == want
    assert c.undetermined == sum(r["state"] == "undetermined" for r in rows)


def test_chart_json_equals_cli_json(tmp_path):
    path = tmp_path / "chart.json"
    out = run_cli(
        "chart", "--x", "omega:0.5:6:24", "--y", "psi:0:3:16", "--kappa", 1, "--json", path,
        "--quiet",
    )
    assert out.returncode == 0, out.stderr
    want = json.loads(path.read_text())
    c = drillstab.chart(kappa=1.0, x=("omega", 0.5, 6.0, 24), y=("psi", 0.0, 3.0, 16))
    assert c.to_dict() == want["chart"]
    assert c.undetermined == want["undetermined"]
    # the curve arrays are the JSON curves
    assert len(c.curves) == len(want["chart"]["curves"]) > 0
    for got, ref in zip(c.curves, want["chart"]["curves"]):
        assert got["mode"] == ref["mode"]
        np.testing.assert_array_equal(got["x"], [q["x"] for q in ref["points"]])
        np.testing.assert_array_equal(got["y"], [q["y"] for q in ref["points"]])
        np.testing.assert_array_equal(got["lobe"], [q["lobe"] for q in ref["points"]])
        np.testing.assert_array_equal(got["l1"], [q["l1"] for q in ref["points"]])
        assert got["criticality"] == [q["criticality"] for q in ref["points"]]
    # the torsional boundary at kappa = 1 changes criticality near Omega = 1.1 (docs/criticality.md)
    kinds = {k for curve in c.curves for k in curve["criticality"]}
    assert kinds == {"supercritical", "subcritical"}


def test_chart_abscissa_equals_cli_csv(tmp_path):
    path = tmp_path / "cells.csv"
    out = run_cli(
        "chart", "--x", "omega:0.5:6:8", "--y", "psi:0:3:6", "--kappa", 1, "--abscissa",
        "--csv", path, "--quiet",
    )
    assert out.returncode == 0, out.stderr
    c = drillstab.chart(kappa=1.0, x=("omega", 0.5, 6.0, 8), y=("psi", 0.0, 3.0, 6), abscissa=True)
    for k, row in enumerate(read_csv(path)):
        j, i = divmod(k, 8)
        want = float(row["spectral_abscissa"]) if row["spectral_abscissa"] else math.nan
        assert c.abscissa[j, i] == want or (math.isnan(want) and math.isnan(c.abscissa[j, i]))


@pytest.mark.parametrize(
    "kw,sim",
    [
        ({"psi": 0.3, "omega": 3.0}, {"duration": 30.0, "perturb": 1e-3}),
        ({"kappa": 1.0, "psi": 0.2, "omega": 1.0}, {"duration": 60.0, "perturb": 1e-3, "wf": 0.1, "tf": 0.05}),
        ({"kappa": 0.5, "psi": 0.05, "omega": 2.0}, {"duration": 40.0}),
    ],
)
def test_simulate_equals_cli_json_and_csv(tmp_path, kw, sim):
    p = drillstab.Point(**kw)
    run = drillstab.simulate(p, **sim)
    path = tmp_path / "run.csv"
    flags = ["--duration", sim["duration"]]
    if "perturb" in sim:
        flags += ["--perturb", sim["perturb"]]
    if "wf" in sim:
        flags += ["--wf", sim["wf"], "--tf", sim["tf"]]
    want = cli_json("simulate", "--json", "--out", path, *flags, *point_flags(p))
    assert run.measures, "measures"
    for key, value in run.measures.items():
        assert want[key] == value, key
    assert run.stop_info == want["stop"]
    assert run.stop == (want["stop"] if isinstance(want["stop"], str) else next(iter(want["stop"])))
    assert len(run.events) == want["events"]
    assert run.steps == (want["steps"], want["rejected_steps"])
    assert (run.energy_residual, run.rtol, run.reruns) == (want["energy_residual"], want["rtol"], want["reruns"])
    # the time series: the CLI's CSV column by column
    rows = read_csv(path)
    header = open(path).readline().strip().split(",")
    assert run.column_names == header
    assert len(run.t) == len(rows) and run.t[-1] == want["duration"]
    for name in header:
        col = run.column(name)
        if name == "regime":
            assert list(col) == [r[name] for r in rows]
        else:
            ref = np.array([float(r[name]) if r[name] else math.nan for r in rows])
            np.testing.assert_array_equal(col, ref, err_msg=name)
    np.testing.assert_array_equal(run.bit_speed, run.column("bit_speed"))


def test_a_run_again_for_its_energy_target_equals_the_cli():
    # an undamped axial bounce (N 1, nu 0.01, c 0, Psi 0, Omega 0.01): over 150 tau its balance
    # misses 1e-7 at rtol 1e-8 (global error), so both run it again, at the same tighter tolerance
    p = drillstab.Point(n_blades=1, nu=0.01, kappa=0.0, c_axial=0.0, c_torsional=0.0, psi=0.0, omega=0.01)
    once = drillstab.simulate(p, duration=150.0, perturb=0.3, energy_target=None)
    run = drillstab.simulate(p, duration=150.0, perturb=0.3, energy_target=1e-7)
    want = cli_json("simulate", "--json", "--duration", 150, "--perturb", 0.3, "--energy-target", "1e-7", *point_flags(p))
    assert (once.reruns, once.rtol) == (0, 1e-8) and once.energy_residual > 1e-7
    assert run.reruns == want["reruns"] == 1
    assert run.rtol == want["rtol"] < 1e-8
    assert run.energy_residual == want["energy_residual"] <= 1e-7
    assert run.steps == (want["steps"], want["rejected_steps"])


def test_simulate_a_rig_equals_cli_config():
    rig = drillstab.Rig.from_toml(RIG)
    run = drillstab.simulate(rig, duration=20.0)
    want = cli_json("simulate", "--json", "--config", RIG, "--duration", 20)
    for key, value in run.measures.items():
        assert want[key] == value, key
    assert run.stop_info == want["stop"]


def rgd_dict():
    """examples/rgd_oil_well.toml written out by hand."""
    return {
        "pipe": {"length_m": 1000.0, "outer_diameter_m": 0.1270, "inner_diameter_m": 0.1086},
        "collars": {"length_m": 200.0, "outer_diameter_m": 0.1524, "inner_diameter_m": 0.05715},
        "material": {
            "youngs_modulus_pa": 210.0e9, "shear_modulus_pa": 80.0e9, "density_kg_per_m3": 7850.0,
        },
        "bit": {"radius_m": 0.108, "blades": 4, "wear_flat_length_m": 1.0e-3},
        "rock": {
            "intrinsic_specific_energy_pa": 60.0e6, "cutting_force_ratio": 0.6,
            "contact_strength_pa": 60.0e6, "friction_coefficient": 0.6,
        },
        "damping": {"axial_ratio": 0.05, "torsional_ratio": 0.05},
        "operating": {"rpm": 60.0, "weight_on_bit_n": 60.0e3},
    }


def test_rig_from_toml_equals_rig_from_dict_and_cli_convert():
    a = drillstab.Rig.from_toml(RIG)
    b = drillstab.Rig.from_dict(rgd_dict())
    assert a.dimensionless() == b.dimensionless()
    assert a.lumped() == b.lumped()
    assert a.to_dict() == b.to_dict()
    want = cli_json("convert", "--config", RIG, "--json")
    assert a.dimensionless() == want["dimensionless"]
    assert a.lumped() == want["lumped"]
    assert a.steady_state() == want["steady_state"]
    assert a.physical() == want["physical"]
    assert a.point().to_dict() == want["dimensionless"]
    # the dict round trip
    assert drillstab.Rig.from_dict(a.to_dict()).dimensionless() == a.dimensionless()


@pytest.mark.parametrize("rop", [None, (0.0, 150.0)])
def test_rig_map_equals_cli_map(tmp_path, rop):
    rig = drillstab.Rig.from_toml(RIG)
    js, cells_csv = tmp_path / "map.json", tmp_path / "map.csv"
    args = ["map", "--config", RIG, "--rpm", "20:200", "--wob", "0:150kN", "--cells", "30x20",
            "--json", js, "--csv", cells_csv, "--quiet"]
    if rop:
        args += ["--rop", "0:150"]
    out = run_cli(*args)
    assert out.returncode == 0, out.stderr
    m = rig.map(rpm=(20, 200), wob=(0, 150e3), cells=(30, 20), rop=rop)
    want = json.loads(js.read_text())
    assert m.to_dict() == want
    assert m.operating_point == want["operating_point"]
    assert m.margins == want["operating_point"]["margin"]
    assert m.vertical == ("rate_of_penetration" if rop else "weight_on_bit")
    rows = read_csv(cells_csv)
    ycol = "rop_m_per_h" if rop else "wob_kn"
    for k, row in enumerate(rows):
        j, i = divmod(k, 30)
        assert float(row["rpm"]) == m.x[i]
        assert float(row[ycol]) == m.y[j]
        assert row["state"] == m.verdict[j, i]
    assert m.unstable_count.shape == (20, 30)
    assert m.chart.to_dict() == want["chart_dimensionless"]
    assert m.friction_weight_n / 1e3 == want["friction_weight_kn"]
    assert m.iso_lines and all(len(l["x"]) == len(l["y"]) >= 2 for l in m.iso_lines)


def test_rig_map_with_a_top_drive_equals_cli_map(tmp_path):
    # a controlled [top_drive]: the operating point's verdict and margins are the controlled
    # system's (to its stick-slip onset), and the onset line is the CLI's `controllers` entry
    soft = REPO / "examples" / "rgd_top_drive.toml"
    js = tmp_path / "map.json"
    out = run_cli("map", "--config", soft, "--rpm", "20:200", "--wob", "0:200kN", "--cells", "20x16",
                  "--json", js, "--quiet")
    assert out.returncode == 0, out.stderr
    m = drillstab.Rig.from_toml(soft).map(rpm=(20, 200), wob=(0, 200e3), cells=(20, 16))
    want = json.loads(js.read_text())
    assert m.to_dict() == want
    line = m.top_drive_onset
    assert line["controller"] == "soft_torque" and len(line["rpm"]) == len(line["wob_kn"])
    # the WOB margin reaches the onset at the operating RPM (151.37 kN, README)
    op = m.operating_point
    assert op["weight_on_bit_kn"] + op["margin"]["wob_increase_kn"] == pytest.approx(line["operating_wob_kn"], rel=1e-9)
    assert line["operating_wob_kn"] == pytest.approx(151.37, abs=0.01)
    # the rigid rig has no line
    assert drillstab.Rig.from_toml(RIG).map(cells=(8, 6)).top_drive_onset is None


def test_envelope_equals_cli_nonlinear_chart(tmp_path):
    # the same simulations: class, SSI and the linear verdict cell for cell
    path = tmp_path / "env.csv"
    out = run_cli(
        "chart", "--nonlinear", "--x", "omega:1:3:3", "--y", "psi:0.05:0.3:3", "--kappa", 1,
        "--csv", path, "--quiet",
    )
    assert out.returncode == 0, out.stderr
    rows = read_csv(path)
    e = drillstab.envelope(kappa=1.0, x=("omega", 1.0, 3.0, 3), y=("psi", 0.05, 0.3, 3))
    assert e["ssi"].shape == (3, 3)
    assert sum(e["counts"].values()) == 9
    for k, row in enumerate(rows):
        j, i = divmod(k, 3)
        assert row["class"] == e["class"][j][i]
        assert row["linear"] == e["linear"][j][i]
        assert row["linear"] == e["chart"].verdict[j, i]
        want = float(row["ssi"]) if row["ssi"] else float("nan")
        np.testing.assert_equal(e["ssi"][j, i], want)
    with pytest.raises(ValueError, match="duration must be finite and > 0"):
        drillstab.envelope(duration=-1.0)
