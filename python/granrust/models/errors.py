"""Errors raised by :mod:`granrust.models`.

Every error is a :class:`ValueError` subclass whose message names the offending argument.
"""
from __future__ import annotations

import math

__all__ = ["ModelError", "UnstableDriftError", "FitError"]


class ModelError(ValueError):
    """A model was given an invalid argument (the message names it)."""


class UnstableDriftError(ModelError):
    """The drift matrix of an Ornstein–Uhlenbeck process has an eigenvalue with Re λ ≤ 0,
    so the process has no stationary state."""


class FitError(ModelError):
    """A fit could not be set up from the data given (too few points, non-positive spectrum...)."""


def positive(name: str, value: float) -> float:
    """``value`` as a float, or a ModelError naming ``name`` unless it is finite and > 0."""
    value = float(value)
    if not (value > 0 and math.isfinite(value)):
        raise ModelError(f"{name} must be positive and finite, got {value}")
    return value


def non_negative(name: str, value: float) -> float:
    """``value`` as a float, or a ModelError naming ``name`` unless it is finite and >= 0."""
    value = float(value)
    if not (value >= 0 and math.isfinite(value)):
        raise ModelError(f"{name} must be non-negative and finite, got {value}")
    return value
