"""The parameters a task file may set with ``param``: names, types, defaults (Table 1 of the paper)."""

from __future__ import annotations

from collections.abc import Mapping

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ktdsl.errors import KtError

ORDERED = (("lambda_min", "lambda_max"), ("r_min", "r_max"))
"""Pairs of params whose first must stay below its second."""


class Params(BaseModel):
    """Every tunable of the system. Defaults are the paper's Table 1 unless noted."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    proximity_radius: float = Field(0.12, gt=0, description="Radius r of an object's proximity sphere, m.")
    dmp_stiffness: float = Field(70.0, gt=0, description="DMP stiffness K; damping is 2*sqrt(K).")
    lambda_max: float = Field(1.0, gt=0, description="Longest behaviour monitoring period, s.")
    lambda_min: float = Field(0.1, gt=0, description="Shortest behaviour monitoring period, s.")
    r_max: float = Field(2.0, ge=0, description="Distance at and beyond which the period is lambda_max, m.")
    r_min: float = Field(0.0, ge=0, description="Distance at and below which the period is lambda_min, m.")
    magnitude_increment: float = Field(1.0, ge=0, description="k: magnitude gained per accomplished child.")
    cue_gain: float = Field(1.0, ge=0, description="Magnitude added to behaviours whose target is cued (ours).")
    exec_speed: float = Field(
        0.25, gt=0, description="Commanded Cartesian speed of far-object motions, m/s (ours; 0 keeps the DS)."
    )
    goal_tolerance: float = Field(0.01, gt=0, description="Position error under which a segment is done, m.")
    min_segment_duration: float = Field(
        0.3, ge=0, description="Motion segments shorter than this are merged into a neighbour, s (ours)."
    )
    perception_rate: float = Field(30.0, gt=0, description="Object pose updates per second, Hz.")
    pickup_put_back: float = Field(
        0.0,
        ge=0,
        le=1,
        description="1: the way back before an open near a carried object's pickup place is learned in the frame "
        "of that place; 0: in the frame of the sphere it lies in (ours).",
    )

    @classmethod
    def names(cls) -> list[str]:
        return list(cls.model_fields)

    @classmethod
    def check_values(cls, values: Mapping[str, float]) -> None:
        """Raise :class:`KtError` for an unknown name or a value its field refuses (``ORDERED`` is checked later)."""
        names = cls.names()
        unknown = [name for name in values if name not in names]
        if unknown:
            raise KtError(f"unknown param(s) {', '.join(unknown)}; valid names: {', '.join(names)}")
        try:
            cls.model_validate(values)
        except ValidationError as error:
            problem = error.errors()[0]
            raise KtError(f"param {problem['loc'][0]} = {problem['input']!r}: {problem['msg'].lower()}") from None

    def overridden(self, values: Mapping[str, float]) -> Params:
        """These params with ``values`` in place of theirs, from outside any task file (``kt bench sweep``).

        Raises :class:`KtError` naming the bad name or value; the file on disk is never touched.
        """
        self.check_values(values)
        merged = Params.model_validate({**self.model_dump(), **values})
        for low, high in ORDERED:
            if getattr(merged, low) >= getattr(merged, high):
                raise KtError(f"param {low} ({getattr(merged, low)}) must be below {high} ({getattr(merged, high)})")
        return merged
