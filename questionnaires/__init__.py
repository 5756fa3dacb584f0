"""SUS, raw NASA-TLX and the Van der Laan acceptance scale: items as data, validation, scoring.

Forms live as versioned data files in ``questionnaires/instruments``; they are
loaded into frozen ``Instrument`` values, answers are checked with
``validate_answers`` (``check_answers`` keeps the result as ``CheckedAnswers``,
which the study store trusts) and scored with the generic, pure ``score``.
"""

from questionnaires.errors import (
    AnswerError,
    InstrumentFileError,
    QuestionnaireError,
    UnknownInstrumentError,
)
from questionnaires.instrument import (
    BipolarResponse,
    Instrument,
    Item,
    ItemTransform,
    LikertResponse,
    Response,
    Subscale,
    TickScaleResponse,
)
from questionnaires.library import InstrumentLibrary, builtin_instrument
from questionnaires.loading import instrument_from_mapping, load_instrument, parse_instrument
from questionnaires.scoring import item_score, score, score_bounds, subscale_score
from questionnaires.standard import (
    ACCEPTANCE,
    SUS,
    TLX,
    TLX_SCALES,
    acceptance_scores,
    raw_tlx,
    sus_score,
)
from questionnaires.validation import CheckedAnswers, answer_problem, check_answers, validate_answer, validate_answers

__all__ = [
    "ACCEPTANCE",
    "SUS",
    "TLX",
    "TLX_SCALES",
    "AnswerError",
    "BipolarResponse",
    "CheckedAnswers",
    "Instrument",
    "InstrumentFileError",
    "InstrumentLibrary",
    "Item",
    "ItemTransform",
    "LikertResponse",
    "QuestionnaireError",
    "Response",
    "Subscale",
    "TickScaleResponse",
    "UnknownInstrumentError",
    "acceptance_scores",
    "answer_problem",
    "builtin_instrument",
    "check_answers",
    "instrument_from_mapping",
    "item_score",
    "load_instrument",
    "parse_instrument",
    "raw_tlx",
    "score",
    "score_bounds",
    "subscale_score",
    "sus_score",
    "validate_answer",
    "validate_answers",
]
