"""Profiles: one named reading of the WPgen method, carried from the entry points into the results.

The paper and its authors' MATLAB code differ in how they classify sub-paths,
divide fit_unstable, bound the search and report the front (``NOTES`` §1 of the
project).  A :class:`Profile` gathers every such choice in one frozen value;
``run_search(profile=...)``, ``wpgen search/experiment/report --profile``, the
plugin's ``--wpgen-profile`` (ini ``wpgen_profile``) all take a profile name,
and every result file and campaign manifest records the profile it was made with.

Two are registered:

``"paper"`` (the default)
    the paper's text: roll, pitch and yaw for every vessel, threshold 0.1,
    the autocovariance (leg mean removed), legs as the guidance switches them,
    fit_unstable over the original plan's leg lengths, the ±Δ box (depth
    ``z ± Δ``, not above the surface, not clipped by a vessel's depth rating),
    and PlatEMO's front (the non-dominated members of the final population),
    which the paper's NSGA-II runs reported.

``"authors-code"``
    ``Karolinenylaender/MSSwaypointsSearch`` to the letter where its code answers
    (``experiments/authors-code-reading.md``): surge and sway for the Mariner,
    threshold 0.01, the autocorrelation of the raw samples, their peak rule,
    their leg split at the first sample within R_switch, fit_unstable over the
    distance between the switch positions, fit_distWPs as the sum of the
    per-waypoint distances, depth in ``[0, z + Δ]``; seeded individuals are
    copies of the plan with 1-4 changes of U(-5, 5) m (``seedPopulation.m``),
    no duplicate elimination, and the front is that of the union of the parent
    populations ``WPgen.m`` saves (every random-search batch), as their
    ``calculateHV.m`` reads it.

``"authors-objectives"``
    the authors' classification and fit_unstable under the paper's search: what
    ``"authors-code"`` was before it followed the seeding, the distance's form,
    the duplicates and the front of their code (the committed campaign's first
    ``authors-code`` runs were made with it).

>>> from pytest_wpgen import profiles
>>> profiles.names()
('paper', 'authors-code', 'authors-objectives')
>>> profiles.get("authors-code").classifier_for("mariner").signals
('surge', 'sway')

A variant is a :meth:`Profile.replace` away, e.g. the paper's reading within the
Remus 100's 100 m rating: ``profiles.get("paper").replace(name="paper-rated", depth_rating=True)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from .engine.fitness import DISTANCE_FORMS, MIN_SPAN, UNSTABLE_DENOMINATORS
from .engine.classify import LEG_SPLITS, PEAK_RULES, SIGNALS, ClassifierSettings
from .engine.hypervolume import HV_NORMALISATIONS
from .engine.seeding import SEEDING_FORMS

__all__ = ["FRONTS", "DEPTH_BOUNDS", "SEEDING_FORMS", "DEFAULT", "Profile", "PAPER", "AUTHORS_CODE",
           "AUTHORS_OBJECTIVES", "names", "get"]

#: Which cases of a search are its Pareto front: the non-dominated members of the
#: final population (PlatEMO's result), of every evaluation (the archive), or of the
#: union of the parent populations the authors' ``WPgen.m`` saves (the initial population
#: and every population a selection made, but the last; for random search every batch).
FRONTS = ("final-population", "archive", "saved-parents")

#: How the searched depth is bounded below: ``z - Δ`` at the surface at most (the
#: paper's ±Δ box), or the surface itself (the authors' code: ``[0, z + Δ]``).
DEPTH_BOUNDS = ("plan-delta", "surface")
#: The profile used when none is named.
DEFAULT = "paper"
#: The fields that say how a search's results are read (which front, how its hypervolume is
#: normalised), not how it searches: a run made before one of them changed is still a run of
#: the profile.
READING_FIELDS = ("front", "hypervolume")


@dataclass(frozen=True)
class Profile:
    """Every choice that differs between readings of the method.

    name, description : how the profile is called and what it is.
    signals : classified signals of every vessel not in ``vessel_signals``.
    vessel_signals : ``(vessel name, signals)`` pairs overriding ``signals``.
    threshold, remove_mean, peak_rule, leg_split, min_peak_distance : the
        classifier (:class:`~pytest_wpgen.engine.classify.ClassifierSettings`).
    unstable_denominator : fit_unstable's ``"plan"`` or ``"switch"`` (:mod:`pytest_wpgen.engine.fitness`).
    min_span : the floor (m) of a leg's travelled span under the ``"switch"`` denominator (this
        project's choice: the authors' code has none, and a span of 0 m gives Inf there).
    distance : fit_distWPs' form, one of :data:`~pytest_wpgen.engine.fitness.DISTANCE_FORMS`.
    seeding : how seeded individuals are drawn, one of :data:`SEEDING_FORMS`.
    eliminate_duplicates : NSGA-II drops offspring equal to a member (pymoo's choice; the
        authors' code keeps them).
    hypervolume : how a campaign's hypervolumes are normalised, one of
        :data:`~pytest_wpgen.engine.hypervolume.HV_NORMALISATIONS`.
    depth_bounds : one of :data:`DEPTH_BOUNDS`.
    depth_rating : clip the searched depth to the vessel's rating (``max_depth``,
        e.g. the Remus 100's 100 m) and refuse deeper plans; off: search the
        profile's whole space and simulate deeper plans as MSS does.
    front : one of :data:`FRONTS`; the front the report uses for this profile.
    """

    name: str
    description: str = ""
    signals: tuple[str, ...] = ("roll", "pitch", "yaw")
    vessel_signals: tuple[tuple[str, tuple[str, ...]], ...] = ()
    threshold: float = 0.1
    remove_mean: bool = True
    peak_rule: str = "paper"
    leg_split: str = "guidance"
    min_peak_distance: float = 0.01
    unstable_denominator: str = "plan"
    depth_bounds: str = "plan-delta"
    depth_rating: bool = False
    front: str = "final-population"
    min_span: float = MIN_SPAN
    distance: str = "euclidean"
    seeding: str = "algorithm-1"
    eliminate_duplicates: bool = True
    hypervolume: str = "platemo"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a profile needs a name; got {self.name!r}")
        object.__setattr__(self, "signals", tuple(self.signals))
        pairs = self.vessel_signals.items() if isinstance(self.vessel_signals, Mapping) else self.vessel_signals
        object.__setattr__(self, "vessel_signals", tuple((str(v), tuple(s)) for v, s in pairs))
        for choice, known, what in ((self.unstable_denominator, UNSTABLE_DENOMINATORS, "fit_unstable denominator"),
                                    (self.depth_bounds, DEPTH_BOUNDS, "depth bound"),
                                    (self.front, FRONTS, "front"),
                                    (self.distance, DISTANCE_FORMS, "fit_distWPs form"),
                                    (self.seeding, SEEDING_FORMS, "seeding"),
                                    (self.hypervolume, HV_NORMALISATIONS, "hypervolume normalisation"),
                                    (self.peak_rule, PEAK_RULES, "peak rule"),
                                    (self.leg_split, LEG_SPLITS, "leg split")):
            if choice not in known:
                raise ValueError(f"profile {self.name!r}: unknown {what} {choice!r}; known: {', '.join(known)}")
        for flag in ("depth_rating", "eliminate_duplicates"):
            if not isinstance(getattr(self, flag), bool):
                raise ValueError(f"profile {self.name!r}: {flag} must be True or False; got {getattr(self, flag)!r}")
        if not (isinstance(self.min_span, (int, float)) and not isinstance(self.min_span, bool)
                and 0.0 < self.min_span < float("inf")):
            raise ValueError(f"profile {self.name!r}: min_span must be a positive number of metres; "
                             f"got {self.min_span!r}")
        for _, signals in ((None, self.signals), *self.vessel_signals):
            bad = [s for s in signals if s not in SIGNALS]
            if bad:
                raise ValueError(f"profile {self.name!r}: unknown signal(s) {bad}; known: {', '.join(SIGNALS)}")
        self.classifier_for("")                                   # validates threshold and the rest

    # ---- what the rest of the package asks of a profile ------------------------------
    def signals_for(self, vessel: str) -> tuple[str, ...]:
        """The classified signals of the vessel named ``vessel``."""
        return dict(self.vessel_signals).get(vessel, self.signals)

    def classifier_for(self, vessel: str) -> ClassifierSettings:
        """The classifier settings for the vessel named ``vessel``."""
        return ClassifierSettings(threshold=self.threshold, signals=self.signals_for(vessel),
                                  min_peak_distance=self.min_peak_distance, remove_mean=self.remove_mean,
                                  peak_rule=self.peak_rule, leg_split=self.leg_split)

    def vessel_for(self, vessel: Any) -> Any:
        """``vessel`` as this profile simulates it: without its depth rating unless ``depth_rating``.

        Only a vessel's declared *rating* is lifted: a ``max_depth`` dataclass field
        equal to the class's ``depth_rating`` (the Remus 100's 100 m).  Other limits
        stay (the NPS AUV's 1000 m, MSS's own range check; a user vessel's ``max_depth``).
        """
        rating = getattr(type(vessel), "depth_rating", None)
        if self.depth_rating or rating is None or getattr(vessel, "max_depth", None) != rating:
            return vessel
        if dataclasses.is_dataclass(vessel) and "max_depth" in {f.name for f in dataclasses.fields(vessel)}:
            return dataclasses.replace(vessel, max_depth=None)
        return vessel

    def replace(self, **changes: Any) -> "Profile":
        """A copy with some fields changed (validated); give it a new ``name``."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        d = dataclasses.asdict(self)
        d["signals"] = list(self.signals)
        d["vessel_signals"] = {v: list(s) for v, s in self.vessel_signals}
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Profile":
        """Inverse of :meth:`to_dict`."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown profile field(s) {unknown}; known: {', '.join(sorted(known))}")
        return cls(**{**data, "signals": tuple(data.get("signals", cls.signals)),
                      "vessel_signals": dict(data.get("vessel_signals", {}))})


PAPER = Profile(
    name="paper",
    description="the paper's text: roll/pitch/yaw, threshold 0.1, autocovariance, guidance legs, "
                "plan-leg denominator, the ±Δ box without depth rating, PlatEMO's final-population front",
)

AUTHORS_OBJECTIVES = Profile(
    name="authors-objectives",
    description="the authors' classification and fit_unstable under the paper's search: Mariner surge/sway, "
                "threshold 0.01, raw xcorr, peaks minus lag 0, legs ended by the first sample within R_switch, "
                "switch-position denominator (spans floored at 1 m), depth in [0, z+Δ]; Algorithm 1 seeding, "
                "eq. 1 distance, PlatEMO's final-population front",
    vessel_signals=(("mariner", ("surge", "sway")),),
    threshold=0.01,
    remove_mean=False,
    peak_rule="authors-code",
    leg_split="r-switch",
    unstable_denominator="switch",
    depth_bounds="surface",
)

AUTHORS_CODE = AUTHORS_OBJECTIVES.replace(
    name="authors-code",
    description="the authors' MATLAB code: Mariner surge/sway, threshold 0.01, raw xcorr, peaks minus lag 0, "
                "legs ended by the first sample within R_switch, switch-position denominator (spans floored at "
                "1 m), fit_distWPs summed over waypoints, depth in [0, z+Δ]; seeds are the plan with 1-4 "
                "U(-5, 5) m changes, duplicates kept, the front of the saved parent populations, hypervolumes "
                "divided by the largest saved values",
    distance="sum",
    seeding="plan-mutants",
    eliminate_duplicates=False,
    front="saved-parents",
    hypervolume="ratio-to-max",
)

_REGISTRY: Mapping[str, Profile] = MappingProxyType({p.name: p for p in (PAPER, AUTHORS_CODE, AUTHORS_OBJECTIVES)})


def names() -> tuple[str, ...]:
    """The registered profile names, the default first."""
    return tuple(_REGISTRY)


def get(profile: "str | Profile | None" = None) -> Profile:
    """The :class:`Profile` named ``profile`` (None: the default; a Profile is returned as given).

    Raises ``ValueError`` naming the known profiles for an unknown name.
    """
    if profile is None:
        return _REGISTRY[DEFAULT]
    if isinstance(profile, Profile):
        return profile
    if isinstance(profile, str) and profile in _REGISTRY:
        return _REGISTRY[profile]
    raise ValueError(f"unknown profile {profile!r}; known: {', '.join(_REGISTRY)}")
