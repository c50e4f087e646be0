"""What the stand adds to viser's page in each browser: the tab bar kept on one row, and
every label linked to its input (viser 1.1.1 leaves a text box's and a slider's unlinked).
"""

from __future__ import annotations

import viser
from viser._messages import RunJavascriptMessage

PAGE_STYLE = (
    "[data-dock-strip][role=tablist], .mantine-Tabs-list {flex-wrap: nowrap !important}"
    "[data-dock-strip] > [role=tab] {font-weight: 500 !important; padding: 0 0.6em !important;"
    " flex-shrink: 1; min-width: 0}"
    "div:has(> [data-cockpit-feed]) {display: none !important}"
)
"""The tab bar on one row whichever tab is selected: every tab's label of one weight (the
selected one is marked by its colour and underline), a little less padding, and a tab that
does not fit is shortened (its label ends in an ellipsis) instead of wrapping."""

LABEL_SCRIPT = """
(() => {
  if (window.__standLabels) return;
  window.__standLabels = true;
  const FIELDS = "input:not([type=hidden]), textarea, [role=slider]";
  const named = (el) =>
    (el.labels !== null && el.labels !== undefined && el.labels.length > 0) ||
    (el.getAttribute("aria-label") || "").trim() !== "" ||
    el.hasAttribute("aria-labelledby");
  // a slider's number box takes digits, a point and a minus only: viser's box would read
  // "1e12" as 112; a refused key or paste flashes the box and is named in its title
  const guard = (el) => {
    if (el.__standGuard) return;
    el.__standGuard = true;
    const refuse = (e, text) => {
      if (text === null || text === undefined || /^[0-9.-]*$/.test(text)) return;
      e.preventDefault();
      el.setAttribute("aria-invalid", "true");
      el.title = `"${text}" refused: digits, "." and "-" only`;
      el.style.outline = "2px solid #c62828";
      setTimeout(() => { el.style.outline = ""; el.removeAttribute("aria-invalid"); }, 1500);
    };
    el.addEventListener("beforeinput", (e) => refuse(e, e.data));
    el.addEventListener("paste", (e) => refuse(e, e.clipboardData && e.clipboardData.getData("text")));
  };
  const link = () => {
    for (const label of document.querySelectorAll("label[for]")) {
      const row = label.parentElement?.parentElement?.parentElement;
      if (!row) continue;
      [...row.querySelectorAll(FIELDS)].forEach((el, i) => {
        if (named(el)) return;
        if (i === 0) {
          if (!label.id) label.id = `${label.htmlFor}-label`;
          el.setAttribute("aria-labelledby", label.id);
        } else {
          el.setAttribute("aria-label", `${label.textContent} (value)`);
          guard(el);
        }
      });
    }
  };
  const added = (n) =>
    n.nodeType === 1 && (n.matches(FIELDS + ", label") || n.querySelector(FIELDS + ", label"));
  let due = false;
  new MutationObserver((changes) => {
    if (due || !changes.some((c) => [...c.addedNodes].some(added))) return;
    due = true;
    setTimeout(() => { due = false; link(); }, 0);
  }).observe(document.body, { childList: true, subtree: true });
  link();
})();
"""
"""Links each of viser's row labels to its row's input where the page leaves it unlinked (a
text box's input has no id, a slider's label points at its track): the first input is
labelled by the label, a slider's number box "LABEL (value)" (which then takes digits, a
point and a minus only: viser's own box would read "1e12" as 112); inputs added later too."""


def run_script(client: viser.ClientHandle, source: str) -> None:
    """Run a script in one browser's page (viser's own message for page scripts)."""
    client._websock_connection.queue_message(RunJavascriptMessage(source=source))


def link_labels(client: viser.ClientHandle) -> None:
    """Run LABEL_SCRIPT in a browser's page (viser's own message for page scripts; it stays
    active for the page's life, labelling inputs as they appear)."""
    run_script(client, LABEL_SCRIPT)
