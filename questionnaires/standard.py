"""The three questionnaires of the paper's user study (Sect. 4.1.2, Table 5), scored by name.

Thin, pure wrappers over the generic scorer with the built-in forms, for
analysis code that wants ``sus_score(answers)`` rather than a library lookup.
"""

from __future__ import annotations

from questionnaires.library import builtin_instrument
from questionnaires.scoring import score
from questionnaires.validation import Answers

SUS = "sus"
TLX = "tlx"
ACCEPTANCE = "acceptance"
TLX_SCALES = ("mental_demand", "physical_demand", "temporal_demand", "performance", "effort", "frustration")


def sus_score(answers: Answers, version: str | None = None) -> float:
    """The SUS score, 0..100 in steps of 2.5 (Brooke 1996)."""
    return score(builtin_instrument(SUS, version), answers)["score"]


def raw_tlx(answers: Answers, version: str | None = None) -> dict[str, float]:
    """The raw TLX: ``"mean"`` of the six ratings and each scale by name, all 0..100 (Hart 2006)."""
    return score(builtin_instrument(TLX, version), answers)


def acceptance_scores(answers: Answers, version: str | None = None) -> dict[str, float]:
    """``"usefulness"`` and ``"satisfying"``, each -2..+2 (Van der Laan et al. 1997)."""
    return score(builtin_instrument(ACCEPTANCE, version), answers)
