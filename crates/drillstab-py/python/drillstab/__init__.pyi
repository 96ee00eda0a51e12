"""Type stubs of drillstab (the native module drillstab._drillstab).

Symbols (ERRATA.md): N blades; nu = omega_T/omega_A; kappa = k_A/(k_A + zeta s a N);
c_A, c_T damping ratios (Q^-1 = 2c); Psi = N a (W0 - W_f)/(4 pi zeta k_T) cutting weight;
Omega = Omega_rot/omega_T rotary speed; tau = omega_T t; delay dtau = 2 pi/(N Omega).

The distributed (wave) string (a rig file with model = "distributed"): pipe and collars as
wave sections, speeds c = sqrt(G/rho), sqrt(E/rho) (m/s), impedances zeta_t = J sqrt(G rho)
(N m s/rad), Z_a = A sqrt(E rho) (N s/m); its roots lambda = s t_u are in units of the lumped
omega_T (t_u = 1/omega_T s, `time_unit_s`), everything else SI with the unit in the name.
Its roots, critical values and maps are in the exact sqrt(s(s+k)) damping form by default
(damping="exact"), or the quasi-polynomial's high-frequency form gamma = T(s + k/2)
(damping="high-frequency"), as the CLI's --damping.
"""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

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

_Verdict = Literal["stable", "unstable", "marginal"]
_CellVerdict = Literal["stable", "unstable", "undetermined"]
_ParameterName = Literal["omega", "psi", "kappa", "nu", "ca", "ct", "c_axial", "c_torsional", "psi_omega"]
_AxisSpec = Union[Tuple[str, float, float], Tuple[str, float, float, int]]
# a Rig whose model is "distributed" is refused here (ValueError naming `point`): use its methods
_PointLike = Union["Point", "Rig", Dict[str, float], None]
_Points = Union[Sequence[Union["Point", Dict[str, float]]], npt.NDArray[np.void]]

class NumericalError(RuntimeError):
    """A computation did not succeed numerically (eigenvalue solver, root count, simulation)."""

@final
class Point:
    """A dimensionless parameter point; every value is checked (ValueError with the CLI's
    message, e.g. ``omega must be > 0, got -1``).

    n_blades: N (integer >= 1); nu: omega_T/omega_A (> 0); kappa: k_A/(k_A + zeta s a N) in
    [0, 1]; c_axial, c_torsional: damping ratios (>= 0); psi: Psi (>= 0); omega: Omega (> 0).
    """

    n_blades: int
    nu: float
    kappa: float
    c_axial: float
    c_torsional: float
    psi: float
    omega: float
    def __new__(
        cls,
        n_blades: int = 4,
        nu: float = 0.1,
        kappa: float = 0.5,
        c_axial: float = 0.05,
        c_torsional: float = 0.05,
        psi: float = 2.0,
        omega: float = 1.0,
    ) -> "Point": ...
    @property
    def delay(self) -> float:
        """Delay dtau = 2 pi/(N Omega) (eq. 22)."""
    def to_dict(self) -> Dict[str, float]:
        """The seven values (keys n_blades, nu, kappa, c_axial, c_torsional, psi, omega)."""
    def replace(
        self,
        *,
        n_blades: Optional[int] = None,
        nu: Optional[float] = None,
        kappa: Optional[float] = None,
        c_axial: Optional[float] = None,
        c_torsional: Optional[float] = None,
        psi: Optional[float] = None,
        omega: Optional[float] = None,
    ) -> "Point": ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Roots:
    """The rightmost roots of D(lambda) = nu^2 det(lambda I - A - e^{-lambda dtau} B)
    (ERRATA section 1), each polished by Newton to a relative residual <= 1e-12 and checked
    against an argument-principle count."""

    @property
    def roots(self) -> npt.NDArray[np.complex128]:
        """lambda, by decreasing real part (conjugates both listed)."""
    @property
    def residuals(self) -> npt.NDArray[np.float64]:
        """|D(lambda)|/scale after Newton."""
    @property
    def axial_fractions(self) -> npt.NDArray[np.float64]:
        """Share of each root's motion in the axial factor (NaN if undefined)."""
    @property
    def modes(self) -> List[str]:
        """"axial", "torsional" or "coupled" per root."""
    @property
    def verdict(self) -> _Verdict: ...
    @property
    def unstable_count(self) -> Optional[int]:
        """Roots with Re lambda > 0 by the argument principle (None if the count failed)."""
    @property
    def spectral_abscissa(self) -> float:
        """max Re lambda (drift root excluded); NaN if no root was found."""
    @property
    def floor(self) -> float: ...
    @property
    def complete(self) -> bool: ...
    @property
    def drift_root_removed(self) -> bool: ...
    @property
    def notes(self) -> List[str]: ...
    @property
    def point(self) -> Point: ...
    def to_dict(self) -> Dict[str, Any]:
        """Equal to ``drillstab roots --json`` at the same point."""
    def __len__(self) -> int: ...

