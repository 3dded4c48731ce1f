"""The README's Python example runs as printed and walks in place without falling."""
from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_readme_python_example_walks_in_place():
    blocks = re.findall(r'```python\n(.*?)```', README.read_text(), flags=re.S)
    assert blocks, 'README has no python example'
    out = io.StringIO()
    scope: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(blocks[0], 'README.md', 'exec'), scope)
    log = scope['log']
    assert not log.fallen
    assert log.t[-1] >= 9.9                       # 10 s of sim time
    assert out.getvalue().startswith('False')    # the printed fall flag
