"""Set-up of a LocalCluster worker process (a Dask preload, run in the worker before any task).

Ctrl-C in a terminal sends SIGINT to the whole process group: to ``ditchsim sweep`` and to its worker
processes alike. The command handles it (it writes sweep.csv and closes the cluster, which stops the
workers); a worker that took the signal itself would die printing a traceback. So the workers ignore it.
"""

from __future__ import annotations

import signal


def dask_setup(worker) -> None:  # the name Dask looks for in a preload module
    """Ignore SIGINT in this worker process: the command that started the cluster stops it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
