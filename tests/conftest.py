from __future__ import annotations

import asyncio
import inspect
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO.parent / "shared" / "corpus"


def corpus_file(relative: str) -> Path:
    """A file of the shared corpus, or skip: the corpus is not part of the repository."""
    path = CORPUS / relative
    if not path.exists():
        pytest.skip(f"corpus file {relative} not found (the shared corpus lives in ../shared/corpus beside the repo)")
    return path


def corpus_files(folder: str, pattern: str) -> list[Path]:
    root = CORPUS / folder
    return sorted(root.rglob(pattern)) if root.exists() else []


@pytest.fixture(autouse=True)
def own_templates(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Saved templates go to a folder of the test's, never the user's configuration."""
    folder = tmp_path / "templates"
    monkeypatch.setenv("TUI_MOCAP_TEMPLATES", str(folder))
    return folder


@pytest.fixture(autouse=True)
def patch_learner(monkeypatch: pytest.MonkeyPatch) -> None:
    """Pre-labelling learns with the patch learner unless a test asks for the network: it
    takes seconds where the network's full training budget takes minutes, and the suite
    gives the same answers whether or not the ``learn`` extra is installed."""
    monkeypatch.setenv("TUI_MOCAP_LEARNER", "patches")


@pytest.fixture
def corpus() -> Path:
    if not CORPUS.exists():
        pytest.skip("../shared/corpus not found beside the repository")
    return CORPUS


def _keep_snapshots_at_top_level() -> None:
    """SVG snapshots live in the repository's top-level ``snapshots/`` folder."""
    try:
        from pytest_textual_snapshot import SVGImageExtension
    except ImportError:  # the UI test extras are not installed
        return

    def dirname(cls, *, test_location) -> str:  # noqa: ANN001 - syrupy's own signature
        return str(REPO / "snapshots" / test_location.basename)

    SVGImageExtension.dirname = classmethod(dirname)


_keep_snapshots_at_top_level()


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem: pytest.Function) -> bool | None:
    """Run ``async def`` tests (Textual's pilot is async) without an extra plugin."""
    if not inspect.iscoroutinefunction(pyfuncitem.obj):
        return None
    arguments = {name: pyfuncitem.funcargs[name] for name in pyfuncitem._fixtureinfo.argnames}
    asyncio.run(pyfuncitem.obj(**arguments))
    return True
