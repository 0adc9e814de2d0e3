"""Atomic file writes: write a temporary file in the same directory, then ``os.replace`` it.

A reader (or a killed run) therefore sees either the old complete file or the new complete file, never a
partial one: ``os.replace`` is atomic on POSIX when source and target are on the same file system.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_path", "atomic_write_bytes", "atomic_write_text", "open_atomic"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it replaces ``path``, on error it is removed.

    ``suffix`` (default: the target's) matters for writers that pick the format from the extension.
    """
    from ditchsim.errors import InputError

    target = Path(path)
    if target.is_dir():
        raise InputError(f"{os.fspath(target)!r} is a directory: give a file name to write")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{os.fspath(target)!r}: cannot create its folder {os.fspath(target.parent)!r} "
                         f"({exc.strerror or exc})") from None
    sfx = target.suffix if suffix is None else suffix
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=sfx, dir=target.parent)
    # mkstemp makes the file private (0600); a user's output gets the usual permissions of a new file
    os.fchmod(fd, 0o666 & ~_umask())
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def open_atomic(path: str | os.PathLike[str], mode: str = "w",
                encoding: str | None = "utf-8") -> Iterator[IO]:
    """``open`` for writing that only replaces ``path`` when the block finishes without an exception."""
    with atomic_path(path) as tmp:
        kwargs = {} if "b" in mode else {"encoding": encoding, "newline": ""}
        with open(tmp, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with open_atomic(path, "w") as fh:
        fh.write(text)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with open_atomic(path, "wb") as fh:
        fh.write(data)


def save_figure(fig, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Lay out, save atomically (format from the suffix, default PNG) and close a Matplotlib figure."""
    import matplotlib.pyplot as plt

    target = Path(path)
    fig.tight_layout()
    fmt = target.suffix.lstrip(".").lower() or "png"
    formats = fig.canvas.get_supported_filetypes()
    if fmt not in formats:
        plt.close(fig)
        from ditchsim.errors import InputError

        raise InputError(f"{os.fspath(target)!r}: Matplotlib cannot write a {fmt!r} figure (use one of "
                         f"{', '.join(sorted(formats))})")
    with atomic_path(target, suffix=target.suffix or ".png") as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    plt.close(fig)
    return target
