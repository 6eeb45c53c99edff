"""The end of the data flow: typed episode records in; tables, curves, reports and figures out.

``tables`` (Table II, coverage curves, AUCs, thresholds), ``comparisons`` (at equal flight, at distance budgets,
against the offline reference), ``reports`` (one episode: result.json, report.html,
PNGs), ``benchmark_report`` (a benchmark's tables and curves) and ``viz`` (interactive HTML and PNG snapshots).
"""
