"""The built-in domains and suites."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from typing import Any

from sct_sdk.errors import SctError
from sct_sdk.model import Domain
from sct_sdk.suites import Suite

from .assembly_family import AssemblyFamily
from .blocks_families import AlignFamily, BlocksFamily
from .lab_family import LabFamily
from .room_family import RoomFamily

DOMAIN_FILES = (
    "blocksworld.pddl", "blocksworld-align.pddl", "reorganize-room.pddl",
    "machine-parts-assembly.pddl", "prepare-experiment.pddl",
)


def domain_text(filename: str) -> str:
    """The PDDL text of a built-in domain file."""
    if filename not in DOMAIN_FILES:
        raise SctError(f"no built-in domain file '{filename}' (available: {', '.join(DOMAIN_FILES)})")
    return resources.files("sct_suites").joinpath("domains", filename).read_text(encoding="utf-8")


@dataclass(frozen=True)
class BuiltinDomain:
    """``DomainSource`` for one of the PDDL domains shipped with the suites."""

    filename: str

    @property
    def name(self) -> str:
        return self.filename.removesuffix(".pddl")

    def text(self) -> str:
        return domain_text(self.filename)

    def load_domain(self, **options: Any) -> Domain:
        from sct_pddl import parse_domain

        return parse_domain(self.text(), f"sct_suites/domains/{self.filename}")


STACK, UNSTACK, REORDER = BlocksFamily("stack"), BlocksFamily("unstack"), BlocksFamily("reorder")
#: the same kinds with 3-5 blocks (optimal lengths 2-16), the CPU default's training and held-out tasks
SMALL = tuple(BlocksFamily(kind, max_length=16, blocks=(3, 5)) for kind in ("stack", "unstack", "reorder"))

SUITES: tuple[Suite, ...] = (
    Suite("bw-classic", "Blocksworld Classic: stack, unstack and reorder; optimal lengths ~ N(10, 4) in 1-20",
          (STACK, UNSTACK, REORDER), distribution="normal", max_length=20),
    Suite("bw-small", "Blocksworld with 3-5 blocks: stack, unstack and reorder, every optimal length such "
                      "tasks have (2-16)", SMALL, distribution="natural", max_length=16),
    Suite("bw-small-gather", "Blocksworld with 3-5 blocks: random towers into one tower (training data for "
                             "tower building, which bw-small's 150 stack tasks are too few to teach)",
          (BlocksFamily("gather", max_length=16, blocks=(3, 5)),), distribution="natural", max_length=16),
    Suite("bw-hard", "Blocksworld Hard: stack, unstack and reorder; lengths up to 60, balanced over buckets",
          (STACK, UNSTACK, REORDER)),
    Suite("bw-hard-stack", "Blocksworld Hard, stack: table blocks into one tower (stack-200)", (STACK,)),
    Suite("bw-hard-unstack", "Blocksworld Hard, unstack: towers onto the table (unstack-200)", (UNSTACK,)),
    Suite("bw-hard-reorder", "Blocksworld Hard, reorder: random towers into random towers (reorder-200)", (REORDER,)),
    Suite("bw-align", "Blocksworld Align: reorder plus aligned goals reached by rotate (align-200)", (AlignFamily(),)),
    Suite("prepare-experiment", "Unseen: retrieve lab equipment onto the experiment bench and set it up",
          (LabFamily(),)),
    Suite("reorganize-room", "Unseen: put household items where they belong, packing some into containers",
          (RoomFamily(),)),
    Suite("machine-parts-assembly", "Unseen: dig machining parts out of piles and assemble them in order",
          (AssemblyFamily(),)),
)

BUILTIN_DOMAINS = tuple(BuiltinDomain(f) for f in DOMAIN_FILES)
