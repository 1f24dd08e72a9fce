"""The conventional side's sections: ``hull:``, ``water:``, ``planing:``, ``propeller:``.

A search or simulate config may give ``hull:`` inline or as a file name (``hull: hull-13m.yaml``,
found beside the config, then in the shipped data); the file's own ``water:``, ``planing:`` and
``propeller:`` sections fill those the config leaves out. ``drag.forward: {method: ...}`` computes
the forward branch of the drag curve from the hull (``forward_drag``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import Field, StrictBool, model_validator
from pydantic_core import PydanticCustomError

from ..propulsion import METHODS, Hull, Planing, Water
from ..propulsion.bseries import AREA_RATIO_RANGE, BLADES_RANGE
from ..propulsion.hull import C_STERN
from .base import NonNegative, Number, Positive, PositiveInt, Section, fail, resolve_file

Coefficient = Annotated[float, Field(strict=True, gt=0, le=1)]
MethodName = Literal[tuple(METHODS)]

#: the sections a hull file may carry besides ``hull:``
HULL_FILE_SECTIONS = ("hull", "water", "planing", "propeller")


class HullConfig(Section):
    """Hull particulars at the design condition, SI (``propulsion.Hull``; docs/propulsion.md).

    ``displacement_m3`` absent: V = vessel.mass / water density. ``displacement_follows_mass``:
    V follows vessel.mass even when ``displacement_m3`` would be given (not both).
    """

    length_waterline_m: Positive
    breadth_waterline_m: Positive
    draught_m: Positive
    displacement_m3: Optional[Positive] = None
    displacement_follows_mass: StrictBool = False
    midship_coeff: Coefficient
    waterplane_coeff: Coefficient
    prismatic_coeff: Coefficient
    lcb_percent: Number  # % of L_wl from midships, + forward
    transom_area_m2: NonNegative = 0.0
    bulb_area_m2: NonNegative = 0.0
    bulb_centre_m: NonNegative = 0.0
    wetted_area_m2: Optional[Positive] = None  # None: Holtrop & Mennen's (1982) estimate
    appendage_area_m2: NonNegative = 0.0
    appendage_factor: Annotated[float, Field(strict=True, ge=1)] = 1.5  # 1 + k2
    stern_shape: Literal[tuple(C_STERN)] = "normal"

    @model_validator(mode="after")
    def _one_displacement(self):
        if self.displacement_follows_mass and self.displacement_m3 is not None:
            raise fail("displacement_follows_mass", "true, but displacement_m3 is given too: give one of them")
        return self

    def to_hull(self, mass_kg: float | None = None, water: Water = Water()) -> Hull:
        """The ``propulsion.Hull``; V from ``mass_kg`` when the config says so."""
        data = self.model_dump(exclude={"displacement_follows_mass"})
        if self.displacement_m3 is None:
            if mass_kg is None:
                raise ValueError("hull.displacement_m3 is not given and there is no vessel.mass to derive it from")
            data["displacement_m3"] = mass_kg / water.density_kg_m3
        return Hull(**data)


class WaterConfig(Section):
    """Water properties; default sea water at 15 degC, 35 g/kg (ITTC 7.5-02-01-03, 2011)."""

    density_kg_m3: Positive = Water().density_kg_m3
    kinematic_viscosity_m2_s: Positive = Water().kinematic_viscosity_m2_s

    def to_water(self) -> Water:
        return Water(**self.model_dump())


class PlaningConfig(Section):
    """What Savitsky (1964) needs beyond the hull (``propulsion.Planing``), SI and degrees."""

    chine_beam_m: Positive
    deadrise_deg: Annotated[float, Field(strict=True, ge=0, lt=90)]
    lcg_from_transom_m: Positive
    vcg_m: Positive
    shaft_angle_deg: Number = 0.0
    thrust_offset_m: Number = 0.0

    def to_planing(self) -> Planing:
        return Planing(**self.model_dump())


class PropellerConfig(Section):
    """The twin-screw B-series baseline (``propulsion.propeller``).

    ``resistance_method`` is the resistance the screws must overcome; ``diameter_m`` absent:
    0.7 x draught; ``speeds_m_s`` the baseline's speed grid [m/s].
    """

    blades: Annotated[int, Field(strict=True, ge=BLADES_RANGE[0], le=BLADES_RANGE[1])] = 4
    area_ratio: Annotated[float, Field(strict=True, ge=AREA_RATIO_RANGE[0], le=AREA_RATIO_RANGE[1])] = 0.55
    propellers: PositiveInt = 2
    diameter_m: Optional[Positive] = None
    resistance_method: MethodName = "holtrop_1984"
    speeds_m_s: Optional[list[Positive]] = Field(default=None, min_length=2)

    @model_validator(mode="after")
    def _increasing(self):
        s = self.speeds_m_s
        if s is not None:
            for i in range(1, len(s)):
                if not s[i] > s[i - 1]:
                    raise fail(f"speeds_m_s[{i}]", f"speeds must increase, got {s[i]:g} after {s[i - 1]:g}")
        return self

    def speeds(self) -> np.ndarray:
        return np.asarray(self.speeds_m_s, dtype=float) if self.speeds_m_s else DEFAULT_SPEEDS


#: default speed grid of the baseline and of ``vibroopt resistance`` [m/s]: 0.1-0.4 (where
#: drive designs under machine limits sit), then every 0.25 up to 21 kn
DEFAULT_SPEEDS = np.round(np.concatenate([[0.1, 0.2, 0.3, 0.4], np.arange(0.5, 10.8001, 0.25)]), 6)


class ForwardMethodConfig(Section):
    """``drag.forward``: the forward branch from a resistance method on the hull.

    On ``velocity_m_s`` [m/s] if given, else on the drag table's forward velocities.
    """

    method: MethodName
    velocity_m_s: Optional[list[Positive]] = Field(default=None, min_length=1)


class PropulsionSections(Section):
    """The conventional side's sections of a config, and their checks, once for every model
    that carries them (``DesignConfig``, ``PropulsionConfig``): ``hull:`` inline or as a
    file name, ``water:``, ``planing:``, ``propeller:``."""

    hull: Optional[HullConfig] = None
    water: Optional[WaterConfig] = None
    planing: Optional[PlaningConfig] = None
    propeller: Optional[PropellerConfig] = None

    @model_validator(mode="before")
    @classmethod
    def _hull_file(cls, data, info):
        return expand_hull_file(data, info)

    @model_validator(mode="after")
    def _propulsion_sections(self):
        check_sections(self)
        return self


def check_sections(cfg) -> None:
    """Checks across the sections: the propeller's resistance method must be computable."""
    prop = getattr(cfg, "propeller", None)
    if prop is not None and prop.resistance_method == "savitsky_1964" and cfg.planing is None:
        raise fail("propeller.resistance_method", "savitsky_1964 needs a planing: section")
    if prop is not None and getattr(cfg, "hull", None) is None:
        raise fail("propeller", "given, but there is no hull: section for it to push")


