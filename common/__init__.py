"""The floor of the house: small shared pieces that import nothing of the project.

- ``common.checks``: range checks for frozen settings (one message style everywhere).
- ``common.arguments``: value types of the command lines (numbers with a range).
- ``common.vocabulary``: the enums every floor speaks (feedback kinds, session kinds, statuses,
  query causes) and ``EpisodeCounts``, the one type of an episode's counters.
"""
