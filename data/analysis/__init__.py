"""Experimenter analysis of a study store: completeness, the paper's Table 5, within-subject tests, figures.

Modules (pandas, scipy and matplotlib are imported by them, not here, so that the
command line stays quick to start):

- ``study``: ``load_study`` reads a store once, read-only, into ``StudyData``;
- ``completeness``: who finished which condition, redone phases, what is excluded and why;
- ``measures``: Table 5's measures and the complete blocks of the tests;
- ``stats``: Friedman with Kendall's W, Wilcoxon signed-rank, Holm (pure, scipy.stats);
- ``table5``, ``within``: Table 5 and the tests of every measure, order effects;
- ``timeseries``: uncertain-state ratio, feedback per minute and learning curves over session time;
- ``figures``: the PNG figures (matplotlib Agg);
- ``report``: ``analyze``, ``write_report``, ``run_analysis`` (report.md with its CSVs and figures);
- ``command``: the ``icreate analyze`` subcommand.
"""
