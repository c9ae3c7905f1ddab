"""The Mariner-class cargo ship (L = 160.93 m) with MSS's LOS path-following navigation.

* :mod:`.parameters` — the hydrodynamic derivatives; :mod:`.model` — the equations of motion;
* :mod:`.navigation` — the navigation under test and its gains; :mod:`.ekf` — the SOG/COG EKF;
* :mod:`.layout` — what a step carries and logs; :mod:`.step` — one step of the closed loop;
* :mod:`.vessel` — :class:`Mariner`.
"""

from __future__ import annotations

from .navigation import MarinerNavigation
from .parameters import MarinerParameters
from .vessel import Mariner

__all__ = ["Mariner", "MarinerNavigation", "MarinerParameters"]



