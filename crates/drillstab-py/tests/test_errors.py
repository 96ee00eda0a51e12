"""Bad input: ValueError with the CLI's message (every bad-parameter case of the CLI tests that
has a Python counterpart); NaN, negative, huge values and wrong types never crash."""

import math
import subprocess
import sys

import pytest

import drillstab
from conftest import REPO, cli_error

RIG = REPO / "examples" / "rgd_oil_well.toml"
LUMPED = REPO / "crates" / "drillstab-cli" / "tests" / "data" / "rig.toml"


def raises_same(cli_args, call):
    want = cli_error(*cli_args)
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value) == want


@pytest.mark.parametrize(
    "flags,kw",
    [
        (["--omega", "-1"], {"omega": -1}),
        (["--kappa", "2"], {"kappa": 2}),
        (["--nu", "NaN"], {"nu": math.nan}),
        (["--blades", "0"], {"n_blades": 0}),
        (["--psi", "-0.5"], {"psi": -0.5}),
        (["--ca=-0.001"], {"c_axial": -0.001}),
        (["--ct", "inf"], {"c_torsional": math.inf}),
        (["--count", "0"], {"count": 0}),
        (["--floor", "NaN"], {"floor": math.nan}),
    ],
)
def test_roots_bad_parameters(flags, kw):
    raises_same(["roots", *flags], lambda: drillstab.roots(**kw))


@pytest.mark.parametrize(
    "flags,kw",
    [
        (["--omega", "-1"], {"omega": -1}),
        (["--kappa", "2"], {"kappa": 2}),
        (["--nu", "NaN"], {"nu": math.nan}),
        (["--blades", "0"], {"n_blades": 0}),
        (["--psi", "-0.5"], {"psi": -0.5}),
    ],
)
def test_point_checks_like_the_cli(flags, kw):
    raises_same(["roots", *flags], lambda: drillstab.Point(**kw))
    raises_same(["roots", *flags], lambda: drillstab.Point().replace(**kw))


def test_critical_bad_input():
    raises_same(
        ["critical", "--vary", "speed", "--from", "0", "--to", "1"],
        lambda: drillstab.critical(vary="speed", start=0, stop=1),
    )
    raises_same(
        ["critical", "--vary", "omega", "--from", "-1", "--to", "1"],
        lambda: drillstab.critical(vary="omega", start=-1, stop=1),
    )
    raises_same(
        ["critical", "--vary", "psi", "--from", "0", "--to", "1", "--kappa", "-1"],
        lambda: drillstab.critical(vary="psi", start=0, stop=1, kappa=-1),
    )
    with pytest.raises(ValueError, match="stop must be finite, got NaN"):
        drillstab.critical(vary="psi", start=0, stop=math.nan)
    with pytest.raises(ValueError, match="mode must be one of all, axial, torsional, got bounce"):
        drillstab.critical(mode="bounce")


@pytest.mark.parametrize(
    "x,y,pyx,pyy",
    [
        ("speed:0:1", "psi:0:1", ("speed", 0, 1), ("psi", 0, 1)),
        ("omega:2:1", "psi:0:1", ("omega", 2, 1), ("psi", 0, 1)),
        ("omega:0:1", "psi:0:1", ("omega", 0, 1), ("psi", 0, 1)),
        ("omega:0.5:1:1", "psi:0:1", ("omega", 0.5, 1, 1), ("psi", 0, 1)),
        ("omega:0.5:1", "psi:nan:1", ("omega", 0.5, 1), ("psi", math.nan, 1)),
        ("omega:0.5:1", "kappa:0:2", ("omega", 0.5, 1), ("kappa", 0, 2)),
    ],
)
def test_chart_bad_axes(x, y, pyx, pyy):
    raises_same(["chart", "--x", x, "--y", y], lambda: drillstab.chart(x=pyx, y=pyy))


