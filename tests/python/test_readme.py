"""The README's "From Python" example runs as printed."""
import os
import re
import subprocess
import sys


def test_readme_python_example_runs():
    readme = open(os.path.join(os.path.dirname(__file__), "..", "..", "README.md")).read()
    section = readme[readme.index("## From Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    answered, clearance = p.stdout.split()
    assert answered in ("True", "False") and float(clearance) > 0
