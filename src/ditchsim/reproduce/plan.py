"""What ``ditchsim reproduce`` runs: the studies of the paper's Sections IV-VI and IX-X, the bundled cases each one
needs, and the resolutions of ``--quick`` and ``--full``.

Every run is an ordinary bundled case (``ditchsim cases``), at most with a few overrides of its physical
parameters (angle, speeds) and the particle spacing of the mode; its ``command`` reruns it alone. No
numerical parameter is ever overridden per case: kernel, h/dx, CFL, viscosity, diffusion and the c0 rule
come from the bundled files, which share one ``[numerics]`` table (a test keeps them equal).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MODES", "STUDIES", "Mode", "RunSpec", "Study", "TABLE2", "runs_for", "study_names"]


@dataclass(frozen=True)
class Mode:
    """Resolution, domain and angle set of one reproduction mode."""

    name: str
    dx: float  # m, particle spacing of every study run
    ladder: tuple[float, ...]  # m, spacings of the resolution study (coarse to fine, ratio 2)
    angles: tuple[float, ...]  # deg, plate angles of the C_alpha study
    domain: tuple[str, ...] = ()  # overrides of the water depth and tank clearance, the same for every run
    domain_tag: str = ""  # in the run directory names
    big_domain: tuple[str, ...] = ()  # the larger domain of the confinement check
    big_tag: str = ""
    ladder_cases: tuple[str, ...] = ()  # keys of LADDER_CASES refined down the ladder (all when empty)
    dx_given: bool = False  # dx came from `reproduce --dx`: the 3D study's runs take it too
    c0_pair: bool = True  # the bias checks include the sound-speed pair (2 x c0)
    # the vertical entries of plates and wedges at angles below shallow_below [deg] run in this domain (and
    # check it in shallow_big): their c0, faster, brings the echo back sooner (none when empty)
    shallow_below: float = 0.0
    shallow_domain: tuple[str, ...] = ()
    shallow_tag: str = ""
    shallow_big_domain: tuple[str, ...] = ()
    shallow_big_tag: str = ""

    def domain_of(self, angle: float | None = None, big: bool = False) -> tuple[tuple[str, ...], str]:
        """(overrides, tag) of the domain of a run: a vertical entry of a plate or wedge at ``angle`` [deg]
        (None: any other run), in the confinement check's larger domain when ``big``."""
        if angle is not None and angle < self.shallow_below:
            return (self.shallow_big_domain, self.shallow_big_tag) if big else (self.shallow_domain,
                                                                                 self.shallow_tag)
        return (self.big_domain, self.big_tag) if big else (self.domain, self.domain_tag)


#: open water. A weakly-compressible body feels a wall only once the wall's echo returns: after
#: 2 D / c0 for a wall at D. With 1.5 m of water below and beside the body, no echo reaches the 30-60 deg
#: plates and the 30-45 deg wedges before their fit windows end (c0 <= 272 m/s); the travelling plates hear
#: them late in their windows. The confinement check measures what that costs against a domain twice as large,
#: on the 15 deg plate (the vertical entry with the fastest c0 that the reproduction fits), the 30 deg wedge
#: and plate and the travelling 55/20 m/s plate.
OPEN_WATER = ("water.depth=1.5", "tank.clearance=1.5")
#: the larger domain of the confinement check
LARGER_WATER = ("water.depth=3.0", "tank.clearance=3.0")
#: the vertical entries below 30 deg: their c0 follows the spray root's speed, 10 x (pi/2) V cot(alpha) (431, 586
#: and 891 m/s at 20, 15 and 10 deg and 10 m/s), so that at 1.5 m the echo returns at 7.0, 5.1 and 3.4 ms, inside
#: their fit windows (which end at depths of 0.100, 0.079 and 0.053 m: 10.0, 7.9 and 5.3 ms). At 2.55 m it
#: returns at 11.8, 8.7 and 5.7 ms, after them with 0.4 ms to spare at 10 deg (2.4 m would leave 0.1 ms, less
#: the 2h the wall's dummies stand off it); the 15 deg plate's domain bias was 2.7 +- 0.8 % at 1.5 m against 3 m
#: (dx = 0.015 m, 2026-12-21). 2.55 m is 170 quick spacings
SHALLOW_WATER = ("water.depth=2.55", "tank.clearance=2.55")
SHALLOW_LARGER_WATER = ("water.depth=5.1", "tank.clearance=5.1")
#: the full mode's domain (finer dx, the same physics: a domain that also keeps the echoes of the 10-20
#: deg plates out of their windows) and its check
FULL_WATER = ("water.depth=2.5", "tank.clearance=2.5")
FULL_LARGER_WATER = ("water.depth=4.0", "tank.clearance=4.0")
#: plate angles [deg] whose domain biases (and sound-speed pair, where the mode runs it) are measured; the
#: C_alpha verdicts count the larger of them at every angle
BIAS_ANGLES = (15.0, 30.0)

