"""Figures of runs and evaluations, and the readers of their tables and traces behind the study's reports.

Each tool runs as a module from the repository root, e.g. `/usr/bin/python3 -m plots.safety_stats results/safety`
(or with the root on PYTHONPATH); its docstring gives its options.
"""
