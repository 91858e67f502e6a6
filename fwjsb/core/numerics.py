"""Small numerical helpers shared by the metrics of every law."""

from __future__ import annotations

import math

import numpy as np


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else math.nan


def max_abs(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if x.size else math.nan
