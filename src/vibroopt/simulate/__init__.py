"""Simulators: a design in, metrics (and for the reference, time series) out."""
