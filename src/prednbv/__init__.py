"""Prediction-guided next-best-view planning."""
