"""Next-best-view planning: occupancy map, paths, candidate views, view scoring, planners and the episode loop.

Planners (all behind :class:`prednbv.planning.base.Planner`), by name for :func:`make_planner`:
``prednbv`` (Pred-NBV with a completer), ``observed`` (Pred-NBV scoring against the observed cloud),
``oracle`` (Pred-NBV given the true surface), ``frontier`` (Aleotti et al. 2014 as the paper modified it) and
``random``. Importing this package loads OctoMap and OMPL but never torch.
"""

from __future__ import annotations

PLANNERS = ("prednbv", "observed", "oracle", "frontier", "random")


def make_planner(name: str, *, completer=None, scene=None, options=None, surface_samples: int = 20000):
    """Build a planner by name.

    completer : a :class:`prednbv.completion.base.Completer` (``prednbv`` only).
    scene : the :class:`~prednbv.scene.scene.Scene` whose true surface the ``oracle`` is given.
    options : a :class:`~prednbv.planning.prednbv_planner.PredNBVOptions` for the Pred-NBV family.
    """
    from prednbv.errors import ConfigError

    if name not in PLANNERS:
        raise ConfigError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}")
    if name == "random":
        from prednbv.planning.random_planner import RandomPlanner

        return RandomPlanner()
    if name == "frontier":
        from prednbv.planning.frontier import FrontierPlanner

        return FrontierPlanner()
    from prednbv.planning.prednbv_planner import ObservedCompleter, PredNBVPlanner

    if name == "observed":
        return PredNBVPlanner(ObservedCompleter(), options, name="observed")
    if name == "oracle":
        from prednbv.planning.oracle import OraclePlanner

        if scene is None:
            raise ConfigError("the oracle planner needs the scene whose true surface it is given")
        return OraclePlanner(scene.surface_samples(surface_samples, seed=1), options)
    if completer is None:
        raise ConfigError("the prednbv planner needs a completer (e.g. a PoinTrCompleter)")
    return PredNBVPlanner(completer, options)
