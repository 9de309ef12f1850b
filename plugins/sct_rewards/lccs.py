"""Longest contiguous common subsequence of two plans (the SCT_LCCS reward)."""

from __future__ import annotations

from collections.abc import Sequence

from sct_sdk.model import Step


def _key(step: Step) -> tuple[str, ...]:
    """A step as compared: lower-case name and arguments (PDDL is case-insensitive)."""
    return (step.name.lower(), *(a.lower() for a in step.args))


def lccs_length(plan: Sequence[Step], reference: Sequence[Step]) -> int:
    """Length of the longest run of consecutive steps that occurs in both plans."""
    a = [_key(s) for s in plan]
    b = [_key(s) for s in reference]
    best = 0
    previous = [0] * (len(b) + 1)
    for x in a:
        current = [0] * (len(b) + 1)
        for j, y in enumerate(b, 1):
            if x == y:
                current[j] = previous[j - 1] + 1
                best = max(best, current[j])
        previous = current
    return best


def lccs_ratio(plan: Sequence[Step], reference: Sequence[Step]) -> float:
    """``lccs_length / len(reference)``; an empty reference scores 1.0 for an empty plan, else 0.0."""
    if not reference:
        return 1.0 if not plan else 0.0
    return lccs_length(plan, reference) / len(reference)
