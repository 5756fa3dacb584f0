"""The questionnaire's item views: one per item kind, behind one interface (``ItemView``), and the map between them.

- ``base``: the interface, the frame items are laid out in, the keyboard and
  mouse state inside items (``Interaction``) and what a view replies (``Reply``).
- ``scales``: the rating scales: the TLX tick line, SUS matrix rows, acceptance's adjective pairs.
- ``fields``: a single choice, a number, a free text (with "Prefer not to say").
- ``ranking``: the ranking list.

``VIEWS`` maps each response kind (``questionnaires``) to its view; ``view_for``
builds the view of an item.
"""

from __future__ import annotations

from app.scenes.items.base import Frame, Interaction, ItemView, Reply
from app.scenes.items.fields import ChoiceView, FreeTextView, NumberView
from app.scenes.items.ranking import RankingView
from app.scenes.items.scales import BipolarView, MatrixRowView, TickView, draw_review_header
from questionnaires import Item

VIEWS: dict[str, type[ItemView]] = {
    "likert": MatrixRowView,
    "tick_scale": TickView,
    "bipolar": BipolarView,
    "single_choice": ChoiceView,
    "number": NumberView,
    "free_text": FreeTextView,
    "ranking": RankingView,
}
"""The view of each response kind."""


def view_for(item: Item, frame: Frame, top: int = 0) -> ItemView:
    """The view of ``item`` in ``frame``, its top edge at ``top``."""
    return VIEWS[item.kind].variant(item)(item, frame, top)


__all__ = [
    "VIEWS",
    "Frame",
    "Interaction",
    "ItemView",
    "Reply",
    "draw_review_header",
    "view_for",
]
