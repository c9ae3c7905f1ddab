"""The one registry of search strategies (the paper's *approaches*).

``run_search``, the ``@wpgen.search`` marker, ``--wpgen-strategy``, ``wpgen search``,
``wpgen experiment`` and the analysis tables all look strategies up here.  Imports
nothing heavy: the pytest plugin uses it while parsing options.

>>> from pytest_wpgen import approaches
>>> approaches.names()
('seed', 'comb', 'rnd', 'random')
>>> approaches.get("comb").label
'WPgen_comb'
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Approach", "STRATEGIES", "DEFAULT", "POP_SIZE", "names", "get", "label", "seedings", "check_budget"]


@dataclass(frozen=True)
class Approach:
    """A search strategy: one of the paper's approaches (the option and marker argument ``strategy``).

    name : what users type (``"comb"``).
    label : the paper's name (``"WPgen_comb"``).
    seeding : the initial population of NSGA-II (Alg. 1 of the paper), or None for the
        random-search baseline.
    description : one line for help texts.
    """

    name: str
    label: str
    seeding: str | None
    description: str


_REGISTRY: tuple[Approach, ...] = (
    Approach("seed", "WPgen_seed", "seed", "NSGA-II from the plan and closeness seeds (Algorithm 1)"),
    Approach("comb", "WPgen_comb", "comb", "NSGA-II from the plan, closeness seeds and uniform random sets"),
    Approach("rnd", "WPgen_rnd", "rnd", "NSGA-II from the plan and uniform random sets"),
    Approach("random", "RS", None, "random search (a fresh uniform population every generation)"),
)

#: The strategy names, in the paper's order.
STRATEGIES: tuple[str, ...] = tuple(s.name for s in _REGISTRY)
#: The strategy of a search that names none (every entry point: run_search, the marker, wpgen search).
DEFAULT = "comb"
#: The population size of every approach, as in the paper.
POP_SIZE = 10


def names() -> tuple[str, ...]:
    """Every strategy name, in the paper's order (seed, comb, rnd, random)."""
    return STRATEGIES


def get(name: str) -> Approach:
    """The strategy called ``name``; ``ValueError`` listing the known names otherwise."""
    for strategy in _REGISTRY:
        if strategy.name == name:
            return strategy
    raise ValueError(f"unknown strategy {name!r}; known: {', '.join(STRATEGIES)}")


def label(name: str) -> str:
    """The paper's name of a strategy (``"WPgen_seed"``, ..., ``"RS"``); unknown names unchanged."""
    for strategy in _REGISTRY:
        if strategy.name == name:
            return strategy.label
    return name


def seedings() -> tuple[str, ...]:
    """The NSGA-II seedings (the strategies that have one)."""
    return tuple(s.seeding for s in _REGISTRY if s.seeding is not None)


def check_budget(budget: int, pop_size: int) -> None:
    """Every approach evaluates whole populations: ``ValueError`` when ``budget`` < ``pop_size``."""
    if budget < pop_size:
        raise ValueError(f"budget = {budget} is smaller than pop_size = {pop_size}")
