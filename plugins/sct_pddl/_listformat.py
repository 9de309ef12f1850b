"""The list-format writers under the names ``sct_pddl`` exports them by."""

from sct_sdk.listformat import format_plan as format_plan_list
from sct_sdk.listformat import format_state as format_state_list

__all__ = ["format_plan_list", "format_state_list"]
