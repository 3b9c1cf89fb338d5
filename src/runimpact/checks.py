"""Validation of scalar arguments, shared by the library's modules.

Each function returns the value as ``float`` or raises ``ValueError`` whose
message begins with the parameter's name.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["number", "positive", "nonnegative", "finite"]


def number(name: str, value) -> float:
    """``value`` as float; ``ValueError`` naming ``name`` if it is not a number.

    Booleans are refused (``True`` is not a mass of 1 kg), and so is None.
    """
    if value is None or isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None


def positive(name: str, value) -> float:
    """A positive finite number."""
    v = number(name, value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def nonnegative(name: str, value) -> float:
    """A non-negative finite number."""
    v = number(name, value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be non-negative and finite, got {value!r}")
    return v


def finite(name: str, value) -> float:
    """A finite number."""
    v = number(name, value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v
