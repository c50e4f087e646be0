"""The statistical module's formulas: moments with bootstrap intervals, density, distribution
function and the paper's 5-zone histogram. Pure functions of a sample (units as given)."""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]


def moments(x: Arr) -> dict[str, float]:
    """Mean, standard deviation (n-1), skewness and excess kurtosis (population moments, g1 and g2)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        return {"mean": math.nan, "std": math.nan, "skewness": math.nan, "kurtosis": math.nan}
    m = float(np.mean(x))
    d = x - m
    m2 = float(np.mean(d**2))
    if m2 <= 0.0:
        return {"mean": m, "std": 0.0, "skewness": math.nan, "kurtosis": math.nan}
    return {
        "mean": m,
        "std": float(np.std(x, ddof=1)) if n > 1 else 0.0,
        "skewness": float(np.mean(d**3) / m2**1.5),
        "kurtosis": float(np.mean(d**4) / m2**2 - 3.0),
    }


def bootstrap_moments(
    x: Arr, n_boot: int = 2000, seed: int = 0, level: float = 0.95
) -> dict[str, dict[str, float]]:
    """Each moment with its percentile bootstrap confidence interval (seeded)."""
    x = np.asarray(x, dtype=float)
    point = moments(x)
    out: dict[str, dict[str, float]] = {}
    if len(x) < 3:
        return {k: {"value": v, "ci_low": math.nan, "ci_high": math.nan} for k, v in point.items()}
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(x), size=(n_boot, len(x)))
    s = x[idx]
    mean = s.mean(axis=1)
    d = s - mean[:, None]
    m2 = (d**2).mean(axis=1)
    ok = m2 > 0
    boot = {
        "mean": mean,
        "std": s.std(axis=1, ddof=1),
        "skewness": np.where(ok, (d**3).mean(axis=1) / np.where(ok, m2, 1.0) ** 1.5, np.nan),
        "kurtosis": np.where(ok, (d**4).mean(axis=1) / np.where(ok, m2, 1.0) ** 2 - 3.0, np.nan),
    }
    a = (1.0 - level) / 2.0
    for k, v in point.items():
        b = boot[k][np.isfinite(boot[k])]
        lo, hi = np.quantile(b, [a, 1.0 - a]) if len(b) else (math.nan, math.nan)
        out[k] = {"value": v, "ci_low": float(lo), "ci_high": float(hi)}
    return out


def kurtosis_standard_error(n: int) -> float:
    """Standard error of the sample excess kurtosis of a normal population of size n."""
    if n < 4:
        return math.nan
    return math.sqrt(24.0 * n * (n - 1) ** 2 / ((n - 3) * (n - 2) * (n + 3) * (n + 5)))


def skewness_standard_error(n: int) -> float:
    """Standard error of the sample skewness of a normal population of size n."""
    if n < 3:
        return math.nan
    return math.sqrt(6.0 * n * (n - 1) / ((n - 2) * (n + 1) * (n + 3)))


MAX_BINS = 200
"""Most histogram bins drawn (a far outlier would otherwise make thousands of empty ones)."""


def histogram_edges(x: Arr) -> tuple[list[float], str]:
    """Bin edges (units of x) by the Freedman-Diaconis rule, width 2 IQR n^(-1/3) narrowed to a
    whole number of bins over the sample's range (Sturges, ceil(log2 n) + 1 bins, when the IQR is
    0), and the rule as words."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        return [], "no values"
    lo, hi = float(x.min()), float(x.max())
    if hi == lo:  # one bin 1 wide around the value, as numpy draws it
        return [lo - 0.5, hi + 0.5], "one value: one bin"
    q25, q75 = np.percentile(x, [25.0, 75.0])
    iqr = float(q75 - q25)
    if iqr > 0.0:
        width = 2.0 * iqr * n ** (-1.0 / 3.0)
        bins = max(1, math.ceil((hi - lo) / width))
        rule = "Freedman–Diaconis (width 2 IQR n^(-1/3))"
    else:
        bins = math.ceil(math.log2(n)) + 1
        rule = "Sturges (ceil(log2 n) + 1 bins; the IQR is 0)"
    if bins > MAX_BINS:
        bins = MAX_BINS
        rule += f", capped at {MAX_BINS} bins"
    return np.linspace(lo, hi, bins + 1).tolist(), rule


