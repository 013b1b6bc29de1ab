"""Bottom-up attentional regulation: the monitoring period of Eq. 1."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ktdsl.grammar.params import Params


@dataclass(frozen=True)
class Monitoring:
    """Eq. 1: λ = g(σ), saturating at λ_min for σ ≤ r_min and at λ_max for σ ≥ r_max, linear between."""

    lambda_min: float
    lambda_max: float
    r_min: float
    r_max: float

    @classmethod
    def from_params(cls, params: Params) -> Monitoring:
        return cls(params.lambda_min, params.lambda_max, params.r_min, params.r_max)

    @property
    def alpha(self) -> float:
        """Slope of the linear part, s/m; 0 when r_max ≤ r_min (a step at r_min)."""
        span = self.r_max - self.r_min
        return (self.lambda_max - self.lambda_min) / span if span > 0 else 0.0

    @property
    def beta(self) -> float:
        return self.lambda_min - self.alpha * self.r_min

    def period(self, sigma: float) -> float:
        """λ for one distance σ (m), in seconds."""
        if sigma <= self.r_min:
            return self.lambda_min
        if sigma >= self.r_max:
            return self.lambda_max
        return self.alpha * sigma + self.beta

    def periods(self, sigma: np.ndarray) -> np.ndarray:
        """λ for distances ``sigma``, shape (n,) → shape (n,).

        With λ_min ≤ λ_max the line is increasing, so clipping it to [λ_min, λ_max] is Eq. 1 exactly.
        """
        if self.r_max <= self.r_min:
            return np.where(sigma <= self.r_min, self.lambda_min, self.lambda_max)
        lo, hi = sorted((self.lambda_min, self.lambda_max))
        return np.minimum(np.maximum(self.alpha * sigma + self.beta, lo), hi)
