"""ditchsim: analysis and simulation of aircraft ditching.

Three layers answer three questions from one case file:

* :mod:`ditchsim.theory` -- closed-form water-impact theory (von Karman, Wagner, the modified von Karman
  theory of Kamoulakos' flaperon paper, Logvinovich), vectorised over NumPy arrays.
* :mod:`ditchsim.sph` -- a weakly-compressible 2D SPH solver for bodies entering calm water.
* :mod:`ditchsim.structure` -- composite laminates, ply damage and an explicit finite-element section model.

SI units everywhere; angles in degrees in case files and on the command line, radians inside.

From Python (:mod:`ditchsim.api`): ``ditchsim.run(case, out, set={...})``, ``ditchsim.load_run(dir)`` and
``ditchsim.sweep(spec, client=None)``; see docs/api.md.
"""

from ditchsim import _threads

_threads.configure()  # Numba's threading layer and OMP_WAIT_POLICY, before any kernel runs (module _threads)

__version__ = "0.1.0"

__all__ = ["__version__", "load_run", "run", "sweep"]


def __getattr__(name: str):
    """``ditchsim.run``, ``ditchsim.load_run``, ``ditchsim.sweep``: loaded on first use (``import ditchsim``
    stays light)."""
    if name in ("run", "load_run", "sweep"):
        from ditchsim import api

        return getattr(api, name)
    raise AttributeError(f"module 'ditchsim' has no attribute {name!r}")
