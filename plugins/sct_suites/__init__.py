"""sct_suites: the paper's evaluation suites as a plugin.

Blocksworld Classic, Hard (stack, unstack, reorder) and Align, and the unseen suites Prepare
Experiment, Reorganize Room and Machine Parts Assembly: seeded, reproducible tasks whose plan
lengths are certified optimal, exported as PDDL and in the paper's list format.
See docs/suites.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

#: the suite types of ``sct_sdk.suites``, re-exported (through ``_sdk``) on first use
_EXPORTS = dict.fromkeys(("PAPER_BUCKETS", "Bucket", "CertifiedTask", "Suite", "SuiteTask", "TaskFamily", "bucket_of"),
                         "_sdk")

if TYPE_CHECKING:
    from sct_sdk.suites import PAPER_BUCKETS, Bucket, CertifiedTask, Suite, SuiteTask, TaskFamily, bucket_of

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)


def get_suite(name: str) -> Suite:
    """A built-in suite by name (``SctError`` listing the names for an unknown one)."""
    from sct_sdk.errors import SctError

    from .catalog import SUITES

    for suite in SUITES:
        if suite.name == name:
            return suite
    raise SctError(f"unknown suite '{name}' (available: {', '.join(s.name for s in SUITES)})")


def build_suite(name: str, n: int | None = None, seed: int = 0, **options) -> list[SuiteTask]:
    """The tasks of suite ``name``: each with its certified optimal plan, length and bucket.

    ``options``: ``min_length``, ``max_length``, ``bucket`` (a label such as ``"30+"``).
    """
    suite = get_suite(name)
    if options:
        suite = suite.with_options(**options)
    return list(suite.tasks(n, seed))


__all__ = ["Bucket", "CertifiedTask", "PAPER_BUCKETS", "Suite", "SuiteTask", "TaskFamily", "bucket_of", "build_suite",
           "get_suite"]
