"""Skill maps: what each action of a domain does with the arm, and what each predicate means
geometrically.  One TOML file per domain (``skillmaps/<domain>.toml`` for the built-ins, or the
file a scene names):

    [roles]                     # unary predicates that give an object its part in the scene
    fixture = ["table"]
    container = ["container"]
    robot = ["robot"]           # every other object is an object the arm moves
    [actions]                   # a skill and its arguments, by the action's parameter names
    pick-up = { skill = "pick", object = "?b" }
    stack = { skill = "place", object = "?b1", onto = "?b2" }
    [predicates]                # a geometric relation; the rest are tracked, set by the skills
    on-table = { relation = "on", support = ["fixture"] }
    mounted = { relation = "on", support = ["fixture"], when = "installed" }

Skills: ``pick`` (object), ``place`` (object, onto), ``place-beside`` (object, beside, onto),
``open`` / ``close`` (container), ``press`` (object), ``hover`` (object, over).  Relations:
``on`` (the first argument, of one of the ``args`` roles, rests on the second, of one of the
``support`` roles), ``clear`` (nothing rests on it), ``held``, ``hand-free``, ``beside`` (the first stands next to the
second, on its +y side), ``alone`` (nothing stands next to it), ``open``, ``closed``.  ``when``
/ ``unless`` name a tracked predicate of the first argument that must (not) hold too.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from sct_sdk.configs import read_config_file
from sct_sdk.errors import SctError
from sct_sdk.model import Domain, Task

from .vocabulary import perceivable_predicates

#: each skill and the arguments it takes
SKILLS = {
    "pick": ("object",), "place": ("object", "onto"), "place-beside": ("object", "beside", "onto"),
    "open": ("container",), "close": ("container",), "press": ("object",), "hover": ("object", "over"),
}
#: each relation and the arity of the predicates it can stand for
RELATIONS = {"on": 2, "clear": 1, "held": 2, "hand-free": 1, "beside": 2, "alone": 1, "open": 1, "closed": 1}
ROLES = ("fixture", "container", "object")


@dataclass(frozen=True)
class ActionSkill:
    """The skill one action stands for: ``args`` maps each of the skill's arguments to the
    index of the action parameter that fills it."""

    skill: str
    args: dict[str, int]


@dataclass(frozen=True)
class Relation:
    """What a perceivable predicate means geometrically."""

    relation: str
    support: tuple[str, ...] = ROLES  # ``on``: the roles the second argument may have
    args: tuple[str, ...] = ("object", "container")  # the roles the (first) argument may have
    when: str | None = None
    unless: str | None = None


@dataclass(frozen=True)
class SkillMap:
    """A domain's skill map (see the module docstring)."""

    domain: str
    roles_by_predicate: dict[str, str]  # unary predicate -> fixture | container | robot
    actions: dict[str, ActionSkill]
    relations: dict[str, Relation]
    tracked: tuple[str, ...]  # perceivable predicates no relation stands for
    source: str

    def roles(self, task: Task) -> dict[str, str]:
        """Every object of ``task`` -> fixture, container, robot or object."""
        out = {name: "object" for name in task.objects}
        for atom in task.problem.init:
            role = self.roles_by_predicate.get(atom.predicate)
            if role is not None and len(atom.args) == 1 and atom.args[0] in out:
                out[atom.args[0]] = role
        return out


