"""The controller's two modes, and how a scenario's controller block becomes gains and switches.

`paper`: the law as printed, with the paper's Sec. IV gains (and the choices docs/paper-choices.md lists
where the paper is silent). `practical`: the named changes of docs/practical-changes.md, each a switch
a scenario can turn off again (`controller.changes.<name>: ...`) to measure what it does.
"""

from __future__ import annotations

import math
from dataclasses import replace

from fwjsb.control.flores import FloresGains, PracticalChanges

PAPER_GAINS = FloresGains()
PAPER_CHANGES = PracticalChanges()

# k_v 50 (a 20 ms speed time constant) needs a lag-free thrust; the propeller's ~0.3 s lag wants ~2.
# k_delta sets the outer path bandwidth (~ v psi_a k_delta); a bank-limited airframe wants ~0.3 rad/s.
# alpha_d stays 3 deg below the stall of uav3kg (15 deg).
PRACTICAL_GAINS = replace(FloresGains(), k_v=2.0, k_gamma=1.0, k_delta=0.025, sign="tanh",
                          alpha_min_rad=math.radians(-5.0), alpha_max_rad=math.radians(12.0))
PRACTICAL_CHANGES = PracticalChanges(
    signed_thrust=True,
    alpha_from_lift_slope=True,
    turn_compensation=True,
    cross_term_weight=0.0,
    heading_gain=1.0,
    course_and_ground_speed=True,
    cross_track_integral=0.05,
)


def controller_settings(controller, limits) -> tuple[FloresGains, PracticalChanges]:
    """Gains and switches for a scenario's `controller:` and `limits:` blocks."""
    practical = controller.mode == "practical"
    gains = PRACTICAL_GAINS if practical else PAPER_GAINS
    changes = PRACTICAL_CHANGES if practical else PAPER_CHANGES
    g = controller.gains
    updates = {k: getattr(g, k) for k in ("k_v", "k_gamma", "k_theta1", "k_theta2", "k_s", "k_omega")
               if getattr(g, k) is not None}
    if g.psi_a_deg is not None:
        updates["psi_a"] = math.radians(g.psi_a_deg)
    if g.k_delta_per_m is not None:
        updates["k_delta"] = g.k_delta_per_m
    if controller.sign is not None:
        updates["sign"] = controller.sign
    updates["sign_epsilon"] = controller.sign_epsilon
    if limits.thrust_max_n is not None:
        updates["thrust_max_n"] = limits.thrust_max_n
    if limits.alpha_min_deg is not None:
        updates["alpha_min_rad"] = math.radians(limits.alpha_min_deg)
    if limits.alpha_max_deg is not None:
        updates["alpha_max_rad"] = math.radians(limits.alpha_max_deg)
    gains = replace(gains, **updates)
    ch = controller.changes
    changes = replace(changes, **{k: getattr(ch, k) for k in PracticalChanges.__dataclass_fields__
                                  if getattr(ch, k) is not None})
    return gains, changes
