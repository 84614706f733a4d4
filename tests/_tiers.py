"""Test tiers: the default tier samples a table of cases, the slow tier (``pytest -m slow``) runs the rest.

The default tier must stay a few minutes on 2 cores, so a table of physics cases contributes every
``every``-th row to it (the first row included); the other rows are marked ``slow`` and run in the
long validation tier.  Both tiers together cover every row.
"""

from __future__ import annotations

import pytest


def sample(cases, every: int):
    """``cases`` as ``pytest.param`` objects, all but every ``every``-th one marked ``slow``.

    A case that is a tuple is unpacked into the test's arguments; anything else is one argument; a case that
    is already a ``pytest.param`` (a table that is not there, skipped with its reason) keeps its values, marks
    and id.
    """
    params = []
    for i, case in enumerate(cases):
        tier = () if i % every == 0 else (pytest.mark.slow,)
        if isinstance(case, type(pytest.param(None))):
            params.append(pytest.param(*case.values, marks=(*case.marks, *tier), id=case.id))
            continue
        values = case if isinstance(case, tuple) else (case,)
        params.append(pytest.param(*values, marks=tier))
    return params
