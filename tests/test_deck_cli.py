"""`sphdyna check` on bad decks: exit status 2 and one FILE:LINE error line, no traceback."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from sphdyna.cli import main


@pytest.mark.parametrize("text, line, what", [
    ("*SECTION_SPH\n         1     1.2.3\n", 2, "*SECTION_SPH field CSLH:"),
    ("*KEYWORD\n*INCLUDE\nnot_there.k\n", 2, "*INCLUDE field FILENAME:"),
    ("*MAT_NULL\n         1      &rho\n", 2, "*MAT_NULL field RO:"),
    ("*CONTACT_AUTOMATIC_SINGLE_SURFACE\n", 1, "*CONTACT_AUTOMATIC_SINGLE_SURFACE:"),
])
def test_check_reports_one_line(tmp_path, text, line, what):
    deck = tmp_path / "bad.k"
    deck.write_text(text)
    result = CliRunner().invoke(main, ["check", str(deck)])
    assert result.exit_code == 2
    err = result.stderr.strip()
    assert "Traceback" not in result.output
    assert len(err.splitlines()) == 1
    assert f"{deck}:{line}: {what}" in err


def test_check_binary_file(tmp_path):
    deck = tmp_path / "bin.k"
    deck.write_bytes(b"*KEYWORD\n\x00\x00")
    result = CliRunner().invoke(main, ["check", str(deck)])
    assert result.exit_code == 2 and f"{deck}:2:" in result.output
