"""Prediction-guided next-best-view planning.

Importing the package registers the Gymnasium environment ``prednbv/NBV-v0``, so ``import gymnasium, prednbv``
then ``gymnasium.make("prednbv/NBV-v0")`` works (Gymnasium 1.x has no plugin entry points to do it instead).
"""

from prednbv import envs as _envs  # noqa: F401  (registers prednbv/NBV-v0)
