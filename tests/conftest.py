"""Shared test helpers."""

from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

VALIDATION = Path(__file__).resolve().parents[1] / "validation"


def read_validation_csv(name: str) -> dict[str, np.ndarray]:
    """Columns of a validation CSV (lines starting with # are the source header)."""
    lines = [ln for ln in (VALIDATION / name).read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return {h: data[:, i] for i, h in enumerate(header)}


@pytest.fixture
def fake(monkeypatch):
    """The run loop drives the solver's test double (FakeSimulation) instead of the real solver."""
    from ditchsim.sph import run as run_mod
    from tests.cli.test_run_loop import FakeSimulation

    FakeSimulation.fail_at = None
    FakeSimulation.memory_bytes = None
    monkeypatch.setattr(run_mod, "_simulation_class", lambda: FakeSimulation)
    return FakeSimulation


def run_cli(*args: str) -> tuple[int, str, str]:
    """``ditchsim ARGS`` in this process: (exit code, stdout, stderr)."""
    from ditchsim.cli import main

    out, err = io.StringIO(), io.StringIO()
    code = 0
    with redirect_stdout(out), redirect_stderr(err):
        try:
            main(list(args))
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()
