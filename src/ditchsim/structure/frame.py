"""A 2D frame of co-rotational beams: nodes, elements, sections, notch factors, packed for the kernels."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ditchsim.errors import InputError
from ditchsim.structure import damage as dmg
from ditchsim.structure.beam_section import LayeredSection
from ditchsim.structure.elements import beam_corot2d as beam


@dataclass
class Frame:
    """Nodes (n, 2) [m], elements (n_el, 2) node indices, one section index per element, sections,
    optional notch factor per element (stress concentration C_sigma, default 1), named element groups."""

    nodes: np.ndarray
    elements: np.ndarray
    element_section: np.ndarray
    sections: list[LayeredSection]
    notch: np.ndarray | None = None
    groups: dict[str, np.ndarray] = field(default_factory=dict)
    rotary_scaling: bool = True
    erode_rotation: float = np.inf
    """[rad] an element whose local rotation exceeds this is eroded (distortion limit; inf: never)."""

    def __post_init__(self) -> None:
        self.nodes = np.ascontiguousarray(self.nodes, dtype=float).reshape(-1, 2)
        self.elements = np.ascontiguousarray(self.elements, dtype=np.int64).reshape(-1, 2)
        self.element_section = np.ascontiguousarray(self.element_section, dtype=np.int64).reshape(-1)
        if self.notch is None:
            self.notch = np.ones(len(self.elements))
        self.notch = np.ascontiguousarray(self.notch, dtype=float)
        d = self.nodes[self.elements[:, 1]] - self.nodes[self.elements[:, 0]]
        self.l0 = np.hypot(d[:, 0], d[:, 1])
        if np.any(self.l0 <= 0.0):
            raise InputError("frame.elements: an element has zero length (repeated node)")
        self.beta0 = np.arctan2(d[:, 1], d[:, 0])
        self._pack()

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.elements)

    def _pack(self) -> None:
        mats: list = []
        for sec in self.sections:
            for m in sec.materials:
                if m not in mats:
                    mats.append(m)
        self.materials = mats
        self.props = np.array([m.props_row() for m in mats])
        ns, npmax = len(self.sections), max(s.n_points for s in self.sections)
        self.n_points_max = npmax
        self.pz = np.zeros((ns, npmax))
        self.pw = np.zeros((ns, npmax))
        self.pmat = np.zeros((ns, npmax), dtype=np.int64)
        self.pply = np.zeros((ns, npmax), dtype=np.int64)
        self.pcos = np.ones((ns, npmax))
        self.psin = np.zeros((ns, npmax))
        self.pn = np.array([s.n_points for s in self.sections], dtype=np.int64)
        self.gas = np.array([s.shear_stiffness for s in self.sections])
        for k, s in enumerate(self.sections):
            n = s.n_points
            self.pz[k, :n], self.pw[k, :n] = s.z, s.weight
            self.pcos[k, :n], self.psin[k, :n] = s.cos, s.sin
            self.pply[k, :n] = s.ply_index
            self.pmat[k, :n] = [mats.index(s.materials[i]) for i in s.material_index]
        # lumped mass
        nn = self.n_nodes
        self.mass = np.zeros(3 * nn)
        omega = np.zeros(self.n_elements)
        stiff = np.array([s.stiffness() for s in self.sections], dtype=float).reshape(ns, 3)
        for e, (i, j) in enumerate(self.elements):
            sec = self.sections[self.element_section[e]]
            m, ir = beam.lumped_mass(sec.mass_per_length, sec.rotary_inertia, self.l0[e], self.rotary_scaling)
            for n in (i, j):
                self.mass[3 * n:3 * n + 2] += m
                self.mass[3 * n + 2] += ir
            EA, ES, EI = sec.stiffness()
            omega[e] = beam.max_frequency(beam.natural_stiffness(EA, ES, EI, sec.shear_stiffness, self.l0[e]),
                                          self.l0[e], m, ir)
        self.element_omega_max = omega
        self.section_stiffness = stiff
        """(EA, ES, EI) of each undamaged section, for the stiffness-proportional damping."""

    def stable_time_step(self) -> float:
        """Critical central-difference step 2 / omega_max over the elements (element eigenvalue bound)."""
        return float(2.0 / self.element_omega_max.max())

    def crack_band_limit(self) -> float:
        """The longest element [m] whose plies can still soften: the least 2 G_f Q11 / X^2 of the materials."""
        return float(min(dmg.snap_back_length(p) for p in self.props))

    def snap_back_check(self, key: str = "mesh element length", value: object = None) -> None:
        """Refuse elements longer than the crack-band limit of their materials (no softening possible), in one
        line naming ``key`` (the input that set the length) and its ``value`` (default: the longest element)."""
        lim = self.crack_band_limit()
        worst = float(self.l0.max())
        if worst >= lim:
            shown = f"{worst:g}" if value is None else repr(value)
            raise InputError(f"{key} = {shown} m is not below the crack-band limit {lim:g} m of the plies "
                             f"(2 G_f Q11 / X^2: a longer element cannot soften); allowed: an element length "
                             f"below {lim:g} m")

    def new_state(self) -> dict[str, np.ndarray]:
        ne, npmax = self.n_elements, self.n_points_max
        return {"hist": np.zeros((ne, npmax, dmg.N_HIST)), "eroded": np.zeros(ne),
                "points": np.zeros((ne, npmax, 8)), "e_el": np.zeros(ne), "resultants": np.zeros((ne, 3))}

    def internal_forces(self, u: np.ndarray, state: dict[str, np.ndarray], f_int: np.ndarray) -> None:
        """Fill ``f_int`` for displacements ``u`` (3 n_nodes) and update ``state`` (damage, points)."""
        beam.internal_forces(self.nodes, u, self.elements, self.l0, self.beta0, self.element_section,
                             self.pz, self.pw, self.pmat, self.pcos, self.psin, self.pn, self.gas, self.props,
                             state["hist"], self.notch, self.l0, state["eroded"], f_int, state["points"],
                             state["e_el"], state["resultants"], float(self.erode_rotation))

    def attached_elements(self, eroded: np.ndarray, anchor_nodes: np.ndarray) -> np.ndarray:
        """Boolean mask of the elements that are not eroded and still joined, through other non-eroded
        elements, to one of ``anchor_nodes`` (the supports). Parts cut loose by erosion are debris: they
        keep their mass and motion but, being away from the structure, collect no more of its loads."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        alive = np.asarray(eroded) < 0.5
        conn = self.elements[alive]
        n = self.n_nodes
        graph = coo_matrix((np.ones(len(conn)), (conn[:, 0], conn[:, 1])), shape=(n, n))
        _, label = connected_components(graph, directed=False)
        keep = np.isin(label, label[np.asarray(anchor_nodes, np.int64)])
        return alive & keep[self.elements[:, 0]]

    def viscous_forces(self, u: np.ndarray, v: np.ndarray, state: dict[str, np.ndarray], beta: float,
                       f_visc: np.ndarray) -> None:
        """Stiffness-proportional damping forces beta K(u) v of the non-eroded elements into ``f_visc``."""
        beam.viscous_forces(self.nodes, u, v, self.elements, self.l0, self.element_section,
                            self.section_stiffness, self.gas, state["eroded"], float(beta), f_visc)

    def current_positions(self, u: np.ndarray) -> np.ndarray:
        return self.nodes + u.reshape(-1, 3)[:, :2]
