"""Simulated-teacher experiments: the paper's Tables 1-4 and Fig. 6."""
