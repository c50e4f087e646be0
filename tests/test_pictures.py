"""`python -m app pictures`: the README's pictures taken in a real browser (Debian's Chromium,
headless) on a real stand, into a temporary folder; the tracked docs/ is never written."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest

from app.cli import main, make_parser
from app.pictures import HEIGHT_PX, PICTURES, WIDTH_PX
from services.library import ROOT

DOCS = ROOT / "docs"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(path: Path) -> tuple[int, int]:
    """A PNG file's width and height from its header (the IHDR chunk), px."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_SIGNATURE, (path, head[:8])
    assert head[12:16] == b"IHDR", (path, head[12:16])
    width, height = struct.unpack(">II", head[16:24])
    return int(width), int(height)


def docs_state() -> dict[str, tuple[int, int, bytes]]:
    """Every file of docs/: its size, modification time (ns) and contents."""
    return {
        str(p.relative_to(DOCS)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes())
        for p in sorted(DOCS.rglob("*"))
        if p.is_file()
    }


def test_pictures_writes_the_four_pngs_at_1600x1000_into_out_and_leaves_docs_alone(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Into --out (a folder it creates): stand.png, stand_roll.png, stats.png and
    stats_plots.png, each a PNG of 1600 x 1000, each printed; docs/ untouched; the default
    folder is the repository's docs/."""
    assert make_parser().parse_args(["pictures"]).out == str(DOCS)
    before = docs_state()
    out = tmp_path / "pictures"
    assert main(["pictures", "--out", str(out), "--trials", "8"]) == 0
    printed = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == sorted(PICTURES)
    for name in PICTURES:
        assert png_size(out / name) == (WIDTH_PX, HEIGHT_PX) == (1600, 1000), name
        assert f"wrote {out / name}" in printed, printed
    assert docs_state() == before


def test_pictures_without_chromium_says_so_and_exits_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """With no Chromium where STAND_CHROMIUM points: a clear message, exit 2, nothing written;
    a number of trials outside the browser's range is refused the same way."""
    monkeypatch.setenv("STAND_CHROMIUM", str(tmp_path / "no-chromium"))
    out = tmp_path / "pictures"
    assert main(["pictures", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no system Chromium found" in err and "STAND_CHROMIUM" in err, err
    assert not out.exists()
    assert main(["pictures", "--out", str(out), "--trials", "0"]) == 2
    assert "--trials 0" in capsys.readouterr().err
    assert not out.exists()
