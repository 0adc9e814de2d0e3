"""Sweeps: many runs of one case over axes of its keys, on a Dask cluster (``ditchsim sweep``).

* :mod:`ditchsim.sweeps.spec` -- the SPEC file: base case, axes, design, metrics; validated before any run;
* :mod:`ditchsim.sweeps.metrics` -- what each run contributes to sweep.csv;
* :mod:`ditchsim.sweeps.cluster` -- the LocalCluster (127.0.0.1, one thread per worker) or a scheduler;
* :mod:`ditchsim.sweeps.runner` -- the points as Dask tasks, reuse and resume, sweep.csv.
"""

from ditchsim.sweeps.spec import Point, SweepSpec, build_points, bundled_sweeps, load_spec

__all__ = ["Point", "SweepSpec", "build_points", "bundled_sweeps", "load_spec"]
