"""Ctrl-C during a long computation: KeyboardInterrupt within a unit of work, the library's
budget cancelled (the call returns long before the work would have finished), and the module
usable afterwards."""

import _thread
import signal
import threading
import time

import pytest

import drillstab


@pytest.fixture(autouse=True)
def python_handles_ctrl_c():
    # Python turns SIGINT into KeyboardInterrupt only if SIGINT was not ignored when it
    # started, and interrupt_main does nothing otherwise; a background job of a
    # non-interactive shell (`nohup ... &`) starts with it ignored. Ctrl-C as a user at a
    # terminal has it: install Python's own handler for the test, then put back what was there.
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def interrupt_after(seconds):
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.start()
    return timer


@pytest.mark.parametrize(
    "call",
    [
        # a 2000 x 1500 chart takes minutes; a 10000 tau run at the typical point takes seconds
        lambda: drillstab.chart(x=("omega", 0.1, 20.0, 2000), y=("psi", 0.0, 15.0, 1500)),
        lambda: drillstab.simulate(
            n_blades=4, nu=0.1, kappa=0.01, c_axial=0.05, c_torsional=0.05, psi=10.0, omega=1.0,
            duration=20000.0, perturb=1e-3,
        ),
    ],
)
def test_ctrl_c_cancels_the_work(call):
    # the uninterrupted time of a small piece of the same work, to compare with
    start = time.perf_counter()
    drillstab.chart(x=("omega", 0.1, 20.0, 20), y=("psi", 0.0, 15.0, 15))
    small = time.perf_counter() - start
    timer = interrupt_after(0.3)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        call()
    waited = time.perf_counter() - start
    timer.cancel()
    # raised soon after the signal: the work stopped at its next check
    assert waited < 0.3 + 2.0 + 10 * small, waited
    # the package still works
    assert drillstab.roots(kappa=0.5, psi=2, omega=1).verdict in ("stable", "unstable")


@pytest.mark.parametrize(
    "call",
    [
        # Well A coupled: 120 map cells of about a second each; a wave run of 20000 s
        lambda rig: rig.map(rpm=(40.0, 120.0), wob=(35e3, 80e3), cells=(12, 10)),
        lambda rig: rig.simulate(seconds=20000.0),
        lambda rig: rig.critical(vary="wob", start=33e3, stop=80e3),
    ],
)
def test_ctrl_c_cancels_the_distributed_work(repo, call):
    rig = drillstab.Rig.from_toml(repo / "examples" / "well_a_distributed.toml")
    timer = interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        call(rig)
    timer.cancel()
    assert rig.waves()["torsional_fixed_top_hz"][0] > 0
