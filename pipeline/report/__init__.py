"""The run report: ``report.html`` (every figure, its caption, the key numbers) in the run directory."""

from .html import write_report
from .numbers import key_numbers

__all__ = ["key_numbers", "write_report"]
