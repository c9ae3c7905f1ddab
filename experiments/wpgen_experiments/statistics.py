"""Statistical comparison of two approaches' hypervolumes (the paper's RQ1/RQ2 tests).

Following Arcuri and Briand (ICSE 2011), as the paper does:

* **Mann–Whitney U** (two-sided, scipy's ``mannwhitneyu`` with its default
  ``method="auto"``: the exact distribution when a sample has at most 8 values
  and there are no ties, otherwise the normal approximation with tie and
  continuity correction) for significance at ``alpha = 0.05``;
* **Vargha–Delaney Â12** for the effect size: the probability that a run of A
  has a larger value than a run of B, ties counting one half.  Larger
  hypervolume is better, so Â12 > 0.5 means A is better;
* the **magnitude** classes of the paper (after Mangiafico 2016):
  negligible Â12 ∈ (0.44, 0.56); small (0.34, 0.44] ∪ [0.56, 0.64);
  medium (0.29, 0.34] ∪ [0.64, 0.71); large [0, 0.29] ∪ [0.71, 1].

>>> round(vargha_delaney_a12([3, 4, 5], [1, 2, 3]), 4)
0.9444
>>> magnitude(0.9444)
'large'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ALPHA", "MAGNITUDES", "NO_DIFFERENCE",
    "vargha_delaney_a12", "magnitude", "mann_whitney_u", "Comparison", "compare",
]

#: The significance level of the paper.
ALPHA = 0.05

#: The effect-size classes, from the weakest to the strongest.
MAGNITUDES = ("negligible", "small", "medium", "large")

#: What the paper's tables write when the difference is not significant.
NO_DIFFERENCE = "ND"


def _sample(name: str, values: Sequence[float]) -> np.ndarray:
    a = np.asarray(values, dtype=np.float64).ravel()
    if a.size == 0:
        raise ValueError(f"{name} is empty; a comparison needs at least one value per approach")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values: {a[~np.isfinite(a)].tolist()}")
    return a


def vargha_delaney_a12(a: Sequence[float], b: Sequence[float]) -> float:
    """Â12 = P(A > B) + ½ P(A = B) over all pairs of one value of ``a`` and one of ``b``.

    Computed from the mid-ranks of the pooled sample, ``(R_a / m - (m + 1) / 2) / n``
    (Vargha and Delaney 2000), which equals the pairwise definition exactly,
    ties included.  In [0, 1]; 0.5 means no tendency.
    """
    from scipy.stats import rankdata

    x = _sample("a", a)
    y = _sample("b", b)
    m, n = x.size, y.size
    ranks = rankdata(np.concatenate((x, y)))          # mid-ranks for ties
    r_a = float(np.sum(ranks[:m]))
    return (r_a / m - (m + 1) / 2.0) / n


def magnitude(a12: float) -> str:
    """The paper's strength class of an Â12 value (symmetric about 0.5).

    negligible (0.44, 0.56); small (0.34, 0.44] or [0.56, 0.64); medium
    (0.29, 0.34] or [0.64, 0.71); large [0, 0.29] or [0.71, 1].
    """
    a12 = float(a12)
    if not 0.0 <= a12 <= 1.0:
        raise ValueError(f"Â12 must be in [0, 1]; got {a12}")
    if 0.44 < a12 < 0.56:
        return "negligible"
    if 0.34 < a12 <= 0.44 or 0.56 <= a12 < 0.64:
        return "small"
    if 0.29 < a12 <= 0.34 or 0.64 <= a12 < 0.71:
        return "medium"
    return "large"


def mann_whitney_u(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """``(U_a, p)`` of the two-sided Mann–Whitney U test (scipy, ``method="auto"``).

    ``U_a`` counts the pairs in which the value of ``a`` is larger (ties ½), so
    ``U_a / (m n)`` is Â12.  Two samples of one and the same constant give p = 1.
    """
    from scipy.stats import mannwhitneyu

    x = _sample("a", a)
    y = _sample("b", b)
    pooled = np.concatenate((x, y))
    if np.all(pooled == pooled[0]):                     # no information at all: no difference
        return x.size * y.size / 2.0, 1.0
    res = mannwhitneyu(x, y, alternative="two-sided")
    return float(res.statistic), float(res.pvalue)


@dataclass(frozen=True)
class Comparison:
    """The comparison of approach ``a`` with approach ``b`` on one indicator (larger = better).

    n_a, n_b : number of runs.
    u : Mann–Whitney U of ``a``; p_value : two-sided.
    a12 : Vargha–Delaney Â12 of ``a`` over ``b``.
    significant : p_value < alpha.
    best : the name of the significantly better approach, or None.
    strength : :func:`magnitude` of ``a12`` when significant, else None.
    median_a, median_b : medians of the two samples.
    """

    a: str
    b: str
    n_a: int
    n_b: int
    u: float
    p_value: float
    a12: float
    alpha: float
    significant: bool
    best: str | None
    strength: str | None
    median_a: float
    median_b: float

    @property
    def best_label(self) -> str:
        """``best`` or ``"ND"`` (the paper's "no significant difference")."""
        return self.best if self.best is not None else NO_DIFFERENCE

    @property
    def strength_label(self) -> str:
        """``strength`` or ``"ND"``."""
        return self.strength if self.strength is not None else NO_DIFFERENCE


def compare(a_name: str, a: Sequence[float], b_name: str, b: Sequence[float], alpha: float = ALPHA) -> Comparison:
    """Compare two samples as the paper does (larger values are better).

    Significant when p < ``alpha``; then the better approach is A when Â12 > 0.5
    and B when Â12 < 0.5 (Â12 = 0.5 exactly with p < alpha cannot happen with
    the two-sided test on a symmetric statistic, and is reported as no winner).
    """
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1); got {alpha}")
    x = _sample(a_name, a)
    y = _sample(b_name, b)
    u, p = mann_whitney_u(x, y)
    a12 = vargha_delaney_a12(x, y)
    significant = p < alpha
    best = None
    if significant and a12 != 0.5:
        best = a_name if a12 > 0.5 else b_name
    return Comparison(
        a=a_name, b=b_name, n_a=int(x.size), n_b=int(y.size), u=u, p_value=p, a12=a12, alpha=alpha,
        significant=significant, best=best, strength=magnitude(a12) if best is not None else None,
        median_a=float(np.median(x)), median_b=float(np.median(y)),
    )
