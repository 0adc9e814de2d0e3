"""The c0 rule's bias measured with the force noise averaged out, which the C_alpha verdicts count
(:mod:`ditchsim.reproduce.studies.calpha`).

One run's force rings by 20-40 % rms, and a change of c0 shifts that ringing: the change between one pair of
runs at two sound speeds (the reproduction's sound-speed check) scatters by 15-30 %, far more than the few
per cent it is meant to measure. ``validation/c0_seeds.py`` runs the same seeds (start positions moved by up
to 0.05 dx) of the 30 deg plate and wedge at c0 factors 10, 20 and 40, and fits the incompressible limit of
the seeds' means two ways, C_inf + a M and C_inf + b M^2 (M = 1 / factor). The rule's bias is its factor's
distance from that limit, (C(M_rule) - C_inf) / C_inf, both bodies together.

``c0_bias.json`` (beside this module) keeps one such measurement per particle spacing, written by
``validation/c0_seeds.py --record``; :func:`seeded_bias` gives the one nearest a spacing among those measured
at that spacing or a coarser one (within :data:`DX_TOLERANCE`: the bias grows on a coarser lattice, -2.8 %
at dx = 0.01 m against -10.5 % at 0.015 m, so a finer measurement would understate it), under the model that
gives the larger bias (root mean square of value and standard error): the conservative of the two fits.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from ditchsim.io.atomic import atomic_write_text

__all__ = ["DX_TOLERANCE", "FILE", "MODELS", "SeededBias", "load", "merge", "seeded_bias"]

FILE = Path(__file__).with_name("c0_bias.json")
#: the fits of the limit, by their key in the file
MODELS = {"M": "C_inf + a M", "M2": "C_inf + b M^2"}
#: a measurement applies to spacings up to this factor above its own
DX_TOLERANCE = 1.1


@dataclass(frozen=True)
class SeededBias:
    """The rule's relative bias of the force, measured at spacing ``dx`` [m] under ``model`` (a key of
    :data:`MODELS`), signed, with its standard error; ``other`` is the other model's (bias, standard error)."""

    dx: float
    bias: float
    stderr: float
    model: str
    other: tuple[float, float]
    seeds: str  # what was run, e.g. '8 seeds of plate30, 6 of wedge30'
    made: str  # when, by which command and code

    @property
    def rms(self) -> float:
        """sqrt(bias^2 + standard error^2): what the budget counts, and what picks the model."""
        return math.hypot(self.bias, self.stderr)

    def describe(self) -> str:
        """One sentence: the value, both models, where and how it was measured."""
        other = next(k for k in MODELS if k != self.model)
        return (f"{100 * self.bias:+.1f} +- {100 * self.stderr:.1f} % ({MODELS[self.model]}; "
                f"{MODELS[other]}: {100 * self.other[0]:+.1f} +- {100 * self.other[1]:.1f} %), measured at dx = "
                f"{self.dx:g} m with {self.seeds} ({self.made})")


def load(path: Path | None = None) -> list[dict]:
    """The measurements of ``path`` (default :data:`FILE`; empty when it is missing)."""
    path = FILE if path is None else path
    if not path.is_file():
        return []
    return list(json.loads(path.read_text())["measurements"])


def _usable(entry: dict) -> bool:
    comb = entry.get("combined", {})
    return all(k in comb and all(math.isfinite(float(v)) for v in comb[k]) for k in MODELS)


def seeded_bias(dx: float, path: Path | None = None) -> SeededBias | None:
    """The measurement nearest ``dx`` (in log spacing) of those made at ``dx`` / DX_TOLERANCE or coarser, or
    None when there is none."""
    entries = [e for e in load(path) if _usable(e) and float(e["dx"]) * DX_TOLERANCE >= dx]
    if not entries:
        return None
    e = min(entries, key=lambda e: abs(math.log(float(e["dx"]) / dx)))
    comb = {k: (float(e["combined"][k][0]), float(e["combined"][k][1])) for k in MODELS}
    model = max(MODELS, key=lambda k: math.hypot(*comb[k]))
    other = next(k for k in MODELS if k != model)
    seeds = ", ".join(f"{b['seeds']} seeds of {name}" for name, b in e["bodies"].items())
    return SeededBias(float(e["dx"]), *comb[model], model, comb[other], seeds,
                      f"{e['date']}, `{e['command']}`, ditchsim {e['code']}")


def merge(entry: dict, path: Path | None = None) -> None:
    """Write ``entry`` into ``path`` (default :data:`FILE`), in place of a measurement at the same spacing
    (atomically)."""
    path = FILE if path is None else path
    kept = [e for e in load(path) if not math.isclose(float(e["dx"]), float(entry["dx"]))]
    items = sorted([*kept, entry], key=lambda e: float(e["dx"]))
    atomic_write_text(path, json.dumps({"measurements": items}, indent=1, sort_keys=True) + "\n")
