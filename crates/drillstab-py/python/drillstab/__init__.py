"""drillstab: stick-slip stability of drill strings, from Python.

The axial-torsional drill-string model of Shi & Li with the Detournay-Defourny bit-rock law and
the corrections of ERRATA.md. Its linearisation about the steady state is the constant-delay
system x'(tau) = A x(tau) + B x(tau - dtau), dtau = 2 pi / (N Omega), whose characteristic
function D(lambda) = nu^2 det(lambda I - A - exp(-lambda dtau) B) (ERRATA section 1) decides
linear stability.

Entry points (keyword arguments; the CLI's defaults):

- ``Point(n_blades=4, nu=0.1, kappa=0.5, c_axial=0.05, c_torsional=0.05, psi=2.0, omega=1.0)``
- ``roots(point, count=None, floor=None)``: rightmost roots and the verdict
- ``critical(point, vary="psi", start=0.0, stop=30.0, mode="all")``: crossings along a line
- ``chart(point, x=("omega", 0.1, 20.0, 200), y=("psi", 0.0, 15.0, 150))``: stability chart
- ``simulate(point, duration=200.0, perturb=1e-6)``: the nonlinear model in time
- ``envelope(point, x=..., y=..., duration=400.0)``: the nonlinear envelope (classes by simulation)
- ``Rig.from_toml(path)`` / ``Rig.from_dict(d)``, ``.map(rpm=..., wob=..., cells=...)``
- ``roots_many(points)`` / ``chart_many(points)``: parallel batches (rayon)

A rig file with ``model = "distributed"`` (pipe and collars as wave sections, ``[distributed]``
table) is analysed through the rig's own methods, which follow its model as the CLI's
``--config`` does: ``rig.roots()``, ``rig.critical(vary="wob", start=..., stop=...)``,
``rig.map(...)``, ``rig.simulate(seconds=...)`` and ``rig.waves()`` (``convert``'s wave speeds,
travel times, impedances and natural frequencies); ``rig.with_model("lumped")`` gives the lumped
model of the same file. ``roots``, ``critical`` and ``map`` of a distributed rig answer in the
exact sqrt(s(s+k)) damping form by default (``damping="exact"``; the high-frequency
quasi-polynomial's answer beside it), or for the quasi-polynomial alone with
``damping="high-frequency"``, as the CLI's ``--damping``. The distributed roots are in units of
the lumped omega_T (``time_unit_s`` = 1/omega_T), everything else is SI with the unit in the
name.

Every computation releases the GIL. Bad input raises ``ValueError`` with the message of the
``drillstab`` command line; a numerical failure raises ``drillstab.NumericalError``.
"""

from ._drillstab import (
    Chart,
    DistributedMap,
    DistributedRoots,
    DistributedSimulation,
    Map,
    NumericalError,
    Point,
    Rig,
    Roots,
    Simulation,
    chart,
    chart_many,
    critical,
    envelope,
    roots,
    roots_many,
    simulate,
)

__all__ = [
    "Chart",
    "DistributedMap",
    "DistributedRoots",
    "DistributedSimulation",
    "Map",
    "NumericalError",
    "Point",
    "Rig",
    "Roots",
    "Simulation",
    "chart",
    "chart_many",
    "critical",
    "envelope",
    "roots",
    "roots_many",
    "simulate",
]
