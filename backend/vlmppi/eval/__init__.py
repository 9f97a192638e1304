"""Evaluation: flight metrics (the paper's tables), trials, reports."""
