"""Plots (PNG) and rerun recordings (.rrd)."""
