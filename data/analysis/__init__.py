"""Experimenter analysis of a study store: completeness, the paper's Table 5, within-subject tests, figures.

Modules (pandas, scipy and matplotlib are imported by them, not here, so that the
command line stays quick to start):

- ``study``: ``load_study`` reads a store once, read-only, into ``StudyData``;
- ``completeness``: who finished which condition, redone phases, what is excluded and why;
- ``measures``: Table 5's measures and the complete blocks of the tests;
- ``stats``: Friedman with Kendall's W, Wilcoxon signed-rank, Holm (pure, scipy.stats; the paper's claims use them too);
- ``table5``, ``within``: Table 5 and the tests of every measure, order effects;
- ``timeseries``: uncertain-state ratio, feedback per minute and learning curves over session time;
- ``results``: ``analyze`` gives the ``Analysis``, every result of the report (pure);
- ``markdown``, ``formatting``: Markdown tables and the report's number formats;
- ``sections``: the text of report.md (``render_markdown``);
- ``figures``: the PNG figures (matplotlib Agg), ``draw_figures``;
- ``report``: ``write_report``, ``run_analysis`` (report.md with its CSVs and figures), the facade of the above;
- ``command``: the ``icreate analyze`` subcommand.
"""