def test_simulate_bad_input():
    raises_same(["simulate", "--duration", "NaN"], lambda: drillstab.simulate(duration=math.nan))
    raises_same(["simulate", "--duration", "-1"], lambda: drillstab.simulate(duration=-1))
    raises_same(["simulate", "--omega", "0"], lambda: drillstab.simulate(omega=0))
    # the energy target's range is the library's (the CLI words its own parse error)
    for target in (0.0, 0.5, math.nan):
        with pytest.raises(ValueError, match=r"^energy_target must be in \(0, 1e-2\], got "):
            drillstab.simulate(energy_target=target)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "old,new",
    [
        ("length_m = 200.0\n", ""),
        ("[bit]\n", "[bit]\ncolour = 1\n"),
        ("length_m = 1000.0", "length_m = -1000.0"),
        ("inner_diameter_m = 0.1086", "inner_diameter_m = 0.2"),
        ("blades = 4", "blades = 0"),
        ("friction_coefficient = 0.6", "friction_coefficient = nan"),
        ("[operating]", "[operating"),
    ],
)
def test_bad_rig_files_name_the_key_and_line(tmp_path, old, new):
    good = RIG.read_text()
    assert old in good
    path = write(tmp_path, "bad.toml", good.replace(old, new))
    raises_same(["convert", "--config", path], lambda: drillstab.Rig.from_toml(path))


def test_unknown_key_of_a_lumped_file(tmp_path):
    path = write(tmp_path, "bad.toml", LUMPED.read_text() + "bit_colour = 3\n")
    raises_same(["roots", "--config", path], lambda: drillstab.Rig.from_toml(path))


def test_lumped_file_gives_the_cli_point():
    from conftest import cli_json

    rig = drillstab.Rig.from_toml(LUMPED)
    assert drillstab.roots(rig).to_dict() == cli_json("roots", "--json", "--config", LUMPED)
    with pytest.raises(ValueError, match="map needs a rig description"):
        rig.map()


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="cannot read"):
        drillstab.Rig.from_toml(REPO / "no_such_rig.toml")


def test_bad_rig_dicts_name_the_key():
    from test_cli_parity import rgd_dict

    d = rgd_dict()
    d["pipe"]["length_m"] = -1000.0
    with pytest.raises(ValueError, match=r"^pipe.length_m must be > 0, got -1000$"):
        drillstab.Rig.from_dict(d)
    d = rgd_dict()
    del d["collars"]["length_m"]
    with pytest.raises(ValueError, match="missing field `length_m`"):
        drillstab.Rig.from_dict(d)
    d = rgd_dict()
    d["bit"]["blades"] = "four"
    with pytest.raises(ValueError, match="^rig: bit.blades: invalid type"):
        drillstab.Rig.from_dict(d)
    d = rgd_dict()
    d["rock"]["friction_coefficient"] = math.nan
    with pytest.raises(ValueError, match="rock.friction_coefficient must be finite and >= 0"):
        drillstab.Rig.from_dict(d)


@pytest.mark.parametrize(
    "flags,kw",
    [
        (["--wob", "0:10kN"], {"wob": (0, 10e3)}),
        (["--rpm", "200:20"], {"rpm": (200, 20)}),
        (["--rpm", "0:20"], {"rpm": (0, 20)}),
        (["--rop=-1:10"], {"rop": (-1, 10)}),
        (["--cells", "1x10"], {"cells": (1, 10)}),
        (["--wob", "0:nan"], {"wob": (0, math.nan)}),
    ],
)
def test_map_bad_ranges(flags, kw):
    raises_same(["map", "--config", RIG, *flags], lambda: drillstab.Rig.from_toml(RIG).map(**kw))


# ---- never crash -------------------------------------------------------------------------

WEIRD = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-300, 1e300, -1e300, 10**30, "x", None, [1.0], True]
OK = (ValueError, TypeError, OverflowError, drillstab.NumericalError)

