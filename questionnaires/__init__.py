"""SUS, raw NASA-TLX, the Van der Laan acceptance scale and the study's other forms: items as data, validation, scoring.

Beside the three rating scales, the built-in forms are a demographics and prior
experience form, a comment after each session, a ranking of the conditions met
and an open question at the end (free text, single choice, number and ranking items).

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
    Answer,
    BipolarResponse,
    FreeTextResponse,
    Instrument,
    Item,
    ItemTransform,
    LikertResponse,
    NumberResponse,
    RankingResponse,
    RankOption,
    Response,
    SingleChoiceResponse,
    Subscale,
    TickScaleResponse,
    with_ranking_options,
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
    "Answer",
    "FreeTextResponse",
    "NumberResponse",
    "RankOption",
    "RankingResponse",
    "SingleChoiceResponse",
    "with_ranking_options",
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
