"""How the robots play: the strategy's settings."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class StrategyConfig:
    """How the robots play."""

    toss_reach: float = 0.55
    """Toss point: distance from the server's base axis toward the net [m]."""
    toss_height: float = 0.75
    """Toss point height [m]."""
    toss_speed: float = 2.0
    """Upward speed of the tossed ball [m/s]."""
    float_gap: float = 0.2
    """Without gravity, the toss rests this far in front of the ready paddle face [m]."""
    serve_time: float = 0.45
    """Flight time of a serve to the net at ball speed 1 [s]."""
    spike_time: float = 0.4
    """Flight time of a spike to the net at ball speed 1 [s]."""
    pass_time: float = 0.6
    """Preferred flight time of a pass [s]."""
    float_pass_time: float = 0.45
    """The same without gravity, where a pass flies straight at constant speed [s]."""
    kill_probability: float = 0.3
    """Share of spikes aimed away from both opponents; the others feed an opponent's zone."""
    flight_time_factors: tuple[float, ...] = (1.0, 1.3, 1.6)
    """Flight times tried (factors of the wanted one) until the arm accepts a strike."""
    strike_delays: tuple[float, ...] = (0.0, 0.08, 0.16, 0.24)
    """Delays of the earliest strike time tried until the arm accepts a strike [s]."""
    paddle_give: float = 0.0068
    """How much a paddle on its arm gives way while the ball is on it, as a fraction of the ball's
    normal velocity change (`control.ball.ImpactModel.give`): fitted to the touches of a seeded
    game, where balls left the paddle ~0.06 m/s slower than planned along the normal."""
    arm_latency: float = 0.12
    """Arm reaction time assumed by the intercept [s]."""
    arm_speed: float = 1.2
    """Average paddle speed assumed by the intercept [m/s]."""
    max_passes: int = 1
    """Most passes in a possession's plan (drawn from 1 to this): 1 is a pass, then the
    partner's spike; a second pass (2) is one the arm makes far less often."""
    pass_window_points: tuple[float, ...] = (0.3, 0.5, 0.7, 0.15, 0.85, 0.0)
    """Strike times tried for a pass, in order: fractions of the in-zone window from the
    earliest intercept to the window's end (the contact is easier inside it)."""
    float_pass_window_points: tuple[float, ...] = (0.0, 0.15, 0.3, 0.5, 0.7, 0.85)
    """The same without gravity: the ball crosses the zone in a straight line at constant
    speed, so the earliest strike comes first (a later one only makes the point longer)."""
    float_serve_delay: float = 0.2
    """Without gravity the tossed ball waits in the air: the serve's strike delays are this much
    later [s]."""
    pass_time_factors: tuple[float, ...] = (1.0, 1.3, 0.8)
    """Flight times tried for a pass (factors of the wanted one)."""
    pass_tries: int = 12
    """Most (strike time, flight time) pairs tried for a pass before falling back to a spike."""
    partner_checks: int = 3
    """A pass is made only if the partner can spike it: flight times of that spike tried (the
    first of `flight_time_factors`), each one arm plan."""
    replan_error: float = 0.02
    """Re-plan when the ball strays this far from where the strike expects it [m]."""
    pass_replan_error: float = 0.05
    """The same for a pass, which the partner takes wherever it goes (a re-planned pass often
    becomes a spike: the arm is already on its way) [m]."""
    settle_time: float = 0.6
    """Duration of a move back to the ready pose [s]."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.kill_probability <= 1.0:
            raise ValueError(f"`kill_probability` must be in [0, 1], got {self.kill_probability}")
        if self.max_passes not in (1, 2):
            raise ValueError(f"`max_passes` must be 1 or 2, got {self.max_passes!r}")