@final
class Chart:
    """A stability chart: cell (j, i) is y[j], x[i]; a cell is stable/unstable only if its own
    argument-principle count equals the count implied by the crossings of its column."""

    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Cell centres along x."""
    @property
    def y(self) -> npt.NDArray[np.float64]:
        """Cell centres along y."""
    @property
    def axes(self) -> Tuple[str, str]: ...
    @property
    def unstable_count(self) -> npt.NDArray[np.int64]:
        """Shape (len(y), len(x)); -1 where undetermined."""
    @property
    def counts(self) -> npt.NDArray[np.int64]:
        """The stored count of every cell (the CLI CSV's unstable_count; -1 where empty)."""
    @property
    def implied_count(self) -> npt.NDArray[np.int64]:
        """The count implied by the column crossings (-1 where empty)."""
    @property
    def abscissa(self) -> Optional[npt.NDArray[np.float64]]:
        """Spectral abscissa per cell, with ``abscissa=True`` only."""
    @property
    def verdict(self) -> npt.NDArray[np.str_]:
        """"stable", "unstable" or "undetermined" per cell, shape (len(y), len(x))."""
    @property
    def undetermined(self) -> int: ...
    @property
    def curves(self) -> List[Dict[str, Any]]:
        """D-subdivision boundaries: ``mode`` (str) and arrays ``x``, ``y``, ``frequency``,
        ``lobe`` (U = omega dtau/2 pi in [lobe - 1, lobe)), ``axial_fraction``, ``l1`` (first
        Lyapunov coefficient, NaN where undefined) and ``criticality`` (list of str:
        "supercritical", "subcritical", "degenerate" or "")."""
    @property
    def base(self) -> Point: ...
    def to_dict(self) -> Dict[str, Any]:
        """The ``chart`` object of ``drillstab chart --json``."""

@final
class Simulation:
    """A run of the nonlinear model: columns t (tau = omega_T t), u, du, phi, dphi, depth
    (d/d0, NaN off bottom), weight, torque, bit_speed (Theta'/Omega), top_speed (Theta_t'/Omega),
    motor_torque (T_m/T_c0), regime, delay, as in the CLI's CSV; new columns of the library
    appear as attributes too."""

    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def column_names(self) -> List[str]: ...
    def column(self, name: str) -> npt.NDArray[Any]: ...
    def __getattr__(self, name: str) -> npt.NDArray[Any]: ...
    @property
    def measures(self) -> Dict[str, Any]:
        """Growth rate, dominant frequency, SSI, stick/off-bottom fractions, stick-slip period,
        means (the CLI's JSON names)."""
    @property
    def stop(self) -> str:
        """Why the run ended, e.g. "finished", "stick_reached", "stalled"."""
    @property
    def stop_info(self) -> Union[str, Dict[str, Any]]:
        """The CLI JSON's ``stop`` value."""
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    @property
    def steps(self) -> Tuple[int, int]:
        """(accepted, rejected) integrator steps."""
    @property
    def energy_residual(self) -> float:
        """The lab-frame energy balance's relative residual (the CLI's ``energy_residual``)."""
    @property
    def rtol(self) -> float:
        """The relative tolerance the run was integrated at (1e-8, or tighter where the
        energy target made it run again)."""
    @property
    def reruns(self) -> int:
        """How often the run was run again at a tighter tolerance for the energy target."""
    @property
    def point(self) -> Point: ...

@final
class Map:
    """A rig's stability map: RPM horizontally, WOB (kN) or ROP (m/h) vertically, by the
    linear unit maps of ERRATA section 7 (Omega proportional to RPM, Psi to W0 - W_f, ROP to
    Psi Omega)."""

    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Cell centres (RPM)."""
    @property
    def y(self) -> npt.NDArray[np.float64]:
        """Cell centres (kN, or m/h for an ROP map)."""
    @property
    def vertical(self) -> Literal["weight_on_bit", "rate_of_penetration"]: ...
    @property
    def unstable_count(self) -> npt.NDArray[np.int64]: ...
    @property
    def verdict(self) -> npt.NDArray[np.str_]: ...
    @property
    def curves(self) -> List[Dict[str, Any]]: ...
    @property
    def undetermined(self) -> int: ...
    @property
    def chart(self) -> Chart:
        """The dimensionless chart (Omega, Psi) or (Omega, Psi Omega)."""
    @property
    def operating_point(self) -> Optional[Dict[str, Any]]:
        """rpm, weight_on_bit_kn, rate_of_penetration_m_per_h, verdict, dimensionless, margin."""
    @property
    def margins(self) -> Optional[Dict[str, Optional[float]]]:
        """wob_increase_kn, wob_decrease_kn, rpm_increase, rpm_decrease (None: no boundary in
        the searched range)."""
    @property
    def friction_weight_n(self) -> float:
        """W_f = sigma a N l (N): the bit does not cut below it."""
    @property
    def iso_lines(self) -> List[Dict[str, Any]]:
        """ROP (m/h) iso-lines on a WOB map, WOB (kN) iso-lines on an ROP map."""
    @property
    def top_drive_onset(self) -> Optional[Dict[str, Any]]:
        """With a controlled [top_drive]: its stick-slip onset across the map (controller,
        top_drive, rpm, wob_kn, operating_rpm, operating_wob_kn), else None."""
    def to_dict(self) -> Dict[str, Any]:
        """Equal to the JSON of ``drillstab map --json``."""

_Damping = Literal["exact", "high-frequency", "high_frequency"]

@final
class DistributedRoots:
    """The closed loop's characteristic roots of a distributed rig (lambda = s t_u, the root
    at 0 deflated) in the damping form ``damping``: "exact" (the default; the model as
    written, sqrt(s(s+k)): each root continued from the quasi-polynomial's and polished by
    Newton on the exact closed loop, the list and verdict checked against the exact loop's
    argument-principle count) or "high_frequency" (D(s) of drillstab::distributed::linear as
    a neutral quasi-polynomial, relative residual <= 1e-12, checked against its count right of
    the floor); the verdict is never "stable" when the essential spectrum Re lambda = c_D (the
    same in both forms) is at or right of 0."""

    @property
    def roots(self) -> npt.NDArray[np.complex128]:
        """lambda = s t_u (units of omega_T) of the damping form, by decreasing real part
        (conjugates both listed)."""
    @property
    def roots_per_s(self) -> npt.NDArray[np.complex128]:
        """s = lambda/t_u (1/s): Re s the growth rate (1/s), Im s the angular frequency (rad/s)."""
    @property
    def residuals(self) -> npt.NDArray[np.float64]: ...
    @property
    def multiplicities(self) -> npt.NDArray[np.int64]: ...
    @property
    def damping(self) -> Literal["exact", "high_frequency"]:
        """The damping form of roots, count and verdict (the CLI JSON's ``damping``)."""
    @property
    def high_frequency(self) -> Optional[Dict[str, Any]]:
        """Exact form: the quasi-polynomial's own answer to the same floor (verdict,
        unstable_count, spectral_abscissa, complete, roots; the CLI JSON's
        ``high_frequency``); None in the high-frequency form."""
    @property
    def high_frequency_roots(self) -> Optional[npt.NDArray[np.complex128]]:
        """Exact form: the quasi-polynomial's roots (units of omega_T), all of them right of
        the floor (not limited by ``count``); None in the high-frequency form."""
    @property
    def exact_damping_roots(self) -> Optional[npt.NDArray[np.complex128]]:
        """With exact_damping=True: the exact-form root each of ``high_frequency_roots`` was
        continued to, paired with it (units of omega_T; NaN where the continuation failed;
        the CLI JSON's ``exact_damping_roots``); else None."""
    @property
    def verdict(self) -> _Verdict: ...
    @property
    def unstable_count(self) -> Optional[int]:
        """Roots with Re lambda > 0 by the argument principle (None if not counted)."""
    @property
    def spectral_abscissa(self) -> float:
        """max Re lambda over the listed roots and the essential spectrum (units of omega_T)."""
    @property
    def essential_abscissa(self) -> float:
        """c_D (units of omega_T; -inf when retarded)."""
    @property
    def floor(self) -> float: ...
    @property
    def complete(self) -> bool: ...
    @property
    def neutral(self) -> bool: ...
    @property
    def delays(self) -> npt.NDArray[np.float64]:
        """The quasi-polynomial's delays (units of t_u): sums of round trips 2L/c and t_N."""
    @property
    def time_unit_s(self) -> float:
        """t_u = 1/omega_T (s) of the rig's lumped model."""
    @property
    def notes(self) -> List[str]: ...
    @property
    def top_drive(self) -> Optional[Dict[str, Any]]:
        """The top drive on the string's top (None: [distributed] top_reflection)."""
    def to_dict(self) -> Dict[str, Any]:
        """Equal to ``drillstab roots --config rig.toml --json`` (with the same options:
        ``--damping``, ``--exact-damping``, ...)."""
    def __len__(self) -> int: ...

@final
class DistributedMap:
    """A distributed rig's map over RPM x WOB: each cell's verdict and count right of 0 from
    the closed loop in the damping form ``damping`` (exact by default, or the
    quasi-polynomial's high-frequency form; the wave model has no dimensionless chart to
    rescale, so there are no boundary curves)."""

    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Cell centres (RPM)."""
    @property
    def y(self) -> npt.NDArray[np.float64]:
        """Cell centres (kN)."""
    @property
    def wob_n(self) -> npt.NDArray[np.float64]:
        """Cell centres (N)."""
    @property
    def vertical(self) -> Literal["weight_on_bit"]: ...
    @property
    def unstable_count(self) -> npt.NDArray[np.int64]:
        """Shape (len(y), len(x)); -1 where not counted (marginal)."""
    @property
    def verdict(self) -> npt.NDArray[np.str_]:
        """"stable", "unstable" or "marginal" per cell, shape (len(y), len(x))."""
    @property
    def undetermined(self) -> int:
        """Marginal cells."""
    @property
    def essential_abscissa(self) -> float:
        """c_D of the string, the same in every cell (units of omega_T)."""
    @property
    def time_unit_s(self) -> float: ...
    @property
    def damping(self) -> Literal["exact", "high_frequency"]:
        """The damping form of the cells (the CLI JSON's ``map.damping``)."""
    @property
    def high_frequency_disagreements(self) -> Optional[int]:
        """Exact form: the cells whose verdict or count differs in the high-frequency form;
        None in the high-frequency form."""
    @property
    def top_drive(self) -> Optional[Dict[str, Any]]: ...
    def to_dict(self) -> Dict[str, Any]:
        """Equal to the JSON of ``drillstab map --config rig.toml --json`` (with the same
        ``--damping``)."""

@final
class DistributedSimulation:
    """A run of the wave string (method of characteristics, exact damping form, angle-indexed
    bottom-hole surface, stick and lift-off): columns t (s), bit_speed_rad_per_s,
    bit_speed (Omega_b/Omega0), bit_axial_speed_m_per_s, depth_of_cut_m, depth (d/d0),
    weight_on_bit_n, torque_on_bit_n_m, surface_torque_n_m, top_speed_rad_per_s, regime, as
    the CLI's CSV (whose t_s is t); new columns of the library appear as attributes too."""

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Time (s)."""
    @property
    def column_names(self) -> List[str]: ...
    def column(self, name: str) -> npt.NDArray[Any]: ...
    def __getattr__(self, name: str) -> npt.NDArray[Any]: ...
    @property
    def measures(self) -> Dict[str, Any]:
        """ssi, speed_drop, stick_fraction, off_bottom_fraction, stick_slip_period_s,
        stick_events, lift_off_events, min/max_bit_speed (over Omega0), mean_torque_on_bit_n_m,
        mean_surface_torque_n_m, mean_weight_on_bit_n, window_start_s (second half of the run)."""
    @property
    def stop(self) -> Literal["finished", "stalled"]: ...
    @property
    def stop_info(self) -> Union[str, Dict[str, Any]]: ...
    @property
    def events(self) -> List[Dict[str, Any]]:
        """Dicts with time (s) and kind."""
    @property
    def energy(self) -> Dict[str, float]:
        """stored_start, stored_end, top_work, bit_work, damping_loss (J)."""
    @property
    def energy_residual(self) -> float:
        """|stored_end - stored_start - top_work + bit_work + damping_loss| / largest term."""
    @property
    def steps(self) -> int: ...
    @property
    def time_step_s(self) -> float: ...
    @property
    def torsional_period_s(self) -> float:
        """Fixed-top torsional fundamental period of the string (s), free bit."""
    @property
    def rotary_speed_rad_per_s(self) -> float: ...
    def to_dict(self) -> Dict[str, Any]:
        """Equal to ``drillstab simulate --config rig.toml --json`` (events: the count)."""

@final
class Rig:
    """A rig: geometry and materials (SI units in the key names) lumped into k_T, k_A, I, m
    (pipe and collars in series; collars plus a third of the pipe), or the lumped parameters.
    A rig file with ``model = "distributed"`` is the wave string: its methods ``roots``,
    ``critical``, ``map`` and ``simulate`` follow the model, as the CLI's ``--config`` does."""

    @staticmethod
    def from_toml(path: Union[str, "PathLike[str]"]) -> "Rig":
        """A rig file as ``drillstab convert --config`` reads it (errors name file and line)."""
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> "Rig":
        """The same tables and keys as a dict."""
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def model(self) -> Literal["lumped", "distributed"]:
        """The rig file's top-level ``model`` (lumped parameters: "lumped")."""
    def with_model(self, model: Literal["lumped", "distributed"]) -> "Rig":
        """The same rig with the other model (the CLI's ``--model``)."""
    def lumped(self) -> Dict[str, float]:
        """torsional_stiffness_n_m_per_rad, axial_stiffness_n_per_m, inertia_kg_m2, mass_kg."""
    def physical(self) -> Dict[str, float]: ...
    def steady_state(self) -> Dict[str, float]: ...
    def dimensionless(self) -> Dict[str, float]:
        """The groups at the operating point (ERRATA section 7)."""
    def point(self) -> Point: ...
    def waves(self, count: int = 4) -> Dict[str, Any]:
        """``convert --json``'s ``waves``: per section (pipe, collars) length_m, wave speeds
        (m/s), travel times L/c (s), impedances (N m s/rad, N s/m); the first ``count``
        natural frequencies (Hz) with a free bit: torsional_fixed_top_hz,
        torsional_free_top_hz, axial_fixed_top_hz, axial_free_top_hz."""
    def roots(
        self,
        *,
        count: Optional[int] = None,
        floor: Optional[float] = None,
        exact_damping: bool = False,
        axial_boundary: Optional[str] = None,
        damping: _Damping = "exact",
    ) -> Union[Roots, DistributedRoots]:
        """``roots --config``: ``Roots`` for a lumped rig, ``DistributedRoots`` for a
        distributed one (lambda in units of omega_T for both). Distributed only (a lumped rig
        refuses them, as the CLI ``--damping`` and ``--exact-damping``): ``damping`` "exact"
        (the default: the exact closed loop's roots, the quasi-polynomial's answer in
        ``high_frequency``) or "high-frequency" (the quasi-polynomial alone);
        ``exact_damping=True`` (exact form) pairs each high-frequency root with the exact root
        it was continued to. ``axial_boundary`` "feed" or "hook_load" (distributed: over the
        file's operating.axial_boundary)."""
    def critical(
        self,
        *,
        vary: str,
        start: float,
        stop: float,
        scan: Optional[int] = None,
        mode: Literal["all", "axial", "torsional"] = "all",
        damping: _Damping = "exact",
    ) -> Union[List[Dict[str, Any]], Dict[str, Any]]:
        """``critical --config``. Lumped: vary omega, psi, kappa, nu, ca or ct, the list of
        ``drillstab.critical(rig, ...)``. Distributed: vary rpm (RPM), wob (N), top_reflection,
        torsional_damping_per_s or axial_damping_per_s (1/s), scan points (default 65) then
        bisection, in the ``damping`` form ("exact", the default: the exact closed loop's
        count, or "high-frequency": the quasi-polynomial's; refused for a lumped rig); the CLI
        JSON's dict: model, time_unit_s, damping, parameter, from, to, scan, critical (value,
        bracket, before/after = (verdict, count)), first_instability (the first change from
        stable, or None)."""
    def map(
        self,
        *,
        rpm: Tuple[float, float] = (20.0, 200.0),
        wob: Tuple[float, float] = (0.0, 150e3),
        cells: Tuple[int, int] = (160, 120),
        rop: Optional[Tuple[float, float]] = None,
        axial_boundary: Optional[str] = None,
        damping: _Damping = "exact",
    ) -> Union[Map, DistributedMap]:
        """The map over rpm (RPM) x wob (N), or rpm x rop (m/h) when ``rop`` is given;
        ``axial_boundary`` "feed" or "hook_load" (default: the rig file's, else feed). A
        distributed rig gives a ``DistributedMap`` (wob only, the file's axial boundary; its
        wob range must start above the wear-flat weight W_f; each cell is a root count, about
        a second per cell for a coupled string), its cells in the ``damping`` form ("exact",
        the default, with ``high_frequency_disagreements``; or "high-frequency"); a lumped
        rig refuses ``damping``, as the CLI."""
    def simulate(
        self,
        *,
        duration: float = 200.0,
        perturb: float = 1e-6,
        seconds: Optional[float] = None,
        time_step: Optional[float] = None,
        axial_boundary: Optional[str] = None,
    ) -> Union[Simulation, DistributedSimulation]:
        """``simulate --config``. Lumped: ``drillstab.simulate(rig, duration=..., perturb=...)``.
        Distributed: the wave string for ``seconds`` (s), else ``duration`` tau of the lumped
        omega_T; ``time_step`` (s; default the shortest section travel time / 64); ``perturb``
        the initial bit offset over d0; ``axial_boundary`` over the file's."""

def roots(
    point: _PointLike = None,
    *,
    n_blades: Optional[int] = None,
    nu: Optional[float] = None,
    kappa: Optional[float] = None,
    c_axial: Optional[float] = None,
    c_torsional: Optional[float] = None,
    psi: Optional[float] = None,
    omega: Optional[float] = None,
    count: Optional[int] = None,
    floor: Optional[float] = None,
) -> Roots:
    """Rightmost roots and verdict (``drillstab roots``). ``count`` limits the list, ``floor``
    lists every root with Re lambda > floor. Keywords override ``point``."""

def critical(
    point: _PointLike = None,
    *,
    vary: _ParameterName = "psi",
    start: float = 0.0,
    stop: float = 30.0,
    mode: Literal["all", "axial", "torsional"] = "all",
    n_blades: Optional[int] = None,
    nu: Optional[float] = None,
    kappa: Optional[float] = None,
    c_axial: Optional[float] = None,
    c_torsional: Optional[float] = None,
    psi: Optional[float] = None,
    omega: Optional[float] = None,
) -> List[Dict[str, Any]]:
    """Every crossing of the imaginary axis as ``vary`` walks from start to stop: dicts with
    value, direction ("destabilizing"/"stabilizing"), frequency (omega of lambda = i omega),
    mode, lobe, axial_fraction, residual, l1 (first Lyapunov coefficient of the Hopf
    bifurcation there, None where undefined) and criticality ("supercritical",
    "subcritical", "degenerate" or None) (``drillstab critical --json`` transitions)."""

def chart(
    point: _PointLike = None,
    *,
    x: _AxisSpec = ("omega", 0.1, 20.0, 200),
    y: _AxisSpec = ("psi", 0.0, 15.0, 150),
    abscissa: bool = False,
    n_blades: Optional[int] = None,
    nu: Optional[float] = None,
    kappa: Optional[float] = None,
    c_axial: Optional[float] = None,
    c_torsional: Optional[float] = None,
    psi: Optional[float] = None,
    omega: Optional[float] = None,
) -> Chart:
    """A stability chart in the plane of two parameters (``drillstab chart``); axes are
    (name, lo, hi) or (name, lo, hi, cells) (default cells 160 x 120)."""

def envelope(
    point: _PointLike = None,
    *,
    x: _AxisSpec = ("omega", 0.5, 3.0, 16),
    y: _AxisSpec = ("psi", 0.02, 0.4, 12),
    duration: float = 400.0,
    axial_boundary: str = "feed",
    n_blades: Optional[int] = None,
    nu: Optional[float] = None,
    kappa: Optional[float] = None,
    c_axial: Optional[float] = None,
    c_torsional: Optional[float] = None,
    psi: Optional[float] = None,
    omega: Optional[float] = None,
) -> Dict[str, Any]:
    """The nonlinear envelope (``drillstab chart --nonlinear``): class, ssi, stick_fraction,
    off_bottom_fraction, period, torque_peak_to_peak (arrays (ny, nx)), settled, linear,
    counts, x, y, and the linear ``chart``."""

def simulate(
    point: _PointLike = None,
    *,
    duration: float = 200.0,
    perturb: float = 1e-6,
    energy_target: Optional[float] = 1e-6,
    wf: Optional[float] = None,
    tf: Optional[float] = None,
    n_blades: Optional[int] = None,
    nu: Optional[float] = None,
    kappa: Optional[float] = None,
    c_axial: Optional[float] = None,
    c_torsional: Optional[float] = None,
    psi: Optional[float] = None,
    omega: Optional[float] = None,
) -> Simulation:
    """The nonlinear model in time (``drillstab simulate``): duration in tau = omega_T t,
    perturb = u(0) in steady depths of cut d0, wf = W_f/W_c0 and tf = T_f/T_c0 (a Rig gives
    its own); a run whose energy balance misses energy_target (beyond rounding) is run again at
    a tighter tolerance, at most twice (None: once at rtol 1e-8)."""

def roots_many(
    points: _Points,
    *,
    count: Optional[int] = None,
    floor: Optional[float] = None,
    errors: Literal["raise", "none"] = "raise",
) -> List[Optional[Roots]]:
    """``roots`` at every point, in parallel (RAYON_NUM_THREADS sets the threads); a list of
    Point/dict or a structured array with Point fields (missing: the CLI defaults)."""

def chart_many(
    points: _Points,
    *,
    x: _AxisSpec = ("omega", 0.1, 20.0, 200),
    y: _AxisSpec = ("psi", 0.0, 15.0, 150),
    abscissa: bool = False,
    errors: Literal["raise", "none"] = "raise",
) -> List[Optional[Chart]]:
    """``chart`` at every base point, in parallel."""
