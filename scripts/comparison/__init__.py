"""The report of ``scripts/compare_flowengine.py``: ``comparison.md``, its figures and its CSV files, all made from
the measured results dict the script assembles.

It is report code, not part of the installed :mod:`msflow` package: the script puts ``scripts/`` on ``sys.path``
and imports it from there.  :func:`comparison.report.write` is the entry point; :mod:`comparison.lookup` names the
methods the script runs and the report looks up; :mod:`comparison.analysis` derives the numbers (distances, cost
ratios, noise floors) without changing the results it is given; one function per section of the document turns
them into text (:mod:`comparison.header`, :mod:`comparison.shear`, :mod:`comparison.maps`,
:mod:`comparison.scaling`, :mod:`comparison.targets`, :mod:`comparison.verdict`), with the figures in
:mod:`comparison.figures` and the CSV files in :mod:`comparison.csvfiles`.  What the prose says of how the runs
were made (stresses, speeds, moduli, versions, thread counts, limits) comes from :mod:`comparison.facts`: from the
results, or from the library constant that set it, never typed into the text.
"""
