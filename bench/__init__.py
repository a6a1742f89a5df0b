"""Benchmarks against raw-rclpy baselines run in the same invocation: ``python -m bench.<name>``."""
