"""The accuracy report behind ``dermis demo``: one HTML page with pictures, plots and error tables."""

from dermis.report.demo import STEPS, DemoRun, run_demo
from dermis.report.settings import DemoSettings

__all__ = ["STEPS", "DemoRun", "DemoSettings", "run_demo"]
