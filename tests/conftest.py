"""Shared fixtures: small helpers to build cases from nested changes."""

from __future__ import annotations

from typing import Any

import pytest

from towcable.case import Case, builtin_case


def case_with(**sections: dict[str, Any]) -> Case:
    """Table 1 with some sections changed, e.g. ``case_with(tow={"speed": 60.0})``."""
    return builtin_case().updated(sections)


@pytest.fixture
def table1() -> Case:
    return builtin_case()
