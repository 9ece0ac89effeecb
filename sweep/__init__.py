"""Sweeps of trainings and evaluations, here or on Slurm, and the tables and figures collected from them.

The command line is `launch_scripts/sweep.sh` (`python3 -m sweep.sweep`, README.md beside this file);
`python3 -m sweep.collect SWEEP_DIR` collects a sweep folder directly. Run from the repository root, or with it
on PYTHONPATH (the launch scripts set it).
"""
