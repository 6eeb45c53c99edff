"""README.md's Python snippets run as written, in order, in one namespace, in a fresh working directory."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks(text: str) -> list[str]:
    """The bodies of the ```python fenced blocks of ``text``, in order."""
    return re.findall(r"^```python\n(.*?)^```$", text, flags=re.S | re.M)


def test_readme_has_python_blocks():
    assert len(python_blocks(README.read_text())) >= 4


@pytest.mark.slow
def test_readme_python_blocks_run_in_order(tmp_path, monkeypatch, capsys):
    """About 10 s on a quiet 2-core CPU (35 s at load 7): the snippets use a 160x120 camera, two-step episodes and
    the tiny suite; keep them so."""
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__readme__"}
    for k, block in enumerate(python_blocks(README.read_text())):
        exec(compile(block, f"README.md python block {k}", "exec"), namespace)
    assert "points seen" in capsys.readouterr().out
    assert (tmp_path / "partial.ply").is_file() and (tmp_path / "runs" / "tiny").is_dir()
    assert namespace["record"].steps
