"""The Statistics tab's rules, pure: the histogram's bins by Freedman-Diaconis (Sturges when the
IQR is 0), verdicts that agree with their 95 % intervals, plain words in the tab's numbers and in
the campaign report (no Python values)."""

from __future__ import annotations

import html
import math
import re
from pathlib import Path

import numpy as np
import pytest
from stats_fixture import ERRORS_M, synthetic_campaign

from predictors.statistics import (
    MAX_BINS,
    histogram,
    histogram_edges,
    interval_verdict,
    kurtosis_standard_error,
)
from services.report import report_html
from services.results import ResultsDB
from services.stats_campaign import stats_summary
from ui.stats_html import density_figure, summary_html

PYTHON_WORDS = re.compile(r"\b(True|False|None|nan|NaN|inf)\b")


def visible_text(fragment: str) -> str:
    """An HTML fragment's text: inline tags dropped, others a space, entities read, spaces one."""
    inline = re.sub(r"</?(b|i|code|span)\b[^>]*>", "", fragment)
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", inline)).split())


def test_freedman_diaconis_edges_exact_on_a_small_sample() -> None:
    """0..7: IQR 5.25 - 1.75 = 3.5, width 2 x 3.5 x 8^(-1/3) = 3.5 over a range of 7: 2 bins."""
    edges, rule = histogram_edges(np.arange(8.0))
    assert edges == [0.0, 3.5, 7.0]
    assert rule.startswith("Freedman–Diaconis")
    # the width is rounded down to fit whole bins: 0..9 gives 2 x 4.5 / 10^(1/3) = 4.18 -> 3 bins
    assert histogram_edges(np.arange(10.0))[0] == [0.0, 3.0, 6.0, 9.0]
    # numpy's own 'fd' rule gives the same edges on a campaign-like sample
    assert histogram_edges(ERRORS_M)[0] == pytest.approx(np.histogram_bin_edges(ERRORS_M, "fd"))
    h = histogram(ERRORS_M)
    widths = np.diff(h["edges"])
    assert float(np.sum(np.asarray(h["density"]) * widths)) == pytest.approx(1.0, abs=1e-12)
    assert len(h["edges"]) - 1 < 15  # not the comb of 30 bins for 30 trials
    assert h["bin_width"] == pytest.approx(widths[0])


def test_sturges_when_the_iqr_is_zero_and_a_far_outlier_capped() -> None:
    """Seven equal values and one 8: IQR 0, so ceil(log2 8) + 1 = 4 bins over 0..8."""
    edges, rule = histogram_edges(np.array([0.0] * 7 + [8.0]))
    assert edges == [0.0, 2.0, 4.0, 6.0, 8.0]
    assert rule.startswith("Sturges")
    assert histogram_edges(np.array([3.0, 3.0])) == ([2.5, 3.5], "one value: one bin")
    assert histogram_edges(np.array([])) == ([], "no values")
    far = np.concatenate([np.linspace(0.0, 1.0, 1000), [1e6]])
    edges, rule = histogram_edges(far)
    assert len(edges) == MAX_BINS + 1 and "capped at 200 bins" in rule


def test_verdict_follows_the_interval() -> None:
    """An interval including 0 is no verdict of difference; one wholly on a side of 0 is."""
    assert interval_verdict(-0.7, 5.4, 0.0) == "includes"
    assert interval_verdict(0.0, 5.4, 0.0) == "includes"  # a bound on 0 does not exclude it
    assert interval_verdict(0.3, 2.0, 0.0) == "above"
    assert interval_verdict(-2.0, -0.1, 0.0) == "below"
    assert interval_verdict(1.0, 2.0, 1.5) == "includes"
    assert interval_verdict(math.nan, 1.0) == "undefined"
    assert interval_verdict(None, 1.0) == "undefined"


def test_summary_verdicts_agree_with_their_intervals(tmp_path: Path) -> None:
    """The sample's kurtosis is beyond 1.96 normal standard errors (the old test's 'differs')
    but its bootstrap interval includes 0: the summary, the tab and the report say 'not
    distinguishable'; the mean's interval excludes 0: 'biased'. No Python value is shown."""
    db = ResultsDB(tmp_path / "r.sqlite")
    s = stats_summary(db, synthetic_campaign(db))
    k, m = s["kurtosis"], s["mean"]
    assert abs(k["value"]) > 1.96 * kurtosis_standard_error(s["scored"])  # the old 'differs'
    assert k["ci_low"] < 0.0 < k["ci_high"]
    assert m["ci_low"] > 0.0
    assert s["kurtosis_differs_from_normal"] is False
    assert s["verdicts"] == {
        "mean": "above",
        "skewness": s["verdicts"]["skewness"],
        "kurtosis": "includes",
    }
    tab = summary_html(s)
    assert 'id="st-kurt-normal" data-verdict="includes" data-differs="false"' in tab
    text = visible_text(tab)
    assert "Excess kurtosis: not distinguishable from a normal distribution" in text
    assert f"its 95 % interval {k['ci_low']:.2f} to {k['ci_high']:.2f} includes 0" in text
    assert "Mean error: biased: the predicted point lies on average beyond the true one" in text
    assert not PYTHON_WORDS.search(text), PYTHON_WORDS.findall(text)
    # the density plot states its rule on its axis
    x_title = density_figure(s).layout.xaxis.title.text
    assert "Freedman–Diaconis" in x_title and f"{len(s['histogram']['edges']) - 1} bins" in x_title


def test_report_speaks_plain_words(tmp_path: Path) -> None:
    """The report's text (before its plotly script) has verdicts in words, outcomes and zone
    bounds as phrases: no True/False/None, no dict or list printed."""
    db = ResultsDB(tmp_path / "r.sqlite")
    camp = synthetic_campaign(db)
    page = report_html(db, camp, stats_summary(db, camp))
    text = visible_text(page[: page.index("<script")])
    assert not PYTHON_WORDS.search(text), PYTHON_WORDS.findall(text)
    assert "{" not in text and "[" not in text
    assert "excess kurtosis: not distinguishable from normal; its 95 % interval" in text
    assert "mean error: biased (beyond the true point)" in text
    assert "outcomes cleared 30" in text
    assert "Zones (around the mean at ±2 and ±1 standard deviations)" in text
    assert "Freedman–Diaconis" in page
