"""The run report: ``report.json`` (every number shown, with its store and grid) and ``report.html``
(every figure, its caption and numbers, the key numbers per slope) in the run directory."""

from .html import write_report
from .numbers import read_json, write_json

__all__ = ["read_json", "write_json", "write_report"]
