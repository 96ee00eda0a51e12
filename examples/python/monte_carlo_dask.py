"""Probability of linear instability per RPM x WOB cell of the RGD oil-well rig, when the
rock strength and the damping are uncertain: a Monte Carlo over rigs, mapped over chunks with
dask.bag.

    pip install ./crates/drillstab-py dask matplotlib
    python examples/python/monte_carlo_dask.py [--samples 200] [--chunks 8] [--out mc.png]

Uncertain inputs (independent, log-normal, medians = the values of examples/rgd_oil_well.toml):

- intrinsic specific energy s of the rock (median 60 MPa, 25 % spread): it sets the cutting
  stiffness zeta s a N, hence kappa = k_A/(k_A + zeta s a N) and nu = omega_T/omega_A;
- axial and torsional damping ratios c_A, c_T (median 0.05, 40 % spread each).

Each sample is one rig map (drillstab.Rig.map, whole-system verdict per cell); the RPM and WOB
axes are the same for every sample (the contact strength, hence W_f, is held fixed), so the
cells line up and the probability of a cell is (unstable samples)/(determined samples).

The local scheduler is used by default (threads are enough: drillstab releases the GIL and
runs in parallel inside). The same code runs unchanged on a Dask cluster:

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")   # then call monte_carlo(...) as below
"""

import argparse
from pathlib import Path

import dask
import dask.bag as db
import numpy as np

import drillstab

RIG = Path(__file__).resolve().parents[1] / "rgd_oil_well.toml"
RPM, WOB, CELLS = (20.0, 200.0), (0.0, 150e3), (48, 36)


def sample_rigs(base, n, seed):
    """n rig dicts with uncertain s, c_A, c_T (log-normal around the base values)."""
    rng = np.random.default_rng(seed)
    rigs = []
    for _ in range(n):
        d = {k: dict(v) for k, v in base.items()}
        d["rock"]["intrinsic_specific_energy_pa"] *= rng.lognormal(0.0, 0.25)
        d["damping"]["axial_ratio"] *= rng.lognormal(0.0, 0.40)
        d["damping"]["torsional_ratio"] *= rng.lognormal(0.0, 0.40)
        rigs.append(d)
    return rigs


def run_chunk(chunk):
    """(unstable counts, determined counts) per cell over the rigs of one chunk."""
    seed, n, base = chunk
    unstable = np.zeros(CELLS[::-1], dtype=np.int64)
    determined = np.zeros(CELLS[::-1], dtype=np.int64)
    for d in sample_rigs(base, n, seed):
        m = drillstab.Rig.from_dict(d).map(rpm=RPM, wob=WOB, cells=CELLS)
        v = m.verdict
        unstable += v == "unstable"
        determined += v != "undetermined"
    return unstable, determined


def add(a, b):
    return a[0] + b[0], a[1] + b[1]


def monte_carlo(samples, chunks, seed=2026):
    base = drillstab.Rig.from_toml(RIG).to_dict()
    per = -(-samples // chunks)
    work = [(seed + k, min(per, samples - k * per), base) for k in range(chunks) if samples > k * per]
    bag = db.from_sequence(work, npartitions=len(work)).map(run_chunk)
    unstable, determined = bag.fold(add).compute()
    return unstable / np.maximum(determined, 1), determined


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--chunks", type=int, default=8)
    ap.add_argument("--out", default="monte_carlo_rgd.png")
    ap.add_argument("--scheduler", default="threads", help="threads, processes or synchronous")
    a = ap.parse_args()
    with dask.config.set(scheduler=a.scheduler):
        prob, determined = monte_carlo(a.samples, a.chunks)
    rig = drillstab.Rig.from_toml(RIG)
    nominal = rig.map(rpm=RPM, wob=WOB, cells=CELLS)
    op = nominal.operating_point
    print(f"{a.samples} samples; cells never determined: {int((determined == 0).sum())}")
    print(f"operating point {op['rpm']:.0f} RPM, {op['weight_on_bit_kn']:.0f} kN: nominal {op['verdict']}, "
          f"P(unstable) in its cell = {prob[np.abs(nominal.y - op['weight_on_bit_kn']).argmin(), np.abs(nominal.x - op['rpm']).argmin()]:.2f}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    mesh = ax.pcolormesh(nominal.x, nominal.y, prob, cmap="RdYlGn_r", vmin=0, vmax=1, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="P(linearly unstable)")
    for c in nominal.curves:
        style = "-" if c["mode"] == "torsional" else ":"
        ax.plot(c["x"], c["y"], style, color="k", lw=1.2)
    ax.plot([op["rpm"]], [op["weight_on_bit_kn"]], "o", color="white", mec="k", ms=8, label="operating point")
    ax.set_xlim(*RPM)
    ax.set_ylim(nominal.y[0], nominal.y[-1])
    ax.set_xlabel("rotary speed (RPM)")
    ax.set_ylabel("weight on bit (kN)")
    ax.set_title(
        f"RGD oil well: P(unstable) over {a.samples} rigs (s ±25 %, c_A, c_T ±40 %)\n"
        "black: nominal boundaries (solid torsional = stick-slip, dotted axial = bit bounce)",
        fontsize=10,
    )
    ax.legend(loc="upper right")
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
