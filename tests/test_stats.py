"""The study statistics against scipy and hand-computed values on fixed data."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from sandbox.analysis import stats

DATA = np.array(
    [
        [28.1, 29.4, 25.0],
        [27.9, 30.2, 24.1],
        [29.3, 28.8, 26.0],
        [28.5, 31.0, 24.9],
        [28.0, 28.0, 25.5],
        [30.1, 33.5, 27.2],
        [27.4, 29.9, 23.8],
        [28.8, 28.1, 25.1],
        [29.0, 30.4, 26.3],
        [28.2, 29.0, 24.4],
    ]
)


def test_friedman_matches_scipy_for_three_conditions() -> None:
    f = stats.friedman(DATA)
    ref = sps.friedmanchisquare(*DATA.T)
    assert f.chi2 == pytest.approx(ref.statistic, rel=1e-12)
    assert f.p == pytest.approx(ref.pvalue, rel=1e-12)
    assert f.df == 2 and f.n == 10
    assert f.kendall_w == pytest.approx(ref.statistic / (10 * 2), rel=1e-12)


def test_friedman_with_ties_matches_scipy() -> None:
    tied = np.round(DATA / 2.0)
    assert stats.friedman(tied).chi2 == pytest.approx(sps.friedmanchisquare(*tied.T).statistic)


def test_friedman_with_two_conditions_is_a_sign_test() -> None:
    x = DATA[:, :2]
    f = stats.friedman(x)
    diff = x[:, 0] - x[:, 1]
    pos, neg = int(np.sum(diff > 0)), int(np.sum(diff < 0))
    n = len(x)  # the tied row counts in Friedman's n, with a tie correction
    chi2_sign = (pos - neg) ** 2 / (pos + neg)
    assert f.chi2 == pytest.approx(chi2_sign, rel=1e-12)
    assert f.kendall_w == pytest.approx(chi2_sign / n, rel=1e-12)


def test_nan_rows_are_dropped_and_all_tied_rows_give_no_evidence() -> None:
    x = DATA.copy()
    x[3, 1] = np.nan
    assert stats.friedman(x).n == 9
    assert stats.friedman(x).chi2 == pytest.approx(
        sps.friedmanchisquare(*np.delete(DATA, 3, axis=0).T).statistic
    )
    same = stats.friedman(np.ones((5, 2)))
    assert same.chi2 == 0.0 and same.p == 1.0


def test_wilcoxon_and_holm() -> None:
    a, b = DATA[:, 0], DATA[:, 1]
    w, p, n = stats.wilcoxon(a, b)
    ref = sps.wilcoxon(a, b)
    assert (w, p) == (pytest.approx(ref.statistic), pytest.approx(ref.pvalue)) and n == 10
    adjusted = stats.holm([0.01, 0.04, 0.03, np.nan])
    assert adjusted[:3] == pytest.approx([0.03, 0.06, 0.06])
    assert math.isnan(adjusted[3])
    assert stats.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])


def test_pairwise_applies_holm_over_all_pairs() -> None:
    rows = stats.pairwise(DATA, ["ic", "van", "vrnn"])
    assert [(r.a, r.b) for r in rows] == [("ic", "van"), ("ic", "vrnn"), ("van", "vrnn")]
    raw = [sps.wilcoxon(DATA[:, i], DATA[:, j]).pvalue for i, j in ((0, 1), (0, 2), (1, 2))]
    assert [r.p for r in rows] == pytest.approx(raw)
    assert [r.p_holm for r in rows] == pytest.approx(stats.holm(raw))


def test_cohens_d_reproduces_the_papers_convention() -> None:
    # Table 1: IC-MPC 28.54 (1.26) vs VRNN 24.98 (1.67) gives d = 2.4; vs Vanilla 28.86 (3.68)
    # gives d = -0.11. d_av = mean difference / sqrt of the mean of the two variances.
    rng = np.random.default_rng(1)
    z1, z2 = rng.standard_normal(40), rng.standard_normal(40)
    a = 28.54 + 1.26 * (z1 - z1.mean()) / z1.std(ddof=1)
    b = 24.98 + 1.67 * (z2 - z2.mean()) / z2.std(ddof=1)
    d, d_z = stats.cohens_d(a, b)
    assert d == pytest.approx(3.56 / math.sqrt((1.26**2 + 1.67**2) / 2), rel=1e-9)
    assert round(d, 1) == 2.4
    diff = a - b
    assert d_z == pytest.approx(diff.mean() / diff.std(ddof=1), rel=1e-12)


def test_describe() -> None:
    d = stats.describe([1.0, 2.0, 3.0, np.nan])
    assert d == {"n": 3, "mean": 2.0, "sd": 1.0, "median": 2.0}
    assert stats.describe([])["n"] == 0