# ---------------------------------------------------------------------------------------
# hull: FILE


def _read_hull_file(path: Path) -> dict:
    from .loader import _read_yaml  # the one YAML reader (duplicate keys, 1e3 numbers)

    try:
        data = _read_yaml(path)
    except Exception as exc:  # ConfigError: already one line naming the file
        raise PydanticCustomError("hull_file", "{problem}", {"problem": str(exc), "key": ""}) from None
    if not isinstance(data, dict) or "hull" not in data:
        raise PydanticCustomError("hull_file", "{problem}",
                                  {"problem": f"{path}: no hull: section (a hull file holds hull:, and may hold "
                                              "water:, planing:, propeller:)"})
    extra = [k for k in data if k not in HULL_FILE_SECTIONS]
    if extra:
        raise PydanticCustomError("hull_file", "{problem}",
                                  {"problem": f"{path}: {extra[0]}: unknown section in a hull file "
                                              f"(known: {', '.join(HULL_FILE_SECTIONS)})"})
    return data


def expand_hull_file(data, info):
    """Before validation: ``hull: FILE`` -> the file's sections (the config's own win)."""
    if not isinstance(data, dict) or not isinstance(data.get("hull"), str):
        return data
    try:
        path = Path(resolve_file(data["hull"], info))
    except PydanticCustomError as exc:
        raise PydanticCustomError("hull_file", "{problem}", {"problem": exc.message(), "key": "hull"}) from None
    sections = _read_hull_file(path)
    out = dict(data)
    out["hull"] = sections["hull"]
    for key in ("water", "planing", "propeller"):
        if key not in out and key in sections:
            out[key] = sections[key]
    return out


# ---------------------------------------------------------------------------------------
# objects for the pure package


def hull_objects(cfg):
    """(Hull, Water, Planing or None) of a config with a ``hull:`` section (any model)."""
    water = (cfg.water or WaterConfig()).to_water()
    vessel = getattr(cfg, "vessel", None)
    mass = vessel.mass if vessel is not None else None
    h = cfg.hull
    if h.displacement_follows_mass and mass is None:
        raise ValueError("hull.displacement_follows_mass is true but the config has no vessel.mass")
    hull = h.to_hull(mass if (h.displacement_follows_mass or h.displacement_m3 is None) else None, water)
    planing = cfg.planing.to_planing() if cfg.planing is not None else None
    return hull, water, planing