def load_skill_map(domain: Domain, path: Path | None = None) -> SkillMap:
    """The skill map of ``domain``: ``path``, or the built-in one of its name."""
    if path is None:
        builtin = resources.files("sct_robot").joinpath("skillmaps", f"{domain.name}.toml")
        if not builtin.is_file():
            raise SctError(f"no skill map for the domain '{domain.name}': write one (docs/robot.md, \"Skill maps\") "
                           f"and name it in the scene file, skills = \"FILE.toml\"")
        path = Path(str(builtin))
    data = read_config_file(path)
    where = str(path)
    unknown = set(data) - {"roles", "actions", "predicates"}
    if unknown:
        raise SctError(f"{where}: unknown table '{sorted(unknown)[0]}' (allowed: roles, actions, predicates)")
    roles = _roles(data.get("roles", {}), where)
    actions = {name: _action(domain, name, value, f"{where}: actions.{name}")
               for name, value in data.get("actions", {}).items()}
    missing = [name for name in domain.actions if name not in actions]
    if missing:
        raise SctError(f"{where}: no skill for the action '{missing[0]}' of the domain '{domain.name}'")
    relations = {name: _relation(domain, name, value, f"{where}: predicates.{name}")
                 for name, value in data.get("predicates", {}).items()}
    tracked = tuple(p for p in perceivable_predicates(domain) if p not in relations)
    for name, relation in relations.items():
        for flag in (relation.when, relation.unless):
            if flag is not None and flag not in tracked:
                raise SctError(f"{where}: predicates.{name}: '{flag}' is not a tracked predicate of the domain "
                               f"(those are {', '.join(tracked) or 'none'})")
    return SkillMap(domain.name, roles, actions, relations, tracked, where)


def _roles(table: object, where: str) -> dict[str, str]:
    if not isinstance(table, dict):
        raise SctError(f"{where}: roles: expected a table, got {table!r}")
    out = {}
    for role, predicates in table.items():
        if role not in (*ROLES[:2], "robot"):
            raise SctError(f"{where}: roles.{role}: not a role (roles: fixture, container, robot)")
        for predicate in [predicates] if isinstance(predicates, str) else predicates:
            out[str(predicate)] = role
    return out


def _action(domain: Domain, name: str, value: object, where: str) -> ActionSkill:
    schema = domain.actions.get(name)
    if schema is None:
        raise SctError(f"{where}: the domain '{domain.name}' has no action '{name}'")
    if not isinstance(value, dict) or "skill" not in value:
        raise SctError(f"{where}: expected {{ skill = \"NAME\", ARGUMENT = \"?param\", ... }}, got {value!r}")
    skill = value["skill"]
    if skill not in SKILLS:
        raise SctError(f"{where}.skill: '{skill}' is not a skill (skills: {', '.join(SKILLS)})")
    parameters = [p.name for p in schema.parameters]
    args = {}
    for arg in SKILLS[skill]:
        if arg not in value:
            raise SctError(f"{where}: the skill '{skill}' needs '{arg}' (one of {', '.join(parameters)})")
        if value[arg] not in parameters:
            raise SctError(f"{where}.{arg}: '{value[arg]}' is not a parameter of '{name}' ({', '.join(parameters)})")
        args[arg] = parameters.index(value[arg])
    extra = set(value) - {"skill", *SKILLS[skill]}
    if extra:
        raise SctError(f"{where}: the skill '{skill}' takes no '{sorted(extra)[0]}' (it takes {', '.join(SKILLS[skill])})")
    return ActionSkill(skill, args)


def _relation(domain: Domain, name: str, value: object, where: str) -> Relation:
    predicate = domain.predicates.get(name)
    if predicate is None:
        raise SctError(f"{where}: the domain '{domain.name}' has no predicate '{name}'")
    value = {"relation": value} if isinstance(value, str) else value
    if not isinstance(value, dict) or value.get("relation") not in RELATIONS:
        raise SctError(f"{where}: expected a relation ({', '.join(RELATIONS)}), got {value!r}")
    relation = value["relation"]
    if RELATIONS[relation] != predicate.arity:
        raise SctError(f"{where}: '{name}' takes {predicate.arity} argument(s); the relation '{relation}' "
                       f"stands for predicates of {RELATIONS[relation]}")
    unknown = set(value) - {"relation", "support", "args", "when", "unless"}
    if unknown:
        raise SctError(f"{where}: unknown field '{sorted(unknown)[0]}' (fields: relation, support, args, when, unless)")
    fields = {}
    for key in ("support", "args"):
        if key in value:
            roles = tuple([value[key]] if isinstance(value[key], str) else value[key])
            bad = [r for r in roles if r not in ROLES]
            if bad:
                raise SctError(f"{where}.{key}: '{bad[0]}' is not a role ({', '.join(ROLES)})")
            fields[key] = roles
    return Relation(relation, **fields, when=value.get("when"), unless=value.get("unless"))
