"""Offline tools for Mimic: test fixtures (training.fixtures) and, later, model training."""
