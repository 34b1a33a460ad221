"""What counts as a number in an input: a real number of Python or NumPy, of any width."""

from __future__ import annotations

import numbers

import numpy as np


def as_real(value) -> float | None:
    """``value`` as a float when it is a real number (``int``, ``float``, a NumPy integer or
    floating scalar, a 0-d array of one), else None: a boolean, a text or a container is not a
    number. An integer too large for a float gives ``inf`` (which a finiteness check refuses)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        return None
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")
