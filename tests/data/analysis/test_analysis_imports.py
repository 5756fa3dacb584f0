"""The import rules of docs/architecture.md for the analysis: ``data`` never imports ``app``; the command module is cheap to import."""

import subprocess
import sys


def loaded_after(statement):
    code = f"import sys; {statement}; print(sorted(m for m in {FORBIDDEN!r} if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    return result.stdout.strip()


FORBIDDEN = ("app", "pygame", "torch", "learner", "pandas", "matplotlib", "scipy")


def test_the_command_module_imports_nothing_heavy():
    assert loaded_after("import data.analysis.command") == "[]"


def test_the_analysis_imports_no_app_pygame_torch_or_learner():
    assert loaded_after("import data.analysis.report") == "['matplotlib', 'pandas', 'scipy']"
