"""The Python of the docs runs as written: every ```python block of docs/guide.md, in order and in
one namespace, as a reader's interpreter would run them, and the README's example. They run in a
fresh directory that stands for the repository root: it holds a link ``models`` to the
repository's ``models/`` (the designs the examples read), and what the examples write (run
directories, the Stage-1 cache) stays there. A line that ends in ``# → TEXT`` says what the block
prints, and the block's output must hold TEXT."""

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

EXPECTED = re.compile(r"#\s*→\s*(.+?)\s*$")


def python_blocks(path: Path):
    """The ```python blocks of a Markdown file: (first line's number, code)."""
    blocks, code, start, lang = [], None, 0, None
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if line.startswith("```"):
            if code is None:
                lang, code, start = line[3:].strip().split(" ")[0], [], n + 1
            else:
                if lang == "python":
                    blocks.append((start, "\n".join(code) + "\n"))
                code = None
        elif code is not None:
            code.append(line)
    assert code is None, f"{path}: an unclosed code block"
    return blocks


def expected_output(code: str):
    return [m.group(1) for line in code.splitlines() if (m := EXPECTED.search(line))]


@pytest.fixture
def at_a_root(tmp_path, monkeypatch):
    """A fresh directory with the repository's models/, as the working directory."""
    (tmp_path / "models").symlink_to(ROOT / "models", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run_in_order(path: Path, blocks):
    namespace = {"__name__": "__guide__"}
    for line, code in blocks:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"{path.relative_to(ROOT)}:{line}", "exec"), namespace)
        for text in expected_output(code):
            assert text in out.getvalue(), (
                f"{path.relative_to(ROOT)}:{line}: the block says it prints {text!r}; it printed:\n"
                f"{out.getvalue()}"
            )


def test_blocks_and_their_expected_output_are_read_as_written(tmp_path):
    md = tmp_path / "doc.md"
    md.write_text('text\n```python\nprint("a")  # → a\n```\n```sh\nls\n```\n```python\nx = 1\n```\n')
    blocks = python_blocks(md)
    assert blocks == [(3, 'print("a")  # → a\n'), (9, "x = 1\n")]
    assert expected_output(blocks[0][1]) == ["a"]


def test_the_guides_python_blocks_run_in_order(at_a_root):
    guide = ROOT / "docs" / "guide.md"
    blocks = python_blocks(guide)
    assert len(blocks) >= 4, f"docs/guide.md has only {len(blocks)} Python blocks"
    run_in_order(guide, blocks)
    assert (at_a_root / "tutorial" / "py-b" / "best.json").is_file()


def test_the_readmes_example_runs_and_prints_what_it_says(at_a_root):
    readme = ROOT / "README.md"
    blocks = python_blocks(readme)
    assert len(blocks) == 1, "the README has one Python example"
    (_, code), = blocks
    assert len([l for l in code.splitlines() if l.strip()]) <= 5, "the README's example is five lines"
    assert expected_output(code), "the README's example says what it prints"
    run_in_order(readme, blocks)
