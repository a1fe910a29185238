"""Fixtures: the tiny hand-made OMICS files of ``kb_files``."""

from __future__ import annotations

from pathlib import Path

import pytest
from kb_files import TINY_FACTS, knowrob_xml, turtle


@pytest.fixture
def tiny_xml(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.rdf"
    path.write_text(knowrob_xml(TINY_FACTS), encoding="utf-8")
    return path


@pytest.fixture
def tiny_ttl(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.ttl"
    path.write_text(turtle(TINY_FACTS), encoding="utf-8")
    return path


@pytest.fixture
def no_network(monkeypatch):
    """Fail the test if anything opens a network connection or fetches a URL."""
    import socket
    import urllib.request

    def refuse(*args, **kwargs):
        raise AssertionError(f"network access attempted: {args!r}")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    monkeypatch.setattr(urllib.request, "urlopen", refuse)
