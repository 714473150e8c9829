"""``dizzy serve`` is registered on the estimator's parser; ``serve`` gets the options."""

from __future__ import annotations

import pytest

from server import cli


def test_serve_subcommand_parses_its_options(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: dict[str, object] = {}
    monkeypatch.setattr(cli, "serve", lambda **kw: seen.update(kw))
    assert cli.main(["serve", "--host", "0.0.0.0", "--port", "9001", "--data-dir", "/tmp/x"]) == 0
    assert seen == {"host": "0.0.0.0", "port": 9001, "data_dir": "/tmp/x", "access_log": False}


def test_estimator_subcommands_are_still_there(capsys: pytest.CaptureFixture[str]) -> None:
    parser, _ = cli.build_parser()
    with pytest.raises(SystemExit):
        parser.parse_args(["--help"])
    out = capsys.readouterr().out
    assert "serve" in out and "replay" in out
