"""Next-best-view planning: occupancy map, paths, candidate views, view scoring, planners and the episode loop.

Planners (all behind :class:`prednbv.planning.base.Planner`), by name for :func:`make_planner`:
``prednbv`` (Pred-NBV with a completer, robust to a wrong prediction), ``prednbv-paper`` (the paper's algorithm
exactly: :meth:`~prednbv.planning.prednbv_planner.PredNBVOptions.paper`), ``observed`` (Pred-NBV scoring
against the observed cloud),
``oracle`` (Pred-NBV given the true surface), ``frontier`` (frontier voxels weighted toward the target, our
stronger baseline), ``basic_nbv`` (the paper's baseline: Aleotti et al. 2014 as the authors configured and
modified it), ``offline`` (the true mesh before take-off: a greedy set cover of views flown as one short tour) and
``random``. Importing this package loads OctoMap and OMPL but never torch.
"""

from __future__ import annotations

PLANNERS = ("prednbv", "prednbv-paper", "basic_nbv", "frontier", "oracle", "offline", "observed", "random")
"""Every planner by name, in the one order tables, help texts and defaults use."""

PREDNBV_FAMILY = ("prednbv", "prednbv-paper", "observed", "oracle")
"""Planners built on Pred-NBV's scoring, configured by :class:`~prednbv.planning.prednbv_planner.PredNBVOptions`."""


def default_options(name: str):
    """The options planner ``name`` runs with unless told otherwise (None: it takes no options)."""
    cls = options_class(name)
    if name == "prednbv-paper":
        return cls.paper()
    return None if cls is None else cls()


def options_class(name: str):
    """The options dataclass planner ``name`` is configured by (None: it takes no options)."""
    if name in PREDNBV_FAMILY:
        from prednbv.planning.prednbv_planner import PredNBVOptions

        return PredNBVOptions
    if name == "basic_nbv":
        from prednbv.planning.basic_nbv import BasicNBVOptions

        return BasicNBVOptions
    if name == "offline":
        from prednbv.planning.offline import OfflineOptions

        return OfflineOptions
    return None


def make_planner(name: str, *, completer=None, scene=None, options=None, surface_samples: int = 20000):
    """Build a planner by name.

    completer : a :class:`prednbv.completion.base.Completer` (``prednbv`` only).
    scene : the :class:`~prednbv.scene.scene.Scene` whose true surface the ``oracle`` and ``offline`` are given.
    options : the planner's options dataclass (:func:`options_class`): a
        :class:`~prednbv.planning.prednbv_planner.PredNBVOptions` for the Pred-NBV family, a
        :class:`~prednbv.planning.basic_nbv.BasicNBVOptions` for ``basic_nbv``, an
        :class:`~prednbv.planning.offline.OfflineOptions` for ``offline``.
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
    if name == "basic_nbv":
        from prednbv.planning.basic_nbv import BasicNBVPlanner

        return BasicNBVPlanner(options)
    if name == "offline":
        from prednbv.planning.offline import OfflinePlanner

        if scene is None:
            raise ConfigError("the offline planner needs the scene whose true mesh it is given")
        return OfflinePlanner(scene, options, surface_samples=surface_samples)
    from prednbv.planning.prednbv_planner import ObservedCompleter, PredNBVPlanner

    if name == "observed":
        return PredNBVPlanner(ObservedCompleter(), options, name="observed")
    if name == "oracle":
        from prednbv.planning.oracle import OraclePlanner

        if scene is None:
            raise ConfigError("the oracle planner needs the scene whose true surface it is given")
        return OraclePlanner(scene.surface_samples(surface_samples, seed=1), options)
    if completer is None:
        raise ConfigError(f"the {name} planner needs a completer (e.g. a PoinTrCompleter)")
    return PredNBVPlanner(completer, options or default_options(name), name=name)
