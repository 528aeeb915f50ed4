"""Noise identification from sensor logs (``wmr-sense noise-id``, docs/noise_id.md): readers of
static logs, the Allan deviation and its noise terms, range, compass and encoder fits, the sensor
files they write, their plots, static logs from a sensor's own code, and the heading-error growth
of gyro-only integration."""
