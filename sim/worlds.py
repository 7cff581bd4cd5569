"""Named worlds: frozen, documented parameter sets of the cell and the dataset's grasp sampler,
chosen everywhere by one option, ``--world NAME`` (issue 21).

A world fixes what the paper's text leaves open and a lab would otherwise set by hand: the shake
protocol, the grip, the contact, and how the dataset draws its grasps. Every output that depends
on it records its name (dataset attribute ``world``, config JSON, report). A world is the same
for every object: nothing in it is per object.

- ``text``: the cell this project built from the paper's text alone (until issue 21 the only
  one): the fast protocol (``ProtocolConfig()``: 0.12 m end-effector moves in 0.3 s, wrist-1 and
  wrist-2 oscillations of 0.15 and 0.08 rad at 2 Hz, each read after the arm settled) and the
  project's own grasp sampler (85 % along the object, 75 % across it: ``datagen/sampling.py``).
- ``paper``: the authors' protocol as their published code commands it
  (``ProtocolConfig.authors()``; their repository's ``tactile_prior/tactile_prior.py`` and
  ``ur5.py``): a ``movel`` lift at 0.3 m/s^2 and 0.3 m/s and a 2 s wait, then vertical strokes of
  the UR controller's trapezoidal profile at 3 m/s^2 and 1.8 m/s (up 200 mm, then 276 mm down and
  up, twice), then ``movej`` swings of wrist 2 by +40 and -46 deg about the top-down pose at
  5 rad/s^2 and 3 rad/s (twice), the strip read on arrival at the top and at +40 deg; and the
  authors' dataset sampler (a pixel uniform over the object's mask, the fingers across the
  principal axis of the 40 x 40 px window around it). A 30 N grip (``PAPER_GRIP_FORCE_N``,
  fitted to the published labels) and the materials' pad friction (docs/design-notes/worlds.md).
- ``harsh``: ``paper`` with the pads' sliding friction scaled by 0.7 (worn or dusty pads): a
  world where held grasps slip more, for the question where prior tactile knowledge can pay.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from bayesgrasp.core.errors import UnknownNameError
from bayesgrasp.sim.cell import CellConfig
from bayesgrasp.sim.protocol import ProtocolConfig

SAMPLERS = ("text", "authors")
"""The dataset grasp samplers a world can name (``bayesgrasp.datagen.sampling``)."""


@dataclass(frozen=True)
class World:
    """A named world: ``cell`` (the full cell configuration) and ``sampler`` (the dataset's
    grasp sampler, one of ``SAMPLERS``); ``summary`` is the one line ``--help`` lists."""

    name: str
    summary: str
    cell: CellConfig
    sampler: str

    def __post_init__(self) -> None:
        if self.sampler not in SAMPLERS:
            raise ValueError(f"world {self.name!r}: sampler {self.sampler!r} is not one of {SAMPLERS}")

    def to_dict(self) -> dict:
        return {"name": self.name, "summary": self.summary, "sampler": self.sampler, "cell": self.cell.to_dict()}


DEFAULT_WORLD = "text"


PAPER_GRIP_FORCE_N = 30.0
"""The ``paper`` world's grip force per pad [N]: the authors' code closes through digital outputs
and gives none; fitted (``benchmarks.fit_world``, 13 evaluations of 200-grasp known datasets over
20-40 N x pad friction 0.9-1.4) to the published training labels: 30 N and the materials' own
friction were the best (10.7 points mean difference; 20 N: 14.9, 40 N: 17.6)."""


PAPER_TIMESTEP_S = 0.001
PAPER_PAD_SOLREF = (0.002, 1.0)
"""The ``paper`` world's step [s] and the pads' contact time constant [s] (and damping ratio):
half the ``text`` world's 2 ms and 4 ms (MuJoCo's lower bound for the time constant is twice the
step). Why (docs/design-notes/worlds.md, "Centred grasps walk"): under the authors' wrist swings a
centred grasp held 10 times below its friction limit walked 1.3 mm along the strip pad with the
4 ms pads (the cyclic load across the pads, 2-3 N each swing, ratchets a soft contact; Coulomb
friction would not let it move), the strip's load crossed from one taxel to the next and eq. 1
called centred grasps slippery (0 of 5 centred flashlight grasps stable, 3 of 5 metal bar and
screw). With the 2 ms pads the walk halves and 25 of 25 centred grasps of the five known objects
are stable. It is solver accuracy, the same for every object; it costs about 2.4 times the CPU
time of a trial."""


def _paper() -> World:
    cell = CellConfig(protocol=ProtocolConfig.authors())
    return World(
        "paper",
        "the authors' protocol (movel strokes 3 m/s^2, wrist-2 swings +40/-46 deg at 5 rad/s^2, reads on arrival), "
        "their grasp sampler, 30 N grip (fitted), 1 ms steps and 2 ms pads",
        dataclasses.replace(
            cell,
            gripper=dataclasses.replace(cell.gripper, grip_force_n=PAPER_GRIP_FORCE_N, pad_solref=PAPER_PAD_SOLREF),
            physics=dataclasses.replace(cell.physics, timestep_s=PAPER_TIMESTEP_S),
        ),
        "authors",
    )


def _harsh() -> World:
    paper = _paper()
    gripper = dataclasses.replace(paper.cell.gripper, pad_friction_scale=0.7)
    return World(
        "harsh",
        "paper with the pads' sliding friction x 0.7 (worn pads): held grasps slip more",
        dataclasses.replace(paper.cell, gripper=gripper),
        "authors",
    )


_BUILDERS = {
    "text": lambda: World(
        "text",
        "the cell built from the paper's text (fast protocol: 0.12 m moves, 2 Hz wrist oscillations) and "
        "this project's sampler",
        CellConfig(),
        "text",
    ),
    "paper": _paper,
    "harsh": _harsh,
}

WORLD_NAMES = tuple(_BUILDERS)


def check_world_name(name: str) -> str:
    """``name`` if it names a world; UnknownNameError naming the valid ones (the configs that
    carry a world name check it with this, without building the world's cell)."""
    if name not in _BUILDERS:
        raise UnknownNameError(f"unknown world {name!r}; valid worlds: {', '.join(WORLD_NAMES)}")
    return name


def get_world(name: str) -> World:
    """The world ``name``; UnknownNameError naming the valid ones."""
    return _BUILDERS[check_world_name(name)]()


def worlds_help() -> str:
    """The worlds and their summaries in one paragraph, for ``--help``."""
    return "; ".join(f"{n}: {get_world(n).summary}" for n in WORLD_NAMES)
