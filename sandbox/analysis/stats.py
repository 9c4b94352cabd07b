"""The paper's within-subject statistics: Friedman, paired Wilcoxon with Holm, Kendall's W, d.

Data are a participants × conditions matrix (one value per participant and condition, e.g. the
mean completion time of that participant's successful trials in that condition). Rows with a
missing value (NaN) are dropped for the tests, as a paired analysis must.

* Friedman: chi² = 12 / (n k (k+1)) Σ_j R_j² − 3 n (k+1) with mid-ranks within each row and
  the usual tie correction; computed here so that it also works for k = 2 (where scipy refuses,
  and where it is equivalent to a two-sided sign test: report the paired Wilcoxon beside it).
  For k ≥ 3 it equals `scipy.stats.friedmanchisquare`.
* Kendall's W = chi² / (n (k − 1)) (the tie-corrected Friedman statistic), in [0, 1].
* Paired Wilcoxon signed-rank: `scipy.stats.wilcoxon` (two-sided, zero differences dropped);
  its statistic is min(R+, R−), the W the paper reports. Holm–Bonferroni over all pairs.
* Cohen's d for a pair: `d` = mean difference / sqrt((s_a² + s_b²) / 2) (d_av; the paper's
  reported values follow this convention) and `d_z` = mean difference / sd of the differences
  (the paired d). Both use ddof = 1.

Below the sizes where a statistic can mean anything, reports print `too_few(n)`, "– (n = 1:
too few)", instead of its value (the values stay in summary.json):

* Wilcoxon and Friedman, fewer than `MIN_TEST_N` = 6 complete pairs or rows: with n pairs the
  smallest two-sided p the exact signed-rank test can give is 2 / 2^n (every difference of one
  sign), 0.0625 at n = 5 and 0.031 at n = 6, so below 6 no outcome could reach p < 0.05 and a
  printed p (1.000 at n = 1) says nothing; with two conditions Friedman is a sign test with the
  same bound, and Kendall's W goes with it (it is 1 for any single participant).
* Cohen's d, fewer than `MIN_EFFECT_N` = 3 pairs: d divides by standard deviations, which need
  2 values to exist and have 1 degree of freedom with 2.
* Cronbach's alpha, fewer than `MIN_ALPHA_N` = 3 complete responses (the item variances of 2
  responses are a single difference each), or a negative alpha from fewer than
  `MIN_NEGATIVE_ALPHA_N` = 10 responses: alpha is bounded by 1 but not below, and with few
  respondents its sampling error is so large that a negative value (−14.4 from 2 answers) only
  says there were too few; from 10 on a negative alpha is reported, as the sign that the items
  disagree.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats as sps


@dataclass(frozen=True)
class Friedman:
    """Friedman test over k conditions: statistic chi², its df, p, Kendall's W, n rows used."""

    chi2: float
    df: int
    p: float
    kendall_w: float
    n: int


@dataclass(frozen=True)
class Pairwise:
    """One post-hoc comparison a − b (paired Wilcoxon; Holm-adjusted p; effect sizes)."""

    a: str
    b: str
    n: int
    mean_diff: float
    w: float
    p: float
    p_holm: float
    d: float
    d_z: float


MIN_TEST_N = 6  # complete pairs (rows) a Wilcoxon or Friedman test needs to mean anything
MIN_EFFECT_N = 3  # pairs for Cohen's d
MIN_ALPHA_N = 3  # complete responses for Cronbach's alpha
MIN_NEGATIVE_ALPHA_N = 10  # responses from which a negative alpha is reported


def too_few(n: int) -> str:
    """What a report prints instead of a statistic of too small a sample."""
    return f"– (n = {n}: too few)"


def alpha_text(alpha: float | None, n: int) -> str:
    """Cronbach's alpha of `n` complete responses as a report prints it: "0.84 (n = 24)", or
    `too_few(n)` below the sizes of the module's docstring."""
    if n < MIN_ALPHA_N or (alpha is not None and alpha < 0 and n < MIN_NEGATIVE_ALPHA_N):
        return too_few(n)
    if alpha is None or not math.isfinite(alpha):
        return f"– (n = {n}: no variance)"
    return f"{alpha:.2f} (n = {n})"


def complete_rows(data: ArrayLike) -> np.ndarray:
    """The rows `(n', k)` of a `(n, k)` matrix without NaN."""
    x = np.asarray(data, dtype=float)
    return x[np.all(np.isfinite(x), axis=1)]


