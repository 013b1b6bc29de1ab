"""Contacts in a placed world: which top-level bodies intersect, and how deeply."""

from __future__ import annotations

import mujoco

from ktdsl.robot.sim.world import World


def penetrations(world: World, tolerance: float = 1e-3) -> tuple[tuple[str, str, float], ...]:
    """Contacts deeper than ``tolerance`` m between different top-level bodies, particles aside.

    Returns (body, body, depth) triples sorted by name: an empty tuple means nothing intersects.
    Welded pairs (the cap on its bottle) are excluded from collision by the scene and never appear.
    """
    model, data = world.model, world.data
    particles = {name for names in world.particles.values() for name in names}
    base = world.robot.base_body
    found: dict[tuple[str, str], float] = {}
    for contact in data.contact[: data.ncon]:
        if contact.dist > -tolerance:
            continue
        roots = sorted(_owner(model, model.geom_bodyid[g], base) for g in (contact.geom1, contact.geom2))
        if roots[0] == roots[1] or particles & set(roots):
            continue
        key = (roots[0], roots[1])
        found[key] = max(found.get(key, 0.0), -float(contact.dist))
    return tuple((a, b, depth) for (a, b), depth in sorted(found.items()))


def _owner(model: mujoco.MjModel, body: int, base_body: str) -> str:
    """The top-level body that ``body`` belongs to, or ``arm`` for the arm (which hangs off the pedestal)."""
    while model.body_parentid[body] > 0:
        if model.body(body).name == base_body:
            return "arm"
        body = model.body_parentid[body]
    return model.body(body).name or "world"
