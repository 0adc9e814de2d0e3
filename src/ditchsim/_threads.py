"""Numba's threading layer: the fastest safe one by default, chosen before any parallel kernel runs.

On the 2-core machines of this project the ``omp`` layer (GNU OpenMP) with ``OMP_WAIT_POLICY=PASSIVE``
ran the SPH step 15 % faster than ``workqueue`` (issue 9, item 5). PASSIVE matters: GNU OpenMP's default
spin-waiting burns the cores between the many short parallel loops of a step, and on a shared machine it
slows every other process. So, at ``import ditchsim`` (before Numba loads libgomp, which reads its
environment once, when it is loaded):

* ``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` (a value the user set is kept);
* Numba's threading-layer priority defaults to omp, then workqueue (then tbb, which Numba requires in the
  list; it is never reached since workqueue always loads). A user's ``NUMBA_THREADING_LAYER`` (an explicit
  layer) or ``NUMBA_THREADING_LAYER_PRIORITY`` still wins.

The layer changes no result: every kernel writes only its own particle's entries, or (the 3D pair passes) to
particles that no other thread writes to at the same time in an order fixed by the state, and every reduction
is serial, and Numba's on-disk cache (``cache=True``) does not depend on the layer (tests/test_threading.py).
GNU OpenMP is not fork-safe: a process that has run a parallel kernel must not fork (without exec) a child
that runs one too; ditchsim never does (its subprocesses exec a fresh interpreter).
"""

from __future__ import annotations

import os
import sys

PRIORITY = ("omp", "workqueue", "tbb")
_PRIORITY_ENV = "NUMBA_THREADING_LAYER_PRIORITY"
_NAMES = ("OMP_WAIT_POLICY", _PRIORITY_ENV)
# the user's own values (None: unset) before configure(), for peers run from a benchmark: a peer code gets
# the environment it was given, not ditchsim's defaults
USER_ENV: dict[str, str | None] = {k: os.environ.get(k) for k in _NAMES}


def user_environ() -> dict[str, str]:
    """``os.environ`` without the defaults :func:`configure` added (for running another program)."""
    env = dict(os.environ)
    for k, v in USER_ENV.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    return env


def configure() -> None:
    """Set the defaults above in ``os.environ`` (and in ``numba.config`` if Numba is already imported)."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault(_PRIORITY_ENV, " ".join(PRIORITY))
    config = getattr(sys.modules.get("numba"), "config", None)
    if config is not None:  # imported before ditchsim: its config was read from the old environment
        config.THREADING_LAYER_PRIORITY = os.environ[_PRIORITY_ENV].split()


def layer_in_use() -> str:
    """The threading layer Numba loaded ('omp', 'workqueue', 'tbb'), or 'not loaded yet' before the first
    parallel kernel ran; with the explicit request, if any, for benchmark headers."""
    import numba

    try:
        layer = numba.threading_layer()
    except ValueError:
        layer = "not loaded yet"
    asked = os.environ.get("NUMBA_THREADING_LAYER")
    wait = os.environ.get("OMP_WAIT_POLICY", "")
    extra = f", OMP_WAIT_POLICY={wait}" if layer == "omp" and wait else ""
    return f"{layer}{extra}" + (f" (NUMBA_THREADING_LAYER={asked})" if asked else "")
