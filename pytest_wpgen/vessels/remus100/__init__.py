"""The Remus 100 AUV (L = 1.6 m, D = 19 cm, m = 31.9 kg) with MSS's 3-D ALOS navigation.

* :mod:`.parameters` — the vehicle (with :mod:`.hull`, MSS's hull hydrodynamics); :mod:`.model` —
  the equations of motion; :mod:`.current` — the ocean current of SIMremus100;
* :mod:`.navigation` — the navigation under test: gains, heading and pitch (depth) autopilots;
* :mod:`.layout` — what a step carries and logs; :mod:`.step` — one step of the closed loop;
* :mod:`.vessel` — :class:`Remus100`.
"""

from __future__ import annotations

from .current import Remus100Current
from .navigation import Remus100Navigation, Remus100PitchGains
from .parameters import Remus100Parameters
from .vessel import Remus100

__all__ = ["Remus100", "Remus100Navigation", "Remus100PitchGains", "Remus100Parameters", "Remus100Current"]