MODES = {
    # quick: the spacing whose runs of the 2D studies take about 15 minutes on 2 cores in open water. Their cost
    # goes as dx^-3: at dx = 0.01 m they took 92 min on a shared machine, at 0.015 m 15 min (916 s) on a quiet one,
    # and 19-21 min (1,154 and 1,286 s, an hour apart on 2026-12-21) with the larger domains of the angles below 30 deg
    # (shallow_below).
    # It divides the water depths, the chord and the plates' thickness (a spacing that does not, 0.016 m, set
    # the two domains' lattices apart, so that their noise no longer cancels in the confinement check: 8.2
    # +- 8.4 % against 0.0 +- 0.0 %). It refines only the two cheapest ladder cases (the 30 deg plate and
    # wedge) to dx / 2, thickens its plates to three spacings (PLATE_THICKNESS), and runs no sound-speed pair:
    # one pair's change scatters by 15-30 % (+31.7 +- 23.3 % at this dx), so its verdicts count the rule's
    # bias measured on seeds (ditchsim.reproduce.c0_bias) and the pair would only cost a minute.
    "quick": Mode("quick", 0.015, (0.015, 0.0075), (10.0, 15.0, 20.0, 30.0, 45.0, 60.0),
                  OPEN_WATER, "D1.5", LARGER_WATER, "D3", ("plate30", "wedge30"), c0_pair=False,
                  shallow_below=30.0, shallow_domain=SHALLOW_WATER, shallow_tag="D2.55",
                  shallow_big_domain=SHALLOW_LARGER_WATER, shallow_big_tag="D5.1"),
    "full": Mode("full", 0.005, (0.01, 0.005, 0.0025),
                 (10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 60.0), FULL_WATER, "D2.5",
                 FULL_LARGER_WATER, "D4"),
}


@dataclass(frozen=True)
class RunSpec:
    """One simulation: a bundled case, physical overrides, and the particle spacing."""

    key: str  # what the run is, e.g. plate_a20 (unique per physical set-up)
    case: str  # bundled case name
    overrides: tuple[str, ...] = ()
    dx: float = 0.01
    domain: tuple[str, ...] = ()  # water depth and tank clearance of the mode
    domain_tag: str = ""

    @property
    def dirname(self) -> str:
        tag = f"_{self.domain_tag}" if self.domain_tag else ""
        return f"{self.key}{tag}_dx{self.dx:g}"

    @property
    def all_overrides(self) -> tuple[str, ...]:
        return (*self.overrides, *self.domain, f"numerics.dx={self.dx:g}")

    @property
    def command(self) -> str:
        """The ``ditchsim run`` line that makes this run alone."""
        sets = " ".join(f"--set {o}" for o in self.all_overrides)
        return f"ditchsim run {self.case} {sets}"


#: the paper's Table 2: (V_x0, V_y0) [m/s], the paper's V_n and V_0 [m/s], and the bundled case
TABLE2 = (
    (55.0, 10.0, 36.16, 41.76, "plate30_uncontrolled", ()),
    (55.0, 20.0, 44.82, 51.75, "plate30_inclined", ()),
    (50.0, 30.0, 50.98, 58.87, "plate30_inclined", ("motion.vx=50.0", "motion.vy=30.0")),
    (68.42, 2.54, 36.41, 42.04, "plate30_guided", ()),
    (68.42, 5.08, 38.61, 44.58, "plate30_guided", ("motion.vy=5.08",)),
    (70.0, 20.0, 52.32, 60.41, "plate30_inclined", ("motion.vx=70.0",)),
)

_BUNDLED_PLATES = {15.0: "plate15", 30.0: "plate30", 45.0: "plate45"}

#: m, the bundled plates' thickness: three rows of particles across, a full kernel support (2 h = 3 dx), down to
#: dx = 0.01 m. A mode whose coarsest spacing is larger thickens every plate of its runs, on every rung of its
#: ladder alike, to three of those spacings. C_alpha does not depend on it: the bundled plate30's note (0.760,
#: 0.749, 0.768 for 0.01, 0.02, 0.03 m at dx = 0.005 m), and 0.030 against 0.060 m at dx = 0.01 m (0.655 and
#: 0.665, each +- 0.07, one run each).
PLATE_THICKNESS = 0.03


