"""Speed of the Python package against Rust and the CLI.

    python crates/drillstab-py/bench.py [--cli PATH]

1. roots from Python (one call, the result object included) against the Rust call alone
   (drillstab._drillstab._bench_roots: the same function timed inside Rust), at three points.
2. A 200 x 150 chart (the issue's default) from Python against `drillstab chart` (process
   included). Use a CLI of the same profile as the wheel (release wheel: target/release).
3. roots_many on 10 000 points with RAYON_NUM_THREADS=1 and =2 (each in its own process, as
   rayon reads the variable once).
"""

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import drillstab
from drillstab import _drillstab

REPO = Path(__file__).resolve().parents[2]


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def bench_roots():
    print("1. roots: Python call (result object included) vs the Rust call timed in Rust;")
    print("   alternated, minimum of each (robust to other load on the machine)")
    for p in [
        drillstab.Point(),
        drillstab.Point(kappa=0.01, psi=0.5),
        drillstab.Point(nu=0.01, kappa=0.01, psi=10.0, omega=0.2),
    ]:
        n = 300 if p.nu >= 0.1 else 20
        drillstab.roots(p)  # warm up
        rust, py = [], []
        for _ in range(n):
            rust.append(_drillstab._bench_roots(p, 1))
            py.append(timed(lambda: drillstab.roots(p)))
        r, q = min(rust), min(py)
        print(f"   {p!r}\n      rust {r * 1e3:8.3f} ms   python {q * 1e3:8.3f} ms   ratio {q / r:.3f}"
              f"   (medians {statistics.median(rust) * 1e3:.3f} / {statistics.median(py) * 1e3:.3f} ms)")


def bench_chart(cli):
    print("2. chart 200 x 150 (omega 0.1..20, psi 0..15, whole system)")
    x, y = ("omega", 0.1, 20.0, 200), ("psi", 0.0, 15.0, 150)
    drillstab.chart(x=("omega", 0.1, 20.0, 8), y=("psi", 0.0, 15.0, 6))  # warm up the pool
    args = [str(cli), "chart", "--x", "omega:0.1:20:200", "--y", "psi:0:15:150", "--quiet"]
    subprocess.run(args, check=True)
    py, c = [], []
    for _ in range(7):
        py.append(timed(lambda: drillstab.chart(x=x, y=y)))
        c.append(timed(lambda: subprocess.run(args, check=True)))
    print(f"   python {min(py):.3f} s   cli {min(c):.3f} s ({cli})   ratio {min(py) / min(c):.3f}"
          f"   (medians {statistics.median(py):.3f} / {statistics.median(c):.3f} s)")


CHILD = """
import time, numpy as np, drillstab, os
rng = np.random.default_rng(1)
n = 10_000
pts = np.zeros(n, dtype=[("kappa", "f8"), ("psi", "f8"), ("omega", "f8")])
pts["kappa"] = rng.uniform(0.0, 1.0, n)
pts["psi"] = rng.uniform(0.0, 5.0, n)
pts["omega"] = rng.uniform(0.5, 8.0, n)
drillstab.roots_many(pts[:50])
t0, c0 = time.perf_counter(), os.times()
r = drillstab.roots_many(pts, count=4)
t1, c1 = time.perf_counter(), os.times()
cpu = (c1.user - c0.user) + (c1.system - c0.system)
print(f"{t1 - t0:.3f} {cpu:.3f} {sum(x.verdict == 'unstable' for x in r)}")
"""


def bench_many():
    print("3. roots_many on 10 000 points (kappa, psi, omega uniform); "
          f"load average before: {os.getloadavg()[0]:.2f}")
    out = {}
    for threads in (1, 2):
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        res = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
        wall, cpu, unstable = res.stdout.split()
        out[threads] = float(wall)
        print(f"   RAYON_NUM_THREADS={threads}: wall {float(wall):.2f} s, cpu {float(cpu):.2f} s "
              f"(cpu/wall {float(cpu) / float(wall):.2f}), {unstable} unstable")
    print(f"   speed-up 1 -> 2 threads: {out[1] / out[2]:.2f}x (machine has {os.cpu_count()} cores)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.environ.get("DRILLSTAB_CLI", REPO / "target" / "release" / "drillstab"))
    a = ap.parse_args()
    bench_roots()
    bench_chart(a.cli)
    bench_many()


if __name__ == "__main__":
    main()
