"""Guidance, navigation and control pieces shared by the vessels, in the lane form of the kernels.

* :mod:`.guidance` — LOS (2-D, along-track switching) and adaptive LOS (3-D, sphere of
  acceptance) on a leg cached once per switch;
* :mod:`.track` — the ALOS-3D track state (waypoint, crab-angle estimates, LOS observers, the
  cached leg) as one block of a kernel's carried state, and its lane-form loads and stores;
* :mod:`.observers` — the LOS observer and its filter pole;
* :mod:`.autopilots` — integral sliding-mode heading control, the PID moment law;
* :mod:`.kinematics` — Euler angles and unit quaternions;
* :mod:`.angles` — the smallest signed angle; :mod:`.saturation` — ``sat``, ``clamp``, ``sign``.

Conventions (Fossen 2021): NED frame, metres, radians, seconds; MSS's ``persistent`` state
(the active waypoint, the crab-angle estimates) is passed in and returned.
"""



