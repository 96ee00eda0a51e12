"""Shared helpers: the repository, and the `drillstab` command line as the independent truth.

The CLI binary is found, in order, at $DRILLSTAB_CLI, or built with `cargo build -p drillstab-cli`
in the repository (a no-op when it is fresh) and taken from $CARGO_TARGET_DIR or <repo>/target.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


def _find_cli():
    env = os.environ.get("DRILLSTAB_CLI")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if shutil.which("cargo") and (REPO / "Cargo.toml").exists():
        subprocess.run(
            ["cargo", "build", "-q", "-p", "drillstab-cli"], cwd=REPO, check=True
        )
        return target / "debug" / "drillstab"
    for profile in ("debug", "release"):
        if (target / profile / "drillstab").exists():
            return target / profile / "drillstab"
    raise RuntimeError(
        "the drillstab CLI is needed as the reference: set DRILLSTAB_CLI or install cargo"
    )


_CLI = None


def cli_path():
    global _CLI
    if _CLI is None:
        _CLI = _find_cli()
    return _CLI


def run_cli(*args):
    """Run the CLI; returns the CompletedProcess (text)."""
    return subprocess.run(
        [str(cli_path()), *map(str, args)], capture_output=True, text=True
    )


def cli_json(*args):
    out = run_cli(*args)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def cli_error(*args):
    """The CLI's one-line error message, without the `error: ` prefix."""
    out = run_cli(*args)
    assert out.returncode == 2, (args, out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("error: ")
    return lines[0][len("error: ") :]


def point_flags(p):
    """CLI flags of a drillstab.Point."""
    return [
        "--blades", p.n_blades, "--nu", repr(p.nu), "--kappa", repr(p.kappa),
        "--ca", repr(p.c_axial), "--ct", repr(p.c_torsional), "--psi", repr(p.psi),
        "--omega", repr(p.omega),
    ]


@pytest.fixture
def repo():
    return REPO
