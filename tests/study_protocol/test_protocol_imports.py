"""The import rules of docs/architecture.md: protocol, questionnaires and the store load neither torch nor pygame."""

import subprocess
import sys


def test_protocol_questionnaires_and_store_import_no_torch_pygame_or_pandas():
    code = (
        "import sys, study_protocol, questionnaires, data; "
        "print(sorted(m for m in ('torch', 'pygame', 'pandas', 'learner', 'app') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert result.stdout.strip() == "[]"
