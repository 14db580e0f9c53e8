"""Reports: computations over a workspace that end in figures and tables.

:func:`compare_models` reproduces the model comparison of Section VI of the
paper over a workspace section and :func:`write_comparison` writes its maps,
per-pose CSV and ``summary.json``; :mod:`wrenchset.report.figures` holds the
plotting helpers the reports share.  :func:`write_workspace_report` writes the
workspace feasibility report of a sweep (:mod:`wrenchset.sweep`), whose headline
figures :func:`summarize` computes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .compare import COMPARED_MODELS, REFERENCE_MODEL, ModelComparison, compare_models, write_comparison
    from .figures import region_outline, save_figure, section_map
    from .summary import summarize, summary_markdown
    from .workspace_report import ReportFiles, write_workspace_report

__all__ = [
    "COMPARED_MODELS",
    "REFERENCE_MODEL",
    "ModelComparison",
    "compare_models",
    "write_comparison",
    "region_outline",
    "save_figure",
    "section_map",
    "ReportFiles",
    "summarize",
    "summary_markdown",
    "write_workspace_report",
]

# matplotlib, plotly and the sweep's kernels are imported by the module that needs them, on first use.
__getattr__, __dir__ = attach(__name__, {
    "COMPARED_MODELS": ".compare",
    "REFERENCE_MODEL": ".compare",
    "ModelComparison": ".compare",
    "compare_models": ".compare",
    "write_comparison": ".compare",
    "region_outline": ".figures",
    "save_figure": ".figures",
    "section_map": ".figures",
    "ReportFiles": ".workspace_report",
    "summarize": ".summary",
    "summary_markdown": ".summary",
    "write_workspace_report": ".workspace_report",
})
