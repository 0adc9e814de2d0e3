"""Particle snapshots for ParaView: one VTU file per time (particles as VTK vertex cells) and a ``.pvd``
collection that lists them with their times, both written atomically.

Fields (point data): ``velocity`` (3-vector, z = 0), ``pressure`` [Pa], ``density`` [kg/m^3] and ``kind``
(0 fluid, 1 wall, 2 body); any other (N,) or (N, 2) array given is written too. Positions are padded to 3D
(z = 0) because VTK points are 3D.

Points and real fields are written in single precision (VTK Float32, as DualSPHysics writes its VTK
files): seven significant digits, a micrometre on a 10 m tank, for pictures and post-processing; the
quantitative outputs are the CSV tables. It halves what meshio's XML writer holds while it encodes a field
(the largest array, copied, compressed and base64-encoded at once: about five times its size).

A large snapshot is written in pieces: the VTU format lets one file hold several ``<Piece>`` elements, each
with its own points and cells, which readers join in order (ParaView, VTK, ``meshio.read``). meshio encodes
each piece into a temporary file; its ``<Piece>`` element is copied into the snapshot, so that what the writer
holds at once grows with the piece (:data:`PIECE_PARTICLES`), not with the run. One piece gives the file that
meshio writes, byte for byte.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np

from ditchsim.io.atomic import atomic_path, atomic_write_text

__all__ = ["PIECE_PARTICLES", "PvdSeries", "read_pvd", "read_vtu", "write_vtu"]

#: particles per piece of a snapshot (:func:`write_vtu`): meshio then holds about 3 MB while it encodes one
PIECE_PARTICLES = 1 << 15
#: how far into a piece file its <Piece> element starts, and from its end where it ends, at most [bytes]
_FRAME = 1 << 16


def _pad3(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=np.float32)
    if a.ndim == 2 and a.shape[1] == 2:
        return np.column_stack([a, np.zeros(a.shape[0], dtype=np.float32)])
    return a


def write_vtu(path: str | os.PathLike[str],
              fields: Mapping[str, np.ndarray] | Iterable[Mapping[str, np.ndarray]]) -> None:
    """Write particles as a VTU unstructured grid of vertex cells, atomically.

    ``fields`` must hold ``position`` (N, 2) or (N, 3); every other entry of length N becomes point data. Or
    an iterable of such pieces (the same fields in each; module docstring), taken one at a time.
    """
    pieces = [fields] if isinstance(fields, Mapping) else fields
    target = Path(path)
    with atomic_path(target, suffix=".vtu") as tmp, open(tmp, "wb") as out:
        tail = None
        for k, piece in enumerate(pieces):
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.piece.", suffix=".vtu", dir=target.parent)
            os.close(fd)
            try:
                meshio.write(name, _mesh(piece), file_format="vtu", binary=True)
                tail = _copy_piece(Path(name), out, k == 0)
            finally:
                Path(name).unlink(missing_ok=True)
        if tail is None:
            raise ValueError(f"{target}: a snapshot needs at least one piece")
        out.write(tail)


def _copy_piece(path: Path, out, first: bool) -> bytes:
    """Copy the ``<Piece>`` element of the VTU file ``path`` to ``out`` (with the file's head before it, for the
    first piece); return the file's tail after it."""
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(min(size, _FRAME))
        start = head.find(b"<Piece")
        fh.seek(max(size - _FRAME, 0))
        end_block = fh.read()
        at = end_block.rfind(b"</Piece>")
        if start < 0 or at < 0:
            raise ValueError(f"{path}: meshio wrote no <Piece> element")
        end = max(size - _FRAME, 0) + at + len(b"</Piece>")
        out.write(head[:start] if first else b"\n")
        fh.seek(start)
        remaining = end - start
        while remaining > 0:
            chunk = fh.read(min(remaining, 1 << 22))
            out.write(chunk)
            remaining -= len(chunk)
        return end_block[at + len(b"</Piece>"):]


def _mesh(fields: Mapping[str, np.ndarray]) -> meshio.Mesh:
    """One piece's particles as a meshio mesh of vertex cells, in single precision."""
    pos = _pad3(fields["position"])
    n = pos.shape[0]
    point_data = {}
    for name, arr in fields.items():
        if name == "position":
            continue
        a = np.asarray(arr)
        if a.shape[0] != n:
            raise ValueError(f"snapshot field {name!r} has {a.shape[0]} values for {n} particles")
        # asarray, not astype: a field already of the written type is not copied (a snapshot's peak memory)
        point_data[name] = _pad3(a) if a.ndim == 2 else np.asarray(a, dtype=np.int32 if a.dtype.kind in "iub"
                                                                   else np.float32)
    # 32-bit connectivity while it can hold the count: meshio builds the offsets in the same type
    cells = [("vertex", np.arange(n, dtype=np.int32 if n < 2**31 else np.int64).reshape(-1, 1))]
    return meshio.Mesh(pos, cells, point_data=point_data)


def read_vtu(path: str | os.PathLike[str]) -> meshio.Mesh:
    """Read a snapshot back (a :class:`meshio.Mesh`), its pieces joined.

    meshio (5.3) joins the pieces' points and point data but keeps only the last piece's cells (its issue
    nschloe/meshio#1444, open); a snapshot has one vertex cell per point by construction (:func:`write_vtu`),
    so they are given back here."""
    mesh = meshio.read(path, file_format="vtu")
    n = len(mesh.points)
    if all(c.type == "vertex" for c in mesh.cells) and sum(len(c.data) for c in mesh.cells) != n:
        mesh.cells = [meshio.CellBlock("vertex", np.arange(n).reshape(-1, 1))]
    return mesh


@dataclass
class PvdSeries:
    """A ParaView collection file listing (time, VTU file) pairs; rewritten atomically on every add.

    File names are stored relative to the ``.pvd`` file's directory, so the run directory can be moved.
    """

    path: Path
    entries: list[tuple[float, str]] = field(default_factory=list)

    def add(self, time: float, vtu_path: str | os.PathLike[str]) -> None:
        """Record a snapshot written at ``time`` [s] and rewrite the collection file."""
        rel = os.path.relpath(vtu_path, self.path.parent)
        self.entries = [e for e in self.entries if e[1] != rel]
        self.entries.append((float(time), rel))
        self.write()

    def write(self) -> None:
        """Write the collection file atomically."""
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        for t, f in self.entries:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part="0", file=f)
        ET.indent(root)
        atomic_write_text(self.path, '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n")


def read_pvd(path: str | os.PathLike[str]) -> list[tuple[float, Path]]:
    """(time [s], absolute VTU path) pairs of a ``.pvd`` collection, in file order."""
    p = Path(path)
    root = ET.parse(p).getroot()
    return [(float(d.get("timestep", "nan")), p.parent / d.get("file", ""))
            for d in root.iter("DataSet")]
