"""The README's Python example runs as written, from the source root."""

import contextlib
import io
import os
import re

from conftest import SOURCE


def test_the_readme_python_example_runs(monkeypatch):
    text = (SOURCE / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no ```python block"
    monkeypatch.chdir(SOURCE)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for block in blocks:
            exec(compile(block, "README.md", "exec"), {})
    assert "did you mean 'mass'" in out.getvalue()


def test_the_notebook_example_runs(tmp_path):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, str(SOURCE / "examples/python/notebook.py"), str(tmp_path)],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    assert "ask/tell: best cost" in r.stdout
    if "scipy is absent" not in r.stdout:
        assert "scipy SLSQP: cost" in r.stdout and "biotrack tune: cost" in r.stdout
