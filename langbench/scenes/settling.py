"""Decide which proposed scenes need simulating, settle only those, and turn proposals into placed scenes.

Objects are proposed exactly at rest (scenes/placement.py), so a scene whose objects all rest inside
their flat regions at poses with a tipping margin, with footprints CONTACT_MARGIN apart, is already
settled and is accepted as proposed. Otherwise only the objects that may move are simulated (the rest
static), and any that falls, tips or moves beyond a tolerance rejects the scene.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from langbench.errors import Rejection, RejectionReason
from langbench.domain import ObjectRequest
from langbench.scenes.furniture import SupportRegion
from langbench.scenes.house import House, ReceptaclePlacement
from langbench.scenes.physics import SETTLE_STEPS, BodySpec, PhysicsWorld, Settled
from langbench.scenes.placement import Footprint, Proposal, propose, resting_height
from langbench.world import Catalogue

MOVE_TOLERANCE = 0.02  # metres an object may shift while settling
TILT_TOLERANCE = 15.0  # degrees an object may tilt while settling
FALL_DEPTH = 0.02  # metres below its start that count as having fallen
REST_SPEED = 0.05  # m/s: anything faster at the end of settling is still on its way somewhere
CONTACT_MARGIN = 0.005  # metres: objects whose footprints come closer may touch, so they are simulated


class SettleReason(str, enum.Enum):
    """Why a scene was simulated rather than accepted as placed (the manifest counts each)."""

    OFF_REGION = "not_at_rest_on_its_region"
    CONTACT = "objects_within_contact_margin"
    NO_MARGIN_POSE = "rest_pose_without_tipping_margin"
    ALL = "every_scene_simulated"  # asked for (settle_all): the design before rest poses, kept as a check


AT_REST = "accepted_at_rest"  # the manifest's count of scenes accepted without simulation

@dataclass(frozen=True, slots=True)
class PlacedObject:
    """An object of an episode at its settled pose, on or in `receptacle` (on its support `region`)."""

    object_id: str
    category: str
    receptacle: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    region: str = ""


@dataclass(frozen=True, slots=True)
class PlacedScene:
    house_id: str
    objects: tuple[PlacedObject, ...]

def instability(result: Settled) -> tuple[RejectionReason, str] | None:
    """Why a settled body is not at rest where it was put (reason and how much), or None when it is."""
    if result.drop > FALL_DEPTH:
        return RejectionReason.FELL, f"fell {result.drop:.3f} m"
    if result.tilt > TILT_TOLERANCE:
        return RejectionReason.TIPPED, f"tilted {result.tilt:.0f} degrees"
    if result.drift > MOVE_TOLERANCE or result.speed > REST_SPEED:
        return RejectionReason.MOVED, f"moved {result.drift:.3f} m, still at {result.speed:.2f} m/s"
    return None


def _rests_on_region(region: SupportRegion | None, where: ReceptaclePlacement, proposal: Proposal, footprint: Footprint) -> bool:
    """Whether the proposal's footprint lies within its region and its height is that of resting on it."""
    if region is None or proposal.position[2] != resting_height(region.z, proposal.height):
        return False
    cos, sin = math.cos(where.yaw), math.sin(where.yaw)
    dx, dy = proposal.position[0] - where.x, proposal.position[1] - where.y
    local_x, local_y = cos * dx + sin * dy, cos * dy - sin * dx
    turn_cos, turn_sin = abs(footprint.cos * cos + footprint.sin * sin), abs(footprint.sin * cos - footprint.cos * sin)
    extent_x = turn_cos * proposal.half[0] + turn_sin * proposal.half[1]
    extent_y = turn_sin * proposal.half[0] + turn_cos * proposal.half[1]
    slack = 1e-4  # stored positions are rounded to 0.1 mm
    return (abs(local_x - region.cx) <= region.half_x - extent_x + slack
            and abs(local_y - region.cy) <= region.half_y - extent_y + slack)


