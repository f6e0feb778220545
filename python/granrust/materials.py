"""Contact parameters and the thesis' parameter tables (appendix A), the one place they live.

:class:`ContactParams` holds one kind of contact's Hertz–Mindlin parameters. Each
:class:`ThesisParameters` holds one table's contact parameters, material constants and
time step, together with a note naming where every number comes from; the scene builders
copy these notes into ``Scene.resolved``, the scene-file defaults and ``System``'s
defaults (:data:`STEEL_STEEL`, :data:`STEEL_WALL`) are read from here.

The tables' Young moduli are the softened ones of sec. 2.2.1 (steel by three orders of
magnitude, plexiglass by two); ``t_ray`` = 6.75e-5 s is eq. 2.6 for them with R = 2 mm
(6.7467e-5 s unrounded, see SEED-NOTES.md item 2) and ``dt`` = 0.2 t_ray.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from granrust import _core
from granrust.errors import SceneError

#: Steel grain of the experiment, sec. 2.1.1 (d = 4 mm, m = 0.27 g) and sec. 2.2.1 (8000 kg/m^3).
GRAIN_RADIUS = 2.0e-3
GRAIN_DENSITY = 8000.0
#: Mass of the lid, sec. 6.2 (kg).
LID_MASS = 0.218
#: Poisson ratio of the thesis' steel (table A.1), used to infer Young's modulus from kn
#: when the Rayleigh time is needed and no material is given.
STEEL_POISSON = 0.293
#: Young's modulus of the thesis' steel, softened by three orders of magnitude (table A.1).
STEEL_YOUNG = 210e6


#: The normal damping laws: the thesis' (eq. 2.4, ``gamma_n``) and LAMMPS' ``damping tsuji``
#: (``alpha_n``), whose restitution does not depend on the impact speed.
DAMPING_LAWS = ("thesis", "tsuji")
#: The fields of :class:`ContactParams` in the order of the kernel's contact table.
ROW = ("kn", "kt", "gamma_n", "gamma_t", "mu", "alpha_n")


@dataclass(frozen=True)
class ContactParams:
    """Hertz–Mindlin parameters of one kind of contact (thesis eq. 2.4, LAMMPS
    ``gran/hertz/history`` units): ``kn``, ``kt`` in Pa, ``gamma_n``, ``gamma_t`` in (s m)^-1.

    The normal damping is the thesis' ``meff gamma_n sqrt(Reff delta) v_n``, or, with
    ``alpha_n > 0`` (dimensionless, and then ``gamma_n = 0``), LAMMPS' ``damping tsuji``
    ``alpha_n sqrt(meff kn sqrt(Reff delta)) v_n``. :meth:`from_restitution` and
    :meth:`with_restitution` set either from a coefficient of restitution
    (:mod:`granrust.restitution` states the maps)."""

    kn: float
    kt: float = 0.0
    gamma_n: float = 0.0
    gamma_t: float = 0.0
    mu: float = 0.0
    alpha_n: float = 0.0

    def __post_init__(self) -> None:
        self.to_core()  # the kernel's range checks (ContactParams::validate), naming the field
        if self.gamma_n > 0 and self.alpha_n > 0:
            raise SceneError(f"gamma_n = {self.gamma_n:g} and alpha_n = {self.alpha_n:g}: a contact has one normal "
                             "damping law, the thesis' (gamma_n) or LAMMPS' tsuji (alpha_n)")

    def to_core(self, clip_attraction: bool = False) -> "_core.Contact":
        """The binding's contact spec (``clip_attraction``: the System's)."""
        return _core.Contact(*map(float, self.row()), clip_attraction=bool(clip_attraction))

    @property
    def damping(self) -> str:
        """The normal damping law: ``"tsuji"`` with ``alpha_n > 0``, else ``"thesis"``."""
        return "tsuji" if self.alpha_n > 0 else "thesis"

    def with_restitution(self, restitution: float, *, damping: str = "tsuji", reference_speed: float | None = None,
                         reff: float | None = None, meff: float | None = None,
                         clip_attraction: bool = False) -> "ContactParams":
        """A copy whose normal damping gives the coefficient of restitution ``restitution``
        to a head-on impact: with ``damping="tsuji"`` at every speed (``alpha_n``, the same
        for every size and mass); with ``damping="thesis"`` at ``reference_speed`` only, for a
        contact of effective radius ``reff`` and mass ``meff`` (a wall: the grain's), since
        the thesis' law makes ``1 - e`` grow about as ``v^(1/5)``. ``clip_attraction`` is the
        :class:`granrust.System`'s (the force clipped at zero needs less damping)."""
        from granrust import restitution as maps

        if damping == "tsuji":
            for name, value in (("reference_speed", reference_speed), ("reff", reff), ("meff", meff)):
                if value is not None:
                    raise SceneError(f"{name} = {value}: the tsuji damping's restitution does not depend on it "
                                     "(give it with damping = 'thesis' only)")
            return replace(self, gamma_n=0.0, alpha_n=maps.tsuji_alpha(restitution, clip_attraction))
        if damping == "thesis":
            for name, value in (("reference_speed", reference_speed), ("reff", reff), ("meff", meff)):
                if value is None:
                    raise SceneError(f"missing {name}: the thesis' damping gives a restitution at one impact speed "
                                     "of one contact (reference_speed, reff, meff)")
            gamma_n = maps.thesis_gamma_n(restitution, self.kn, reff, meff, reference_speed,  # type: ignore[arg-type]
                                          clip_attraction)
            return replace(self, gamma_n=gamma_n, alpha_n=0.0)
        raise SceneError(f"damping = {damping!r}: expected one of {', '.join(map(repr, DAMPING_LAWS))}")

    @classmethod
    def from_restitution(cls, restitution: float, *, kn: float | None = None, kt: float = 0.0,
                         young: float | None = None, poisson: float | None = None, young_other: float | None = None,
                         poisson_other: float | None = None, gamma_t: float = 0.0, mu: float = 0.0,
                         damping: str = "tsuji", reference_speed: float | None = None, reff: float | None = None,
                         meff: float | None = None) -> "ContactParams":
        """Parameters from what is known of a material: the stiffness ``kn`` (and ``kt``) or
        Young's moduli and Poisson ratios (eq. 2.5, which also give ``kt``), and the
        coefficient of restitution (:meth:`with_restitution`)."""
        if (kn is None) == (young is None):
            raise SceneError("give kn, or young and poisson (eq. 2.5), not both or neither")
        if young is not None:
            if poisson is None:
                raise SceneError("young given without poisson")
            base = cls.from_materials(young, poisson, young_other, poisson_other, gamma_t=gamma_t, mu=mu)
        else:
            base = cls(kn=kn, kt=kt, gamma_t=gamma_t, mu=mu)  # type: ignore[arg-type]
        return base.with_restitution(restitution, damping=damping, reference_speed=reference_speed, reff=reff, meff=meff)

    @classmethod
    def from_materials(
        cls,
        young: float,
        poisson: float,
        young_other: float | None = None,
        poisson_other: float | None = None,
        *,
        gamma_n: float = 0.0,
        gamma_t: float = 0.0,
        mu: float = 0.0,
    ) -> "ContactParams":
        """Stiffnesses from Young's moduli and Poisson ratios, thesis eq. 2.5."""
        kn, kt = _core.stiffness_from_materials(
            young, poisson, young if young_other is None else young_other,
            poisson if poisson_other is None else poisson_other,
        )
        return cls(kn=kn, kt=kt, gamma_n=gamma_n, gamma_t=gamma_t, mu=mu)

    def row(self) -> tuple[float, float, float, float, float, float]:
        """The kernel's order: (kn, kt, gamma_n, gamma_t, mu, alpha_n)."""
        return tuple(getattr(self, k) for k in ROW)  # type: ignore[return-value]


def rayleigh_material(material: tuple[float, float] | None, kn: float) -> tuple[float, float]:
    """(Young's modulus, Poisson ratio) for the Rayleigh time (eq. 2.6) of a grain: its
    ``material`` if given, else the modulus that gives the self-contact stiffness ``kn``
    through eq. 2.5 (one material: kn = 2 Y / (3 (1 - nu^2))) with the thesis steel's
    Poisson ratio."""
    if material is not None:
        return float(material[0]), float(material[1])
    return 1.5 * kn * (1 - STEEL_POISSON**2), STEEL_POISSON


@dataclass(frozen=True)
class ThesisParameters:
    """Contact parameters of one appendix-A table.

    ``grain`` is steel–steel (grain–grain), ``wall`` steel–plexiglass (grain–container),
    ``vane`` the grain–vane contact (steel–steel in the thesis, a limitation of the LAMMPS
    version it used; caption of table A.1), ``lid`` the grain–lid contact (the container's
    parameters; the thesis does not tabulate the lid). ``young``/``poisson`` are the steel
    grains' (softened) material, used for the Rayleigh time. ``source`` maps each field
    to the table it comes from.
    """

    name: str
    grain: ContactParams
    wall: ContactParams
    vane: ContactParams
    lid: ContactParams
    young: float = STEEL_YOUNG
    poisson: float = STEEL_POISSON
    young_wall: float = 50e6
    poisson_wall: float = 0.37
    density: float = GRAIN_DENSITY
    dt: float = 1.35e-5
    t_ray: float = 6.75e-5
    source: dict = field(default_factory=dict, compare=False)

    def with_(self, **changes: object) -> "ThesisParameters":
        """A copy with some fields replaced, the changed fields' source marked "user"."""
        source = dict(self.source)
        source.update({k: "user" for k in changes})
        return replace(self, source=source, **changes)

    def as_dict(self) -> dict:
        """Every value in SI with its source, for ``Scene.resolved``."""
        out: dict = {"table": self.name}
        for key in ("grain", "wall", "vane", "lid"):
            p: ContactParams = getattr(self, key)
            out[key] = {"kn": p.kn, "kt": p.kt, "gamma_n": p.gamma_n, "gamma_t": p.gamma_t,
                        "mu": p.mu, "alpha_n": p.alpha_n, "source": self.source.get(key, self.name)}
        for key in ("young", "poisson", "young_wall", "poisson_wall", "density", "dt", "t_ray"):
            out[key] = {"value": getattr(self, key), "source": self.source.get(key, self.name)}
        return out


_STEEL_STEEL_A1 = ContactParams(kn=153e6, kt=190e6, gamma_n=3.1e4, gamma_t=9.3e3, mu=0.5)
_STEEL_PLEXI_A1 = ContactParams(kn=617e5, kt=725e5, gamma_n=1.2e7, gamma_t=1.0e5, mu=0.5)

#: Table A.1 (chapters 2 and 3): the cone-based cylinder with and without the free vane.
#: The table's central values (the bracketed ranges of its first version were robustness
#: tests, "not reported in this thesis").
TABLE_A1 = ThesisParameters(
    name="table A.1",
    grain=_STEEL_STEEL_A1,
    wall=_STEEL_PLEXI_A1,
    vane=_STEEL_STEEL_A1,
    lid=_STEEL_PLEXI_A1,
    source={"grain": "table A.1 (ss)", "wall": "table A.1 (sp)",
            "vane": "table A.1 caption: the vane uses the steel-steel parameters",
            "lid": "not in the thesis: the grain-boundary (sp) parameters of table A.1",
            "density": "sec. 2.2.1", "young": "table A.1 (Y^s, softened)", "poisson": "table A.1",
            "young_wall": "table A.1 (Y^p, softened)", "poisson_wall": "table A.1",
            "dt": "table A.1", "t_ray": "table A.1"},
)

#: Table A.2 (chapter 5): quasi-2D layers and the periodic 3D box. Same values as table
#: A.1; the vertical walls of the quasi-2D layer have k_t = gamma_t = mu = 0 (caption), which
#: the builders realise by switching those walls' tangential interaction off.
TABLE_A2 = ThesisParameters(
    name="table A.2",
    grain=_STEEL_STEEL_A1,
    wall=_STEEL_PLEXI_A1,
    vane=_STEEL_STEEL_A1,
    lid=_STEEL_PLEXI_A1,
    source={"grain": "table A.2 (ss)", "wall": "table A.2 (sp); vertical quasi-2D walls: kt = gamma_t = mu = 0",
            "vane": "table A.2 (unused)", "lid": "table A.2 (sp)", "density": "sec. 2.2.1",
            "dt": "table A.2", "t_ray": "table A.2"},
)

_STEEL_STEEL_A3 = ContactParams(kn=120e6, kt=190e6, gamma_n=2.9e7, gamma_t=2.3e5, mu=0.5)
_STEEL_PLEXI_A3 = ContactParams(kn=617e5, kt=190e6, gamma_n=2.9e7, gamma_t=2.3e5, mu=0.5)

#: Table A.3 (chapter 6): the cylinder with lid and torque-driven vane. The table gives
#: ranges for k_n^ss = [30-120]e6 Pa, gamma_n = 2.9 x [1e5-1e8] (s m)^-1 and
#: gamma_t = 2.3 x [1e3-1e6] (s m)^-1; kn = 12e7 Pa and gamma_n = 2.9e7 (s m)^-1 are the
#: values of the caption of fig. 6.1. gamma_t is not given there: 2.3e5 is the value of
#: its range at the same position (two decades above the lower end) as gamma_n's 2.9e7.
TABLE_A3 = ThesisParameters(
    name="table A.3",
    grain=_STEEL_STEEL_A3,
    wall=_STEEL_PLEXI_A3,
    vane=_STEEL_STEEL_A3,
    lid=_STEEL_PLEXI_A3,
    source={"grain": "table A.3 with kn, gamma_n of fig. 6.1 caption; gamma_t = 2.3e5 chosen in its range",
            "wall": "table A.3 (k_n^sp = 617e5, k_t^sp = k_t^ss, gamma^sp = gamma^ss)",
            "vane": "table A.3 caption: steel-steel, as table A.1",
            "lid": "not in the thesis: the grain-boundary (sp) parameters of table A.3",
            "density": "sec. 2.2.1", "dt": "table A.3", "t_ray": "table A.3"},
)

#: Table A.1, grain–grain (steel–steel): the default contact of :class:`granrust.System`.
STEEL_STEEL = TABLE_A1.grain
#: Table A.1, grain–boundary (steel–plexiglass): the default of every wall.
STEEL_WALL = TABLE_A1.wall
#: The tables by the name a resolved scene records.
TABLES = {t.name: t for t in (TABLE_A1, TABLE_A2, TABLE_A3)}
