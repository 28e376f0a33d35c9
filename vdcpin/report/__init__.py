"""One self-contained page per study, ``report.html`` in its output directory: to open without
a server, read and send. One module per study; :mod:`.page` holds what they share."""

from .comparison import write_comparison_report
from .reproduction import write_reproduction_report
from .sweep import write_sweep_report
from .tuning import write_tuning_report

__all__ = [
    "write_comparison_report",
    "write_reproduction_report",
    "write_sweep_report",
    "write_tuning_report",
]
