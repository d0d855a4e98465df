"""Offline analysis of session logs: re-perception, bug finding, metrics, reports, Rerun export.

- :mod:`~robotest.analyzer.session`: a log read into memory (photos stay in the file);
- :mod:`~robotest.analyzer.bugs`: crash bugs (deduplicated) and compatibility bugs, from events;
- :mod:`~robotest.analyzer.metrics`: screens, travel, phase times; coverage and perception accuracy
  from simulator truth (evaluation only);
- :mod:`~robotest.analyzer.reperceive` and :mod:`~robotest.analyzer.params`: perception run again
  over the logged photos, with ``--param`` overrides, compared with what was recorded;
- :mod:`~robotest.analyzer.analysis`, :mod:`~robotest.analyzer.report`,
  :mod:`~robotest.analyzer.plots`, :mod:`~robotest.analyzer.frames`: ``robotest analyze``;
- :mod:`~robotest.analyzer.rerun_export`: ``robotest view``.
"""