def plate_thickness(mode: Mode) -> float:
    """The plates' thickness [m] in ``mode``'s runs: :data:`PLATE_THICKNESS`, or three of the coarsest spacings."""
    return plate_thickness_at(max(mode.ladder))


def plate_thickness_at(dx: float) -> float:
    """A plate's thickness [m] for runs no finer than ``dx`` [m]: three rows of particles across."""
    return max(PLATE_THICKNESS, round(3.0 * dx, 9))


def plate_overrides_at(dx: float) -> tuple[str, ...]:
    """The ``body.thickness`` override of :func:`plate_thickness_at` (none where the bundled plate will do)."""
    t = plate_thickness_at(dx)
    return () if t == PLATE_THICKNESS else (f"body.thickness={t:g}",)


def _plate_overrides(mode: Mode) -> tuple[str, ...]:
    return plate_overrides_at(max(mode.ladder))


def _domain(mode: Mode, big: bool, angle: float | None = None) -> dict:
    domain, tag = mode.domain_of(angle, big)
    return {"domain": domain, "domain_tag": tag}


def plate_spec(alpha: float, mode: Mode, dx: float | None = None, big: bool = False) -> RunSpec:
    """Vertical 10 m/s entry of a plate at ``alpha`` degrees (bundled where the paper has the angle)."""
    h = mode.dx if dx is None else dx
    thick = _plate_overrides(mode)
    if alpha in _BUNDLED_PLATES:
        return RunSpec(f"plate_a{alpha:g}", _BUNDLED_PLATES[alpha], thick, h, **_domain(mode, big, alpha))
    return RunSpec(f"plate_a{alpha:g}", "plate30", (f"body.alpha_deg={alpha:g}", *thick), h,
                   **_domain(mode, big, alpha))


#: half width [m] of the wedges other than the bundled 30 deg one (0.3 m): tall enough for the 0.1 m run,
#: and wide enough that Wagner's spray root stays on the faces over the linear window
_WEDGE_HALF_WIDTH = {15.0: 0.5, 45.0: 0.3}


def wedge_spec(deadrise: float, mode: Mode, dx: float | None = None, big: bool = False) -> RunSpec:
    """Vertical 10 m/s entry of a wedge of ``deadrise`` degrees."""
    over = () if deadrise == 30.0 else (f"body.deadrise_deg={deadrise:g}",
                                        f"body.half_width={_WEDGE_HALF_WIDTH.get(deadrise, 0.3):g}")
    return RunSpec(f"wedge_a{deadrise:g}", "wedge30", over, mode.dx if dx is None else dx,
                   **_domain(mode, big, deadrise))


def _rule_c0_factor() -> float:
    """The c0 factor of the bundled cases' one numerical set-up (``numerics.c0_factor``)."""
    from ditchsim.cases import load_case

    return float(load_case("wedge30").numerics.c0_factor)


#: the resolution study's sound-speed check: c0 twice the rule's (the only numerical override anywhere)
C0_CHECK = f"numerics.c0_factor={2.0 * _rule_c0_factor():g}"


def c0_check_spec(spec: RunSpec) -> RunSpec:
    """``spec`` with twice the rule's c0 (Mach number halved), for the sound-speed check."""
    return RunSpec(f"{spec.key}_c0x2", spec.case, (*spec.overrides, C0_CHECK), spec.dx, spec.domain,
                   spec.domain_tag)


def table2_spec(row: int, mode: Mode, dx: float | None = None, big: bool = False) -> RunSpec:
    vx, vy, _, _, case, over = TABLE2[row]
    return RunSpec(f"plate30_vx{vx:g}_vy{vy:g}", case, (*over, *_plate_overrides(mode)), mode.dx if dx is None else dx,
                   **_domain(mode, big))


def equivalent_spec(mode: Mode) -> RunSpec:
    return RunSpec("plate30_vx0_vy41.76", "plate30_equivalent", _plate_overrides(mode), mode.dx,
                   **_domain(mode, False))


@dataclass(frozen=True)
class Study:
    """One study: its name for ``--only``, title, the paper's figures or tables."""

    name: str
    title: str
    paper: str


