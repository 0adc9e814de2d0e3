"""Errors that reach the user as one line and exit code 2 (see :func:`ditchsim.cli.main`)."""

from __future__ import annotations

import math


class InputError(ValueError):
    """Bad user input: the message names the key or option, the value and what is allowed.

    The message is kept to one line: a newline or other unprintable character that reaches it (from a key
    or a value the user typed) is written as its escape, ``\\n``.
    """

    def __init__(self, message: object = "") -> None:
        text = str(message)
        if not text.isprintable():
            text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
        super().__init__(text)


class SimulationError(RuntimeError):
    """A run that blew up (NaN, density out of bounds, lost particles); the message is the diagnostic."""


def check_range(name: str, value: float, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Return ``value`` as float, or raise :class:`InputError` naming ``name``, the value and the range.

    A bound of None leaves that side open-ended, but the value must still be finite: NaN and +-inf are
    always refused (every physical input is a finite number). ``lo_open``/``hi_open`` exclude the bound itself.
    """
    try:
        v = float(value)
    except OverflowError:  # an int too large for a float
        v = math.inf
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r} is not a number") from None
    u = f" {unit}" if unit else ""
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    allowed = f"{'(' if lo_open or lo is None else '['}{lo_s}, {hi_s}{')' if hi_open or hi is None else ']'}{u}"
    if isinstance(value, str):
        shown = repr(value)
    elif isinstance(value, int) and not math.isfinite(v):  # not the hundreds of digits of a huge int
        shown = f"{'-' if value < 0 else ''}~1e{int(abs(value).bit_length() * math.log10(2))}"
    else:
        shown = repr(int(value) if isinstance(value, int) else v)  # np.float64(2.0) as 2.0
    if not math.isfinite(v):
        why = "is too large for a float" if isinstance(value, int) else "is not finite"
        raise InputError(f"{name} = {shown}{u} {why}; allowed: a finite number in {allowed}")
    bad = False
    if lo is not None:
        bad |= v <= lo if lo_open else v < lo
    if hi is not None:
        bad |= v >= hi if hi_open else v > hi
    if bad:
        raise InputError(f"{name} = {shown}{u} is outside the allowed range {allowed}")
    return v
