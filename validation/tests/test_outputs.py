"""What the commands show besides their results: the README's picture and the progress
line on a terminal."""

from __future__ import annotations

from pathlib import Path

from validation.core.progress import Progress, wanted

ROOT = Path(__file__).resolve().parents[2]
PICTURE = ROOT / "docs" / "images" / "closed-loop-step.png"


def test_the_readme_opens_with_the_closed_loop_picture():
    """The README's first lines after the title show the picture; it is a PNG of at most
    150 kB (scripts/main.sh refreshes it from validation/out/)."""
    lines = [x for x in (ROOT / "README.md").read_text().splitlines() if x.strip()]
    assert lines[0].startswith("# ")
    assert "](docs/images/closed-loop-step.png)" in lines[1], lines[1]
    data = PICTURE.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) <= 150_000, f"{len(data)} bytes"


def test_progress_is_quiet_unless_on_a_terminal_and_not_json(capsys):
    assert not wanted(json_output=True)
    assert not wanted()  # pytest captures stdout and stderr: not terminals
    bar = Progress("grid", 3, enabled=False)
    bar.advance("x")
    bar.close()
    assert capsys.readouterr() == ("", "")


def test_progress_rewrites_one_line_on_stderr(capsys):
    bar = Progress("calibrate", 15)
    bar.advance("2000 rpm tuned")
    bar.advance("2250 rpm tuned")
    bar.close()
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith("\rcalibrate: 1/15 (") and "2000 rpm tuned" in err
    assert "\rcalibrate: 2/15 (" in err and err.endswith("\r") and "\n" not in err