def histogram(x: Arr) -> dict[str, Any]:
    """The probability density as a histogram (integrates to 1): bin edges (units of x) by
    `histogram_edges`, density (1/units of x), the bin width and the rule as words."""
    x = np.asarray(x, dtype=float)
    edges, rule = histogram_edges(x)
    if not edges:
        return {"edges": [], "density": [], "bin_width": math.nan, "rule": rule}
    dens, _ = np.histogram(x, bins=np.asarray(edges), density=True)
    return {
        "edges": edges,
        "density": dens.tolist(),
        "bin_width": (edges[-1] - edges[0]) / (len(edges) - 1),
        "rule": rule,
    }


Verdict = Literal["above", "below", "includes", "undefined"]
"""Where a confidence interval lies against a reference value."""


def interval_verdict(
    ci_low: float | None, ci_high: float | None, reference: float = 0.0
) -> Verdict:
    """Whether the interval [ci_low, ci_high] lies wholly above or below the reference (same
    units), includes it, or is undefined (a bound missing or not finite)."""
    if ci_low is None or ci_high is None or not (math.isfinite(ci_low) and math.isfinite(ci_high)):
        return "undefined"
    if ci_low > reference:
        return "above"
    if ci_high < reference:
        return "below"
    return "includes"


def kde(x: Arr, points: int = 200) -> dict[str, list[float]]:
    """A Gaussian kernel density estimate (Scott's bandwidth) on a grid over the sample's range."""
    from scipy.stats import gaussian_kde

    x = np.asarray(x, dtype=float)
    if len(x) < 2 or float(np.std(x)) == 0.0:
        return {"x": [], "density": []}
    k = gaussian_kde(x)
    pad = 3.0 * float(np.std(x)) * len(x) ** (-0.2)
    grid = np.linspace(float(x.min()) - pad, float(x.max()) + pad, points)
    return {"x": grid.tolist(), "density": k(grid).tolist()}


def ecdf(x: Arr) -> dict[str, list[float]]:
    """The empirical distribution function: sorted values and F at each."""
    xs = np.sort(np.asarray(x, dtype=float))
    return {"x": xs.tolist(), "F": (np.arange(1, len(xs) + 1) / max(len(xs), 1)).tolist()}


def zone_histogram(x: Arr, inner_sigma: float = 1.0, outer_sigma: float = 2.0) -> dict[str, Any]:
    """The paper's 5 tolerance zones around the mean: below -outer, -outer..-inner, the centre
    (within +-inner), +inner..+outer, above +outer (bounds in standard deviations)."""
    if not 0.0 < inner_sigma < outer_sigma:
        raise ValueError(
            f"zones: need 0 < inner < outer standard deviations; given {inner_sigma}, {outer_sigma}"
        )
    x = np.asarray(x, dtype=float)
    m = moments(x)
    mu, sd = m["mean"], m["std"]
    b = [mu - outer_sigma * sd, mu - inner_sigma * sd, mu + inner_sigma * sd, mu + outer_sigma * sd]
    counts = [
        int(np.sum(x < b[0])),
        int(np.sum((x >= b[0]) & (x < b[1]))),
        int(np.sum((x >= b[1]) & (x <= b[2]))),
        int(np.sum((x > b[2]) & (x <= b[3]))),
        int(np.sum(x > b[3])),
    ]
    n = max(len(x), 1)
    return {
        "bounds": b,
        "sigma_bounds": [-outer_sigma, -inner_sigma, inner_sigma, outer_sigma],
        "counts": counts,
        "fractions": [c / n for c in counts],
        "labels": ["far below", "below", "centre", "above", "far above"],
    }


REFERENCE_ZERO = ("mean", "skewness", "kurtosis")
"""The moments judged against 0: no bias, a symmetric and a normal distribution's excess kurtosis."""


def describe(
    x: Arr, boot: int = 2000, seed: int = 0, zones: tuple[float, float] = (1.0, 2.0)
) -> dict[str, Any]:
    """The statistical module's whole summary of a sample of errors."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = len(x)
    b = bootstrap_moments(x, boot, seed)
    return {
        "trials": n,
        **b,
        "skewness_se_normal": skewness_standard_error(n),
        "kurtosis_se_normal": kurtosis_standard_error(n),
        "histogram": histogram(x),
        "kde": kde(x),
        "cdf": ecdf(x),
        "zones": zone_histogram(x, *zones) if n > 1 else None,
        "verdicts": {
            k: interval_verdict(b[k]["ci_low"], b[k]["ci_high"], 0.0) for k in REFERENCE_ZERO
        },
    }