STUDIES = (
    Study("added_mass", "Added mass made visible", "Fig. 5"),
    Study("vertical", "Wedge and plate at vertical impact", "Figs 6-10, Eqs 8-9"),
    Study("calpha", "C_alpha from our SPH", "Table 1, Eq. 10"),
    Study("inclined", "Inclined impact at 55 m/s forward, 20 m/s down", "Fig. 11, Eq. 14"),
    Study("equivalence", "Equivalence of inclined and vertical impact", "Fig. 13, Table 2"),
    Study("guided", "Guided ditching at 68.42 m/s forward, 2.54 m/s down", "Fig. 12"),
    Study("resolution", "Resolution study", "supports the numbers above"),
    Study("fsi", "The flaperon in the water: two-way coupling", "Figs 18-21, sections IX-X"),
    Study("c3d", "End effects: C_3D measured in 3D SPH", "Eqs 18-20, Figs 15-16"),
)


def study_names() -> list[str]:
    return [s.name for s in STUDIES]


#: the resolution study's quantities: label -> the run at spacing h
LADDER_CASES = {
    "plate15": ("plate 15 deg, C_alpha", lambda mode, h: plate_spec(15.0, mode, h)),
    "plate30": ("plate 30 deg, C_alpha", lambda mode, h: plate_spec(30.0, mode, h)),
    "plate45": ("plate 45 deg, C_alpha", lambda mode, h: plate_spec(45.0, mode, h)),
    "wedge30": ("wedge 30 deg, slope / Eq. 8", lambda mode, h: wedge_spec(30.0, mode, h)),
    "plate30_vx55_vy10": ("plate 30 deg at 55/10 m/s, effective C_alpha", lambda mode, h: table2_spec(0, mode, h)),
}


def ladder_keys(mode: Mode, h: float) -> list[str]:
    """The LADDER_CASES run at spacing ``h``: all at the mode's dx, the mode's ``ladder_cases`` elsewhere."""
    if h == mode.dx or not mode.ladder_cases:
        return list(LADDER_CASES)
    return [k for k in LADDER_CASES if k in mode.ladder_cases]


def ladder_specs(mode: Mode, h: float) -> list[RunSpec]:
    return [LADDER_CASES[k][1](mode, h) for k in ladder_keys(mode, h)]


def bias_specs(mode: Mode, wedge: bool = True) -> list[RunSpec]:
    """The confinement and sound-speed checks: the BIAS_ANGLES plates (and the 30 deg wedge, and the 55/20
    m/s plate for the confinement of a travelling body) in the larger domain, and with twice the c0 (the plates
    and the wedge, where the mode runs the sound-speed pair: ``Mode.c0_pair``)."""
    out = []
    for a in BIAS_ANGLES:
        out += [plate_spec(a, mode, big=True), *([c0_check_spec(plate_spec(a, mode))] if mode.c0_pair else [])]
    if wedge:
        out += [wedge_spec(30.0, mode, big=True), *([c0_check_spec(wedge_spec(30.0, mode))] if mode.c0_pair else []),
                table2_spec(1, mode, big=True)]
    return out


#: m, the coupled runs' spacing in each mode (``reproduce --dx`` replaces it): the flaperon section's structure
#: takes it as its element length, and the elastic gate (5 mm thick) a fifth of it, so neither the quick mode's
#: coarser water nor a coarser ``--dx`` reaches them
FSI_DX = {"quick": 0.01, "full": 0.005}


def fsi_specs(mode: Mode) -> list[RunSpec]:
    """The coupled runs: the flaperon section in the guided ditching at :data:`FSI_DX`, and the two validation
    cases of the coupling (the elastic gate at a fifth of it, 5 particles across it in full mode; the elastic
    wedge at it)."""
    own = FSI_DX.get(mode.name, mode.dx)
    dx = min(mode.dx, own) if mode.dx_given else own  # --dx refines them, never coarsens
    return [RunSpec("flaperon_fsi", "flaperon_guided_fsi", (), dx),
            RunSpec("elastic_gate", "elastic_gate", (), round(dx / 5.0, 6)),
            RunSpec("elastic_wedge", "elastic_wedge", (), dx)]


#: C_3D in 3D SPH (study c3d): the 30 deg plate at 10 m/s with spans of these multiples of its chord, each as
#: half a plate against a symmetry plane at mid-span, beside the 2D plate at the same dx (C_3D is their ratio,
#: so the error the spacing makes in both largely cancels; test_3d's quasi-2D check measures what is left)
C3D_ASPECTS = (0.5, 1.0, 2.0, 4.0)
C3D_DX = {"quick": 0.02, "full": 0.01}
C3D_DEPTH = 0.08  # m


