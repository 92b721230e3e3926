"""The report: the paper's tables and figures from results files (never reruns an experiment).
Entry point: ``python -m torch_proxpi.report DIR [DIR ...]`` (report/document.py)."""
