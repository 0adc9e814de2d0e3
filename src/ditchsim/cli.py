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
    rich_markup_mode=None,  # help text is plain: its units in brackets, [m] or [m/s], are not Rich markup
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


def _short_helps(t: typer.Typer) -> None:
    """A command's line in its group's list is its docstring's first paragraph: click would cut it at the first
    full stop, which in "(Eq. 14)" is not the end of a sentence."""
    for info in t.registered_commands:
        doc = info.help or (info.callback.__doc__ if info.callback else None)
        if info.short_help is None and doc:
            info.short_help = " ".join(doc.strip().split("\n\n")[0].split())
    for group in t.registered_groups:
        if group.typer_instance is not None:
            _short_helps(group.typer_instance)


_short_helps(app)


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
    except (typer.Abort, KeyboardInterrupt) as exc:
        if isinstance(exc.__cause__, EOFError):  # click reports an EOFError as an abort: a file ended early
            print(f"ditchsim: error: a file or the input ended early ({exc.__cause__ or 'EOFError'})",
                  file=sys.stderr)
            raise SystemExit(2) from None
        print(_INTERRUPTED, file=sys.stderr)
        raise SystemExit(130) from None
    except OSError as exc:  # a path the user gave that cannot be written or read (a file in the way, a folder)
        where = f"{exc.filename!r}: " if exc.filename else ""
        print(f"ditchsim: error: {where}{exc.strerror or exc}", file=sys.stderr)
        raise SystemExit(2) from None
    except Exception as exc:
        # usage errors of the (vendored) click under Typer: unknown command or option, bad option value
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            message = exc.format_message()
            if type(exc).__name__ == "NoArgsIsHelpError":  # no arguments: its message is the help, as asked
                print(message)
                raise SystemExit(0) from None
            print(f"ditchsim: error: {message}", file=sys.stderr)
            raise SystemExit(2) from None
        raise
    if rc == 130:  # Typer turns Ctrl-C (KeyboardInterrupt) into exit code 130
        print(_INTERRUPTED, file=sys.stderr)
    if isinstance(rc, int) and rc != 0:
        raise SystemExit(rc)


if __name__ == "__main__":
    main()
