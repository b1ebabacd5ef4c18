"""The tolerance policy of the whole package, in one place.

Every tolerance that more than one module uses is named here, once, by what it bounds; a
tolerance that one module alone uses is a named constant of that module. This module
imports nothing from loopmodes, so every layer may use it. The groups:

- Closing the loop (lengths relative to the mechanism's length scale,
  `loopmodes.model.mechanism.Mechanism.length_scale`). Every configuration loopmodes
  reports closes the loop: its residual (the norm of the closure residual,
  `loopmodes.kinematics.forward.loop_residual`: |O_n - S| for a spherical closure) is at
  most ``CLOSURE_TOLERANCE * length_scale``; both numbers are part of every output that
  lists configurations. Newton polishing aims at ``POLISH_GOAL`` of that. A configuration
  given by a user (``--theta``) is first projected onto the loop
  (`loopmodes.kinematics.projection`); it is accepted when the projection moves it by at
  most ``PROJECTION_LIMIT`` (joint units: radians, or length units at prismatic joints,
  relative to the length scale) and refused beyond that; a sampled point counts as a real
  point of the loop when projection moves it by at most ``ON_LOOP_MOVE``; one that another
  tool gives is accepted as nearly closing up to ``NEAR_CLOSURE``.
- Algebra (dimensionless, relative): membership of a configuration on a component
  (``MEMBERSHIP``), realness of a computed root (``REAL_ROOT``, ``EXACTLY_REAL``),
  negligible polynomial coefficients (``NEGLIGIBLE_COEFFICIENT``), a coordinate at a
  slice's parameter value (``AT_PARAMETER``), rational multiples of pi (``RATIONAL_PI``).
- Rank of the loop Jacobian (``RANK_TOLERANCE``, singular values relative to the length
  scale).
- Angles and configurations (radians; joint units): one angle (``SAME_ANGLE``), a whole
  circle (``WHOLE_CIRCLE_ARCS``, ``WHOLE_CIRCLE_SWEEP``), one configuration
  (``SAME_CONFIGURATION``, ``DUPLICATE_SOLUTION``).
- Geometry and drawing: a vanishing length (``ZERO_LENGTH``, relative to the length
  scale), a facet facing the camera (``FACING``), the smallest extent a drawing is scaled
  by (``EXTENT_FLOOR``) or an axis is padded from (``AXIS_SPAN_FLOOR``).
- ``DIVISOR_FLOOR``: the floor of a norm or scale that divides (against division by 0).

Times are not tolerances: the shortest wait is `loopmodes.limits.SHORTEST_WAIT`.
"""

CLOSURE_TOLERANCE = 1e-9
"""Largest loop residual of a reported configuration, relative to the length scale."""

NEAR_CLOSURE = 1e-6
"""Largest loop residual (relative to the length scale) of a configuration that another
tool or a rounded printout gives, accepted as nearly closing and polished onto the loop
(MJCF keyframes)."""

PROJECTION_LIMIT = 1e-2
"""Largest move (radians; relative to the length scale for prismatic joints) by which a
given configuration is projected onto the loop before it is refused as far off."""

POLISH_GOAL = 1e-3
"""Loop residual at which Newton polishing of a configuration stops, as a fraction of the
closure tolerance (so of ``CLOSURE_TOLERANCE`` x length scale by default)."""

ON_LOOP_MOVE = 1e-6
"""Largest move (joint units) by which projection onto the loop may shift a computed real
point for it to count as a point of the real configuration set."""

MEMBERSHIP = 1e-7
"""Largest relative residual of a component's generators (or a piece's equations) at a
configuration that lies on the component."""

REAL_ROOT = 1e-9
"""Largest imaginary part of a double-precision root (or coordinate) counted as real."""

EXACTLY_REAL = 1e-12
"""Largest imaginary part of a value computed in extended precision (mpmath, SymPy N)
counted as real."""

NEGLIGIBLE_COEFFICIENT = 1e-12
"""Polynomial coefficients at most this times the largest one vanish (relative)."""

AT_PARAMETER = 1e-6
"""A coordinate this close (relative to max(1, |value|)) to the parameter value of a
slice (a ring's parameter) lies at that value."""

RATIONAL_PI = 1e-12
"""Radians: an angle this close to a rational multiple of pi is that multiple, exactly."""

RANK_TOLERANCE = 1e-7
"""Singular values of the loop Jacobian below this (relative to the length scale) are 0."""

SAME_ANGLE = 1e-9
"""Radians: two angles closer than this (modulo 2 pi, or by the chord |e^(ia) - e^(ib)|,
the same to first order) are one angle; also the slack at the ends of angle intervals."""

WHOLE_CIRCLE_ARCS = 1e-6
"""Radians: arcs of a joint's range (or their union) shorter than 2 pi by at most this
cover the whole circle."""

WHOLE_CIRCLE_SWEEP = 1e-9
"""Radians: a revolute joint's sweep span within a mode shorter than 2 pi by at most this
is the whole circle."""

SAME_CONFIGURATION = 1e-6
"""Joint units: configurations from different computations closer than this (by
`loopmodes.kinematics.joint_space.configuration_distance` or the chordal distance) are
one configuration."""

DUPLICATE_SOLUTION = 1e-7
"""Joint units: solutions of one solve closer than this in every joint are one."""

ZERO_LENGTH = 1e-9
"""A length (a distance between points, a link parameter) at most this times the length
scale is zero."""

FACING = 1e-9
"""Cosine between a facet's unit normal and the direction towards the eye above which the
facet faces the camera (is drawn)."""

EXTENT_FLOOR = 1e-12
"""Smallest extent (figure or pixel units) a drawing is scaled by."""

AXIS_SPAN_FLOOR = 1e-9
"""Smallest span of the plotted values (their units) from which an axis's padding is taken."""

DIVISOR_FLOOR = 1e-300
"""Smallest value a norm or scale is raised to before it divides (against division by 0;
far below any magnitude that matters)."""


def closure_limit(length_scale: float) -> float:
    """The largest residual of a reported configuration, length units."""
    return CLOSURE_TOLERANCE * length_scale
