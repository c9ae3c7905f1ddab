"""The NPS AUV (L = 5.3 m, 5443 kg) with MSS's 3-D ALOS path-following navigation.

* :mod:`.parameters` — the vehicle; :mod:`.model` — the 17-state equations of motion with
  actuator dynamics; :mod:`.current` — the ocean current of SIMnpsauv;
* :mod:`.navigation` — the navigation under test: PID gains, allocation, propeller command;
* :mod:`.layout` — what a step carries and logs; :mod:`.step` — one step of the closed loop;
* :mod:`.vessel` — :class:`NPSAUV`.
"""

from __future__ import annotations

from .current import NPSAUVCurrent
from .navigation import NPSAUVNavigation, PIDGains, allocation_matrix
from .parameters import NPSAUVParameters
from .vessel import NPSAUV

__all__ = ["NPSAUV", "NPSAUVNavigation", "NPSAUVCurrent", "NPSAUVParameters", "PIDGains", "allocation_matrix"]



