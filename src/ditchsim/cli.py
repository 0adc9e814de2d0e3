"""The ``ditchsim`` command line.

Each layer registers its own commands: :mod:`ditchsim.theory.cli` (``ditchsim theory ...``),
:mod:`ditchsim.sph.cli` (``run``, ``cases``), :mod:`ditchsim.structure.cli` (``structure``).
Bad input raises :class:`ditchsim.errors.InputError`; :func:`main` turns it into one line on stderr
and exit code 2, never a traceback.
"""

from __future__ import annotations

import sys

import typer

from ditchsim.errors import InputError, SimulationError

app = typer.Typer(
    name="ditchsim",
    help="Analysis and simulation of aircraft ditching (theory, SPH water, composite structure).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from ditchsim import __version__

        typer.echo(f"ditchsim {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """Analysis and simulation of aircraft ditching (theory, SPH water, composite structure)."""


def _register() -> None:
    from ditchsim.post import envelope_cli
    from ditchsim.reproduce import cli as reproduce_cli
    from ditchsim.sph import cli as sph_cli
    from ditchsim.structure import cli as structure_cli
    from ditchsim.sweeps import cli as sweep_cli
    from ditchsim.theory import cli as theory_cli

    theory_cli.register(app)
    sph_cli.register(app)
    structure_cli.register(app)
    reproduce_cli.register(app)
    sweep_cli.register(app)
    envelope_cli.register(app)


_register()


def _pydantic_line(exc: Exception) -> str:
    """One line from a pydantic ValidationError: the key path, the value and what is allowed."""
    errs = exc.errors()  # type: ignore[attr-defined]
    parts = []
    for e in errs[:3]:
        loc = ".".join(str(p) for p in e.get("loc", ()))
        msg = e.get("msg", "invalid")
        if e.get("type") == "extra_forbidden":
            msg = "unknown key"
        inp = e.get("input")
        shown = "" if isinstance(inp, dict) or e.get("type") == "missing" else f" = {inp!r}"
        parts.append(f"{loc}{shown}: {msg}")
    more = f" (and {len(errs) - 3} more)" if len(errs) > 3 else ""
    return "; ".join(parts) + more


_INTERRUPTED = "ditchsim: interrupted (Ctrl-C); the same command continues from the checkpoints"


def main(argv: list[str] | None = None) -> None:
    """Entry point of the console script: one-line errors with exit code 2 for bad input."""
    from pydantic import ValidationError

    try:
        rc = app(args=argv, standalone_mode=False)  # a command's typer.Exit(n) comes back as n
    except InputError as exc:
        print(f"ditchsim: error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    except ValidationError as exc:
        print(f"ditchsim: error: {_pydantic_line(exc)}", file=sys.stderr)
        raise SystemExit(2) from None
    except SimulationError as exc:
        print(f"ditchsim: run stopped: {exc}", file=sys.stderr)
        raise SystemExit(3) from None
    except typer.Exit as exc:
        raise SystemExit(exc.exit_code) from None
    except (typer.Abort, KeyboardInterrupt):
        print(_INTERRUPTED, file=sys.stderr)
        raise SystemExit(130) from None
    except Exception as exc:
        # usage errors of the (vendored) click under Typer: unknown command or option, bad option value
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            print(f"ditchsim: error: {exc.format_message()}", file=sys.stderr)
            raise SystemExit(2) from None
        raise
    if rc == 130:  # Typer turns Ctrl-C (KeyboardInterrupt) into exit code 130
        print(_INTERRUPTED, file=sys.stderr)
    if isinstance(rc, int) and rc != 0:
        raise SystemExit(rc)


if __name__ == "__main__":
    main()
