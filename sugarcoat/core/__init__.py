"""Sugarcoat subpackage."""
