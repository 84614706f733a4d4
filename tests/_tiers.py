"""Test tiers: the default tier samples a table of cases, the slow tier (``pytest -m slow``) runs the rest.

The default tier must stay a few minutes on 2 cores, so a table of physics cases contributes every
``every``-th row to it (the first row included); the other rows are marked ``slow`` and run in the
long validation tier.  Both tiers together cover every row.
"""

from __future__ import annotations

import pytest


def sample(cases, every: int):
    """``cases`` as ``pytest.param`` objects, all but every ``every``-th one marked ``slow``.

    A case that is a tuple is unpacked into the test's arguments; anything else is one argument.
    """
    params = []
    for i, case in enumerate(cases):
        values = case if isinstance(case, tuple) else (case,)
        params.append(pytest.param(*values, marks=() if i % every == 0 else (pytest.mark.slow,)))
    return params