def forward_drag(drag_curve, forward: ForwardMethodConfig, hull, water, planing):
    """The drag curve with its forward branch from ``forward.method``: (DragCurve, validity).

    The backward branch (v < 0) stays the table's. ``validity`` is a dict: method, the
    forward speeds, the method's per-speed flags, and how many are outside its ranges.
    Raises ``PydanticCustomError`` (key ``drag.forward``) when the method cannot give a drag
    curve (a needed section missing, or a resistance that does not increase with speed).
    """
    from ..physics.drag import DragCurve, DragTableError

    v_tab = np.asarray(drag_curve.velocity, dtype=float)
    back = v_tab < 0
    speeds = np.asarray(forward.velocity_m_s if forward.velocity_m_s else v_tab[v_tab > 0], dtype=float)
    if forward.method == "savitsky_1964" and planing is None:
        raise fail("drag.forward.method", "savitsky_1964 needs a planing: section")
    r = _resistance(forward.method, hull, water, speeds, planing)
    v = np.concatenate([v_tab[back], [0.0], speeds])
    f = np.concatenate([drag_curve.force[0][back], [0.0], r["total_N"]])
    bad = int(np.sum(~r["valid"]))
    source = (f"forward branch {forward.method} on the hull ({bad} of {speeds.size} speeds outside the method's "
              f"validity), backward branch {drag_curve.source}")
    try:
        curve = DragCurve(v, f, source=source)
    except DragTableError as exc:
        raise fail("drag.forward", f"{forward.method} on this hull does not make a drag curve: "
                                   f"{str(exc).split(': ', 1)[-1]}") from None
    validity = {"method": forward.method, "speed_m_s": speeds.tolist(), "valid": r["valid"].astype(bool).tolist(),
                "n_outside": bad, "n_speeds": int(speeds.size)}
    return curve, validity


@dataclass(eq=False)
class ForwardByMass:
    """The forward branch by a resistance method at each design's vessel mass.

    ``hull.displacement_follows_mass`` with ``drag.forward: {method: ...}``: design i's
    forward forces (v > 0) are ``forward_scale`` x the method's total resistance of the hull
    with V = m_A,i / rho (draught and form coefficients as given); the backward branch
    stays each row's. A ``Design.drag_from_mass``: called with the N vessel masses [kg]
    and the drag curve, it returns one curve when the masses are equal, else N rows (the
    resistance computed once per distinct mass, cached).
    """

    method: str
    hull: Hull
    water: Water
    planing: Optional[Planing]
    speeds: np.ndarray  # the curve's forward velocities [m/s]
    forward_scale: float = 1.0
    _cache: dict = field(default_factory=dict, repr=False)

    #: distinct masses kept (a search draws a new m_A per design; a row is K floats)
    CACHE_SIZE = 65536

    def forces(self, mass_kg: float) -> np.ndarray:
        """Forward forces [N] at ``speeds`` for vessel mass ``mass_kg`` [kg]."""
        key = float(mass_kg)
        f = self._cache.get(key)
        if f is None:
            if len(self._cache) >= self.CACHE_SIZE:
                self._cache.clear()
            r = _resistance(self.method, self.hull.with_mass(key, self.water), self.water, self.speeds,
                            self.planing)
            f = self._cache[key] = self.forward_scale * np.asarray(r["total_N"], dtype=float)
        return f

    def __call__(self, vessel_mass, curve):
        from ..physics.drag import DragCurve

        v = curve.velocity
        ahead = v > 0
        if not np.array_equal(v[ahead], self.speeds):
            raise ValueError(f"the drag curve's forward velocities {v[ahead].tolist()} are not the method's "
                             f"{self.speeds.tolist()}")
        masses, inverse = np.unique(np.asarray(vessel_mass, dtype=float), return_inverse=True)
        rows = np.vstack([self.forces(m) for m in masses])
        n = 1 if masses.size == 1 and curve.n_curves == 1 else inverse.size
        force = np.array(np.broadcast_to(curve.force, (n, v.size)), dtype=float)
        force[:, ahead] = rows[inverse[:n]] if n > 1 else rows[0]
        # no validation: a row the method cannot make increasing is the simulator's no_bracket
        return DragCurve(v, force, source=curve.source, validate=False)


def forward_by_mass(cfg) -> Optional[ForwardByMass]:
    """The ``Design.drag_from_mass`` of a design config, None unless its forward branch is
    a method and ``hull.displacement_follows_mass`` is true."""
    drag, h = cfg.drag, cfg.hull
    if drag.forward is None or h is None or not h.displacement_follows_mass:
        return None
    hull, water, planing = hull_objects(cfg)
    v = drag.curve.velocity
    return ForwardByMass(drag.forward.method, hull, water, planing, v[v > 0].copy(), drag.forward_scale)


def _resistance(method, hull, water, speeds, planing):
    from ..propulsion import resistance

    try:
        return resistance(method, hull, water, speeds, planing)
    except ValueError as exc:
        raise fail("drag.forward", str(exc)) from None


def validity_note(validity: dict | None) -> str | None:
    """One warning line for a forward branch computed by a method, None when there is none."""
    if not validity:
        return None
    n, m = validity["n_outside"], validity["n_speeds"]
    if n == 0:
        return f"drag.forward: {validity['method']} is inside its validity at all {m} speeds"
    v = np.asarray(validity["speed_m_s"])[~np.asarray(validity["valid"])]
    return (f"warning: drag.forward: {validity['method']} is outside its validity at {n} of {m} speeds "
            f"({v.min():g}-{v.max():g} m/s): the forward branch there is an extrapolation")


__all__ = ["HullConfig", "WaterConfig", "PlaningConfig", "PropellerConfig", "ForwardMethodConfig", "PropulsionSections",
           "DEFAULT_SPEEDS", "HULL_FILE_SECTIONS", "expand_hull_file", "hull_objects",
           "forward_drag", "validity_note", "check_sections", "ForwardByMass", "forward_by_mass"]