#: the same plates at the inclined 55 / 20 m/s of Fig. 11 (the bundled plate30_inclined's tank section): the
#: square plate in quick mode (its c0, 1,408 m/s against 272 at 10 m/s, makes it ~5 min on 2 cores, which the
#: quick budget holds once), every planform in full mode
C3D_INCLINED = {"quick": (1.0,), "full": C3D_ASPECTS}
#: the rigid 3D flaperon in the guided ditching (bundled flaperon3d_guided, analogue of Figs 15-16) and the same
#: section in 2D; full mode only: dx = 0.02 m is the coarsest spacing whose force is not drowned by its ringing,
#: and it takes about an hour on 2 cores
C3D_FLAPERON_DX = {"full": 0.02}


def c3d_plate_specs(mode: Mode, inclined: bool = False) -> list[RunSpec]:
    """The 2D reference plate and the 3D half plates (:data:`C3D_ASPECTS`; inclined: those of
    :data:`C3D_INCLINED` at 55 / 20 m/s), in the bundled plate30's (plate30_inclined's) tank section; tank.span
    auto: the half span and the clearance beyond its end. Empty when the mode runs none."""
    from ditchsim.cases import load_case

    dx = mode.dx if mode.dx_given else C3D_DX.get(mode.name, mode.dx)
    case, tag = ("plate30_inclined", "c3d_incl") if inclined else ("plate30", "c3d")
    aspects = C3D_INCLINED.get(mode.name, C3D_ASPECTS) if inclined else C3D_ASPECTS
    if not aspects:
        return []
    chord = float(load_case(case).body.length)
    base = (f"run.until_depth={C3D_DEPTH:g}", "run.snapshots=2", "run.probes=0")
    out = [RunSpec(f"{tag}_2d", case, base, dx)]
    for ar in aspects:
        half = 0.5 * ar * chord
        out.append(RunSpec(f"{tag}_ar{ar:g}", case, (*base, "case.dimension=3", f"body.span={half:g}",
                                                    "tank.z_low=symmetry"), dx))
    return out


def flaperon_outline_points(case_name: str = "flaperon3d_guided") -> list[list[float]]:
    """The outline of the bundled rigid flaperon's section, [[x, y], ...] [m] (the 2D reference's polygon)."""
    from ditchsim.cases import load_case
    from ditchsim.coupling.strip import flaperon_outline

    return [[float(x), float(y)] for x, y in flaperon_outline(load_case(case_name)).vertices]


def c3d_flaperon_specs(mode: Mode) -> list[RunSpec]:
    """The rigid 3D flaperon (half model) and its section in 2D, a polygon of the same outline in the same
    tank section (empty when the mode runs neither: :data:`C3D_FLAPERON_DX`)."""
    dx = C3D_FLAPERON_DX.get(mode.name)
    if dx is None:
        return []
    if mode.dx_given:
        dx = mode.dx
    pts = "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in flaperon_outline_points()) + "]"
    section = ("case.dimension=2", "body.shape='polygon'", f"body.points={pts}")
    return [RunSpec("c3d_flaperon_2d", "flaperon3d_guided", section, dx),
            RunSpec("c3d_flaperon", "flaperon3d_guided", (), dx)]


def c3d_specs(mode: Mode) -> list[RunSpec]:
    """Every run of the c3d study: the vertical plates, the inclined ones, the flaperon (in that order)."""
    return [*c3d_plate_specs(mode), *c3d_plate_specs(mode, inclined=True), *c3d_flaperon_specs(mode)]


def runs_for(study: str, mode: Mode) -> list[RunSpec]:
    """The runs ``study`` needs in ``mode`` (a run shared by studies appears in each; run once)."""
    if study == "added_mass":
        return [wedge_spec(30.0, mode)]
    if study == "vertical":
        return [wedge_spec(30.0, mode), wedge_spec(15.0, mode), wedge_spec(45.0, mode),
                *(plate_spec(a, mode) for a in (15.0, 30.0, 45.0))]
    if study == "calpha":
        return [plate_spec(a, mode) for a in mode.angles] + bias_specs(mode, wedge=False)
    if study == "inclined":
        return [table2_spec(1, mode), plate_spec(30.0, mode)]
    if study == "equivalence":
        return [*(table2_spec(i, mode) for i in range(len(TABLE2))), equivalent_spec(mode)]
    if study == "guided":
        return [table2_spec(3, mode)]
    if study == "resolution":
        out = [spec for h in mode.ladder for spec in ladder_specs(mode, h)]
        # the 55/20 m/s plate's confinement check compares with its run in the studies' domain
        return out + bias_specs(mode) + [table2_spec(1, mode)]
    if study == "fsi":
        return fsi_specs(mode)
    if study == "c3d":
        return c3d_specs(mode)
    raise KeyError(study)
