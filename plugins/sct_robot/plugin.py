"""Registers the ``tabletop`` domain and the perception backends of ``sct_robot``."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_domain_sources(register):
    from .domain import TabletopDomain

    register(TabletopDomain())


@hookimpl
def sct_register_perception_backends(sct, register):
    from .rule import RulePerception
    from .vlm import VlmPerception

    register(RulePerception(sct))
    register(VlmPerception(sct))


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "robot", "sct_robot.cli:robot_group",
        "Robots: execute plans (PyBullet, UR5e, VLA), perceive scenes, the robot experiment."))