def friedman(data: ArrayLike) -> Friedman:
    """Friedman test on a participants × conditions matrix `(n, k)`, k ≥ 2 (NaN rows dropped)."""
    x = complete_rows(data)
    n, k = x.shape
    if n < 2 or k < 2:
        return Friedman(math.nan, max(k - 1, 0), math.nan, math.nan, n)
    ranks = np.apply_along_axis(sps.rankdata, 1, x)
    r_sum = ranks.sum(axis=0)
    chi2 = 12.0 / (n * k * (k + 1)) * float(np.sum(r_sum**2)) - 3.0 * n * (k + 1)
    ties = 0.0
    for row in x:
        _, counts = np.unique(row, return_counts=True)
        ties += float(np.sum(counts**3 - counts))
    correction = 1.0 - ties / (n * (k**3 - k))
    if correction <= 0:  # every row all tied: no evidence either way
        return Friedman(0.0, k - 1, 1.0, 0.0, n)
    chi2 /= correction
    p = float(sps.chi2.sf(chi2, k - 1))
    return Friedman(float(chi2), k - 1, p, float(chi2 / (n * (k - 1))), n)


def holm(p_values: ArrayLike) -> np.ndarray:
    """Holm–Bonferroni adjusted p-values (step-down, monotone, capped at 1); NaN stays NaN."""
    p = np.asarray(p_values, dtype=float).ravel()
    out = np.full(p.shape, math.nan)
    ok = np.flatnonzero(np.isfinite(p))
    m = ok.size
    running = 0.0
    for rank, idx in enumerate(ok[np.argsort(p[ok], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * p[idx]))
        out[idx] = running
    return out


def cohens_d(a: ArrayLike, b: ArrayLike) -> tuple[float, float]:
    """(d_av, d_z) of paired samples a − b `(n,)` (NaN pairs dropped); NaN when undefined."""
    x = complete_rows(np.stack([np.asarray(a, float), np.asarray(b, float)], axis=1))
    if len(x) < 2:
        return math.nan, math.nan
    diff = x[:, 0] - x[:, 1]
    mean = float(diff.mean())
    pooled = math.sqrt(0.5 * (x[:, 0].var(ddof=1) + x[:, 1].var(ddof=1)))
    sd_diff = float(diff.std(ddof=1))
    d_av = mean / pooled if pooled > 0 else (0.0 if mean == 0 else math.copysign(math.inf, mean))
    d_z = mean / sd_diff if sd_diff > 0 else (0.0 if mean == 0 else math.copysign(math.inf, mean))
    return d_av, d_z


def wilcoxon(a: ArrayLike, b: ArrayLike) -> tuple[float, float, int]:
    """Two-sided paired Wilcoxon signed-rank test of a − b: (W = min(R+, R−), p, n pairs).

    NaN pairs are dropped; zero differences are dropped (scipy's default). When every
    difference is zero there is nothing to test: (0, 1, n).
    """
    x = complete_rows(np.stack([np.asarray(a, float), np.asarray(b, float)], axis=1))
    n = len(x)
    if n == 0:
        return math.nan, math.nan, 0
    if np.all(x[:, 0] == x[:, 1]):
        return 0.0, 1.0, n
    res = sps.wilcoxon(x[:, 0], x[:, 1])
    return float(res.statistic), float(res.pvalue), n


def pairwise(data: ArrayLike, names: list[str]) -> list[Pairwise]:
    """Post-hoc paired Wilcoxon tests over every pair of conditions, Holm-corrected.

    Args:
        data: `(n, k)` participants × conditions. names: the k condition names.
    """
    x = np.asarray(data, dtype=float)
    raw = []
    for i, j in itertools.combinations(range(x.shape[1]), 2):
        w, p, n = wilcoxon(x[:, i], x[:, j])
        d, d_z = cohens_d(x[:, i], x[:, j])
        rows = complete_rows(x[:, [i, j]])
        mean_diff = float(np.mean(rows[:, 0] - rows[:, 1])) if len(rows) else math.nan
        raw.append((names[i], names[j], n, mean_diff, w, p, d, d_z))
    adjusted = holm([r[5] for r in raw])
    return [
        Pairwise(a, b, n, md, w, p, float(ph), d, dz)
        for (a, b, n, md, w, p, d, dz), ph in zip(raw, adjusted, strict=True)
    ]


def describe(values: ArrayLike) -> dict[str, float | int]:
    """n, mean, sd (ddof = 1), median of the finite values."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"n": 0, "mean": math.nan, "sd": math.nan, "median": math.nan}
    sd = float(v.std(ddof=1)) if v.size > 1 else math.nan
    return {"n": int(v.size), "mean": float(v.mean()), "sd": sd, "median": float(np.median(v))}


def compare(data: ArrayLike, names: list[str]) -> dict[str, object]:
    """Friedman (with Kendall's W) and the Holm-corrected pairwise tests, JSON-ready."""
    return {
        "friedman": asdict(friedman(data)),
        "pairwise": [asdict(p) for p in pairwise(data, names)],
    }
