"""``top experiments``: the thesis's chapter 5 experiments and an extended set, run in the
simulator, scored as the thesis scores them and reported beside the thesis's own numbers.

``catalog`` (experiments and tries) over ``layouts`` and ``placing`` (what lies where),
``runner`` (sequential or a process pool), ``outcome`` (one try's result), ``tally`` and
``series`` (category totals, reduced maxima, Wilson intervals), ``thesis_results`` (the
thesis's tables), ``report_md``, ``chart`` and ``store`` (the files a run writes).
"""