def needs_settling(house: House, proposals: Sequence[Proposal]) -> tuple[SettleReason | None, frozenset[int]]:
    """Why a proposed scene must be simulated, and which of its objects (by index): (None, {}) when it is
    already at rest: every object resting on its flat region at a pose with a tipping margin, its footprint
    CONTACT_MARGIN from all others."""
    off_region, no_margin = set(), set()
    by_region: dict[tuple[str, str], list[tuple[int, Footprint]]] = {}
    for i, p in enumerate(proposals):
        footprint = Footprint.of(p.position[0], p.position[1], p.half[0], p.half[1], p.yaw, CONTACT_MARGIN)
        where = house.receptacles[p.receptacle]
        region = next((r for r in where.regions if r.name == p.region), None)
        if not _rests_on_region(region, where, p, footprint):
            off_region.add(i)
        if not p.margin:
            no_margin.add(i)
        by_region.setdefault((p.receptacle, p.region), []).append((i, footprint))
    touching: set[int] = set()
    for members in by_region.values():
        for k, (i, a) in enumerate(members):
            for j, b in members[k + 1:]:
                if a.overlaps(b):
                    touching.update((i, j))
    # every object at risk moves, whichever reason names the scene: the others stay static bodies
    groups = ((SettleReason.OFF_REGION, off_region), (SettleReason.NO_MARGIN_POSE, no_margin), (SettleReason.CONTACT, touching))
    reason = next((why for why, members in groups if members), None)
    return reason, frozenset(off_region | no_margin | touching)


@dataclass(frozen=True, slots=True)
class Settlement:
    """What became of a proposed scene: placed (or the Rejection of its first unstable object), and why it was simulated (None: it was not)."""

    outcome: PlacedScene | Rejection
    simulated: SettleReason | None


def settle_scenes(catalogue: Catalogue, scenes: Sequence[tuple[House, Sequence[Proposal]]], physics: PhysicsWorld,
                  steps: int = SETTLE_STEPS, settle_all: bool = False) -> list[Settlement]:
    """Accept each scene that is already at rest as placed; settle the others in one go, only their objects that may move dynamic.

    `settle_all` simulates every scene with every object dynamic (the design before rest poses).
    """
    decisions = [(SettleReason.ALL, frozenset(range(len(proposals)))) if settle_all else needs_settling(house, proposals)
                 for house, proposals in scenes]
    simulate = [k for k, (reason, _) in enumerate(decisions) if reason is not None]
    bodies = [(scenes[k][0], [BodySpec(p.category, p.receptacle, p.position, p.orientation, i in decisions[k][1])
                              for i, p in enumerate(scenes[k][1])]) for k in simulate]
    results = dict(zip(simulate, physics.settle_many(catalogue, bodies, steps))) if bodies else {}
    settlements = []
    for k, (house, proposals) in enumerate(scenes):
        reason, moving = decisions[k]
        settlements.append(Settlement(_outcome(house, proposals, results.get(k), moving), reason))
    return settlements


def _outcome(house: House, proposals: Sequence[Proposal], results: Sequence[Settled] | None, moving: frozenset[int]) -> PlacedScene | Rejection:
    """The placed scene: simulated objects where they settled, the others as placed; or the first unstable object's Rejection."""
    objects = []
    for i, proposal in enumerate(proposals):
        position, orientation = proposal.position, proposal.orientation
        if results is not None and i in moving:
            problem = instability(results[i])
            if problem is not None:
                return Rejection(problem[0], f"{proposal.object_id} {problem[1]}")
            position, orientation = results[i].position, results[i].orientation
        objects.append(PlacedObject(proposal.object_id, proposal.category, proposal.receptacle, position, orientation, proposal.region))
    return PlacedScene(house.house_id, tuple(objects))


def settle(house: House, catalogue: Catalogue, proposals: Sequence[Proposal], physics: PhysicsWorld, steps: int = SETTLE_STEPS,
           settle_all: bool = False) -> PlacedScene:
    """settle_scenes for one scene; the first object that fell, tipped or moved rejects it."""
    outcome = settle_scenes(catalogue, [(house, proposals)], physics, steps, settle_all)[0].outcome
    if isinstance(outcome, Rejection):
        raise outcome
    return outcome


def sample_scene(
    house: House,
    catalogue: Catalogue,
    requests: Sequence[ObjectRequest],
    clutter_categories: Sequence[str],
    clutter_count: int,
    rng: np.random.Generator,
    physics: PhysicsWorld,
) -> PlacedScene:
    """Sample a populated scene and settle it: Rejection(RejectionReason.X) when no room or unstable."""
    proposals = propose(house, catalogue, requests, clutter_categories, clutter_count, rng, physics.shapes(catalogue))
    return settle(house, catalogue, proposals, physics)
