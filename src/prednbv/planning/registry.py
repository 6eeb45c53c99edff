"""The one planner registry: name → how to build it, its options class and presets, what it needs.

Add a planner: write its module (a :class:`~prednbv.planning.base.Planner` subclass and a factory), decorate the
factory with :func:`register_planner`, and import the module in ``prednbv/planning/__init__.py``::

    @register_planner("mine", options=MyOptions, summary="what it does, in one line")
    def _mine(inputs: PlannerInputs) -> Planner:
        return MyPlanner(inputs.options)

``make_planner("mine")``, ``prednbv run --planner mine`` and ``--option KEY=VALUE`` then know it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, NamedTuple

from prednbv.errors import ConfigError, check_choice

NEEDS = ("", "completer", "scene")


class PlannerInputs(NamedTuple):
    """What a factory may build a planner from."""

    options: object
    """The planner's options (an instance of its spec's options class, or None where it takes none)."""
    completer: object = None
    """A :class:`~prednbv.completion.base.Completer` (for planners that need one)."""
    scene: object = None
    """The :class:`~prednbv.scene.scene.Scene` (for planners handed the truth)."""
    surface_samples: int = 20000
    """Samples of the true surface a planner handed the truth draws."""


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner."""

    name: str
    factory: Callable[[PlannerInputs], object]
    options: type | None = None
    """The options dataclass (None: the planner takes no options)."""
    presets: dict = field(default_factory=dict)
    """Named option sets besides the default, name → a function returning options (e.g. 'release')."""
    default: Callable[[], object] | None = None
    """The options it runs with unless told otherwise (None: ``options()``)."""
    needs: str = ""
    """'completer' (predicts with one), 'scene' (is handed the true scene) or ''."""
    predicts_with: str = "none"
    """What it predicts with, for results ('true surface', 'observed cloud', ...; a completer's own name wins)."""
    summary: str = ""
    """One line for help texts."""

    def default_options(self):
        """The options it runs with unless told otherwise (None: it takes none)."""
        if self.options is None:
            return None
        return self.default() if self.default is not None else self.options()

    def preset(self, name: str):
        """The options of preset ``name``; ConfigError naming the planner's presets otherwise."""
        if name not in self.presets:
            have = ", ".join(self.presets) or "none"
            raise ConfigError(f"planner {self.name} has no {name!r} preset (its presets: {have})")
        return self.presets[name]()


REGISTRY: dict[str, PlannerSpec] = {}
"""Every registered planner, in registration order (the order tables and help texts use)."""


def register_planner(name: str, **spec):
    """Decorator: register ``factory(inputs: PlannerInputs) -> Planner`` under ``name`` with the
    :class:`PlannerSpec` fields ``spec``."""
    def register(factory):
        if name in REGISTRY:
            raise ConfigError(f"a planner named {name!r} is registered already")
        check_choice("needs", spec.get("needs", ""), NEEDS)
        REGISTRY[name] = PlannerSpec(name, factory, **spec)
        return factory
    return register


def planner_spec(name: str) -> PlannerSpec:
    """The :class:`PlannerSpec` of ``name``; ConfigError naming the known planners otherwise."""
    if name not in REGISTRY:
        raise ConfigError(f"unknown planner {name!r}; choose one of {', '.join(REGISTRY)}")
    return REGISTRY[name]


def make_planner(name: str, *, completer=None, scene=None, options=None, surface_samples: int = 20000):
    """Build planner ``name`` with ``options`` (None: its default options); ``completer`` for planners that predict
    with one, ``scene`` for those handed the truth."""
    spec = planner_spec(name)
    if spec.needs == "completer" and completer is None:
        raise ConfigError(f"the {name} planner needs a completer (e.g. a PoinTrCompleter)")
    if spec.needs == "scene" and scene is None:
        raise ConfigError(f"the {name} planner needs the scene whose true surface it is given")
    if options is None:
        options = spec.default_options()
    elif spec.options is None or not isinstance(options, spec.options):
        want = "no options" if spec.options is None else spec.options.__name__
        raise ConfigError(f"planner {name} takes {want}, got {type(options).__name__}")
    return spec.factory(PlannerInputs(options, completer, scene, surface_samples))
