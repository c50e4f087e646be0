"""Every limit of the stand's services in one place: campaigns by entry point (they differ on
purpose: a terminal can run a long campaign, a browser panel or a shared API server less),
and the HTTP API's request and queue limits."""

from __future__ import annotations

from dataclasses import dataclass

SEED_MAX = 2**31 - 2
"""Largest campaign seed accepted (a drawn seed is below 2**31 - 1)."""


@dataclass(frozen=True)
class CampaignLimits:
    """How large a campaign an entry point starts, and on how many processes."""

    max_trials: int
    """Most trials of one campaign."""
    default_trials: int
    """Trials when none are given."""
    default_workers: int | None
    """Worker processes when none are given (None: every core)."""


CLI_CAMPAIGN = CampaignLimits(max_trials=1_000_000, default_trials=1000, default_workers=None)
"""`python -m app campaign stats`: the paper's 1000 trials by default, on every core."""
BROWSER_CAMPAIGN = CampaignLimits(max_trials=5000, default_trials=1000, default_workers=1)
"""The browser's Statistics tab: one worker by default, so that a live takeoff keeps its pace."""
API_CAMPAIGN = CampaignLimits(max_trials=2000, default_trials=100, default_workers=2)
"""`POST /campaigns` (beyond max_trials: 413, the request is valid but too large here)."""


@dataclass(frozen=True)
class ApiLimits:
    """Every limit of the HTTP API (defaults suit a 2-core machine)."""

    max_body_bytes: int = 256 * 1024
    """Largest request body, bytes (beyond: 413)."""
    run_workers: int = 2
    """Worker processes flying runs at once."""
    max_pending_runs: int = 64
    """Runs queued or running at once (beyond: 429)."""
    max_runs_kept: int = 1000
    """Finished runs whose status and summary are kept, in the results database across
    restarts (beyond: the oldest finished ones are deleted; queued and running ones never)."""
    max_series_kept: int = 200
    """Finished runs whose time series are kept, in memory (beyond, and after a restart:
    GET /runs/{id}/timeseries answers 410; the summary stays)."""
    max_trials: int = API_CAMPAIGN.max_trials
    """Trials of one campaign (beyond: 413)."""
    max_active_campaigns: int = 1
    """Campaigns running at once (beyond: 429)."""
    campaign_workers: int = API_CAMPAIGN.default_workers or 2
    """Processes of a running campaign."""
    max_wait_s: float = 30.0
    """Longest long-poll of GET /runs/{id}?wait_s=, s."""
    max_overrides: int = 100
    """Dotted overrides per request."""
    header_timeout_s: float = 10.0
    """Time a connection has, from connecting or from its last answer, to send a request's
    complete headers, s (beyond: closed, 408 if part of a request came)."""
    max_connections_per_address: int = 64
    """Connections one client address may hold at once (beyond: 503 and closed at once)."""
    token_failures_per_window: int = 5
    """Wrong operator tokens one client address may send per window (beyond: 429)."""
    token_window_s: float = 60.0
    """The wrong-token window, s (it opens at an address's first wrong token)."""
