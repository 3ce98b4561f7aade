"""The interactive report: one self-contained HTML page (plotly) and its data as JSON.

- :func:`write_report`: ``report.html`` and ``report.json`` of a
  :class:`~baseplace.study.report_data.Report` (:func:`~baseplace.study.build_report`);
- :func:`render`, :func:`report_document`: the page's HTML and its data, written by nobody.

Only this package imports plotly.
"""

from .document import report_document
from .page import PLOT_IDS, render, write_report

__all__ = ["PLOT_IDS", "render", "report_document", "write_report"]