# Valid-but-extreme inputs that once made the library's work grow without bound (spectrum:
# collocation windows up to |lambda| ~ 1/nu, c, Psi; boundary: the (p, omega) grid of a line
# from 1e300; simulate: the samples of a very long run). The library now refuses them before
# the work starts (issue 13's limits, `drillstab::budget`, and the simulation's sample limit).
# They run in a child interpreter with a memory limit, so that a regression cannot hurt the
# machine.
EXTREME = [
    ("roots", {"nu": 1e-8}),  # also omega=1e-300, psi=1e300, c_axial=1e30
    ("roots", {"c_torsional": 1e8}),
    ("roots", {"floor": -1e300}),
    ("critical", {"start": 1e300, "stop": 1.0}),  # also nu=1e-8
    # simulate: the samples of a long run (50 per unit of tau) beyond the limit
    ("simulate", {"duration": 1e12, "kappa": 1.0, "psi": 0.05, "omega": 2.0}),
]


def extreme(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and (
        abs(value) >= 1e20 or 0 < abs(value) <= 1e-8
    )


def survives(call):
    """The call returns or raises a Python error; a Rust panic would be a PanicException
    (a BaseException) and a crash would end the test run."""
    try:
        call()
    except OK:
        pass


@pytest.mark.parametrize("key", ["n_blades", "nu", "kappa", "c_axial", "c_torsional", "psi", "omega"])
@pytest.mark.parametrize("value", WEIRD, ids=repr)
def test_roots_and_point_never_crash(key, value):
    survives(lambda: drillstab.Point(**{key: value}))
    survives(lambda: drillstab.Point().replace(**{key: value}))
    if key in ("kappa", "n_blades") or not extreme(value):
        survives(lambda: drillstab.roots(**{key: value}))
        survives(lambda: drillstab.critical(vary="psi", start=0.0, stop=3.0, **{key: value}))


@pytest.mark.parametrize("value", WEIRD, ids=repr)
def test_other_arguments_never_crash(value):
    survives(lambda: drillstab.roots(count=value))
    survives(lambda: drillstab.roots(point=value))
    survives(lambda: drillstab.critical(vary=value))
    survives(lambda: drillstab.chart(x=("omega", 0.5, value, 4), y=("psi", 0.0, 1.0, 4)))
    survives(lambda: drillstab.chart(x=("omega", 0.5, 1.0, value), y=("psi", 0.0, 1.0, 4)))
    survives(lambda: drillstab.chart(x=value))
    survives(lambda: drillstab.simulate(duration=5.0, perturb=value))
    survives(lambda: drillstab.simulate(duration=5.0, wf=value))
    survives(lambda: drillstab.roots_many(value))
    rig = drillstab.Rig.from_toml(RIG)
    survives(lambda: rig.map(rpm=(20.0, value), cells=(4, 4)))
    survives(lambda: rig.map(cells=(value, 4)))
    survives(lambda: drillstab.Rig.from_dict({"pipe": value}))
    if not extreme(value):
        survives(lambda: drillstab.roots(floor=value))
        survives(lambda: drillstab.critical(start=value, stop=1.0))
        survives(lambda: drillstab.roots_many([{"omega": value}]))


@pytest.mark.parametrize("fn,kw", EXTREME, ids=repr)
def test_extreme_values_end_in_an_error_not_out_of_memory(fn, kw):
    code = f"""
import resource, drillstab
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
try:
    drillstab.{fn}(**{kw!r})
except (ValueError, drillstab.NumericalError):
    pass
"""
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=4)
    except subprocess.TimeoutExpired:
        pytest.fail("still running after 4 s")
    assert out.returncode == 0, out.stderr.decode()[-300:]


def test_huge_cell_counts_are_refused_not_allocated():
    # the library's limit (drillstab::budget, the CLI's message) fires before any allocation
    with pytest.raises(ValueError, match=r"^omega cells must be <= 20000 per axis, got 1000000$"):
        drillstab.chart(x=("omega", 0.5, 1.0, 10**6), y=("psi", 0.0, 1.0, 10**6))
    with pytest.raises(ValueError, match="cells must be"):
        drillstab.Rig.from_toml(RIG).map(cells=(10**6, 10**6))
