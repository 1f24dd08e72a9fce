"""``DesignConfig``: the sections that define one design, and its SI ``Design``."""
from __future__ import annotations

from typing import Optional

from pydantic import model_validator
from pydantic_core import PydanticCustomError

from ..simulate.design import Design
from .hull import PropulsionSections, forward_by_mass, hull_objects
from .isolator import IsolatorConfig
from .parameters import design_values
from .sections import BearingConfig, DragConfig, DriveConfig, GearConfig, RotorConfig, VesselConfig, WindowConfig


class DesignConfig(PropulsionSections):
    """Every section that defines one design (docs/model.md), and the conventional side's
    (``PropulsionSections``: the hull's resistance, the propeller baseline)."""

    vessel: VesselConfig
    rotor: RotorConfig
    gear: GearConfig
    drive: DriveConfig
    window: Optional[WindowConfig] = None
    drag: DragConfig
    bearing: BearingConfig = BearingConfig()
    isolator: Optional[IsolatorConfig] = None  # absent: the rigid model (docs/isolator.md)

    @model_validator(mode="after")
    def _forward_drag(self):
        # before the window check below, which builds the design from the final curve
        if self.drag.forward is None:
            return self
        if self.hull is None:
            raise PydanticCustomError("drag_forward", "{problem}", {
                "problem": "needs a hull: section (the particulars the method runs on)", "key": "drag.forward"})
        try:
            hull, water, planing = hull_objects(self)
        except ValueError as exc:
            raise PydanticCustomError("hull", "{problem}", {"problem": str(exc), "key": "hull"}) from None
        self.drag.set_forward(hull, water, planing)
        return self

    @model_validator(mode="after")
    def _frame_within_vessel(self):
        # the frame is taken out of m_A: a hull must be left
        if self.isolator is not None and not self.isolator.device_mass_kg < self.vessel.mass:
            raise PydanticCustomError("isolator_mass", "{problem}", {
                "problem": f"must be < vessel.mass = {self.vessel.mass:g} (the frame is part of m_A), "
                           f"got {self.isolator.device_mass_kg:g}", "key": "isolator.device_mass_kg"})
        return self

    @model_validator(mode="after")
    def _window_in_hold(self):
        # check the window the simulation will use, defaults included (Design fills them)
        design = self.to_design()
        t_a, t_b = float(design.window_start[0]), float(design.window_end[0])
        lo, hi = self.drive.hold
        given = self.window or WindowConfig()
        hold = f"the hold is {lo:g}..{hi:g} s"

        defaults = {"start_s": "the default start, mid-hold", "end_s": "the default end, five periods after the start"}

        def fail(key, problem):
            if getattr(given, key) is None:
                problem += f" ({defaults[key]}; set window.{key})"
            raise PydanticCustomError("window_range", "{problem}", {"problem": problem, "key": f"window.{key}"})

        if t_a < lo:
            fail("start_s", f"must be >= drive.ramp_up_s ({hold}), got {t_a:g}")
        if t_b <= t_a:
            fail("end_s", f"must be > window.start_s = {t_a:g}, got {t_b:g}")
        if t_b > hi * (1.0 + 1e-12):
            fail("end_s", f"must be <= drive.ramp_up_s + drive.steady_s ({hold}), got {t_b:g}")
        return self

    def to_design(self) -> Design:
        """The SI ``Design`` (N = 1) of this config, through the parameter registry."""
        values = design_values(lambda section, key: getattr(getattr(self, section) or WindowConfig(), key))
        values["isolator"] = None if self.isolator is None else self.isolator.to_isolator()
        return Design(drag=self.drag.curve, ramp_shape=self.drive.ramp_shape,
                      bearing_life_exponent=self.bearing.life_exponent, drag_from_mass=forward_by_mass(self),
                      **values)

    def to_dict(self) -> dict:
        """The resolved config, JSON-ready: defaults filled in, the window the run uses,
        the drag table's absolute path. Validating it again gives the same design."""
        out = self.model_dump(mode="json")
        design = self.to_design()
        out["window"] = {"start_s": float(design.window_start[0]), "end_s": float(design.window_end[0])}
        return out


__all__ = ["DesignConfig"]
