"""Reports of a scenario run as one self-contained HTML page: ``ocp run FILE --report report.html``
or ``run_scenario(path, report="report.html")``.

The page holds every task's tables (trim state, controls and outputs; modes with handling-quality
levels and stability derivatives; sweep points; simulation samples; a maneuver's accuracy and mesh),
its verdict and summary line, and its figures embedded as ``data:`` URIs: it references no file and
no network address, and needs no script. Values are shown in the display units in force
(:mod:`ocp.core.display`).

- :mod:`ocp.report.page`: the page, its table of contents and task sections; :func:`write_report`
- :mod:`ocp.report.steady_sections`, :mod:`ocp.report.linear_sections`,
  :mod:`ocp.report.solve_sections`: the sections of each task kind
- :mod:`ocp.report.elements`: escaped text, numbers in display units, tables, badges
- :mod:`ocp.report.embed`: figures and the files a task wrote
- :mod:`ocp.report.style`: the inline style sheet
"""

from ocp.report.page import render_report, write_report

__all__ = ["render_report", "write_report"]
