"""Replayed laps through the nonlinear steady state (issue 22's model): the shares of a
lap beyond the kart's grip limit and with its inner rear wheel lifted."""

from __future__ import annotations

import math

import numpy as np

from kartcli.analysis import replay as replaying
from kartcli.dynamics import nonlinear
from kartcli.inputs import logs
from kartcli.inputs.karts import load_kart
from tests.synthetic_logs import aim_text, drive
from tests.test_nonlinear import LIFTER


def test_the_shares_beyond_the_limit_and_lifting_agree_with_the_limit() -> None:
    # a synthetic drive at 15 m/s, a_y swinging ±1.6 g over 20 s: above the kart's limit
    # (about 1.4 g) near each peak; LIFTER lifts its inner rear wheel before its limit
    u = 15.0
    channels = drive(
        load_kart("reference").kart, speeds=(u,), seconds=20, rate=20, lateral=1.6 * 9.80665
    )
    log = logs.parse_log(aim_text(channels).encode(), "synthetic.csv")
    samples = replaying.path(log, log.laps, 0.0)
    shares = replaying.nonlinear_figures(LIFTER, samples)[1]
    limit = nonlinear.limit(LIFTER, u)
    peak = float(limit.max_lateral_acceleration)
    lift = float(limit.rear_lift_lateral_acceleration)
    assert 0 < lift < peak < 1.6 * 9.80665
    # another route: the samples' curvature against the curvatures of the fold (the
    # limit's equilibrium) and of the lift (the turn placed by its a_y): the model's
    # radius is G's path's, V / r, so its a_y = u r is not quite u² κ
    fold = 1 / float(limit.at_limit.radius)
    lifting = 1 / float(nonlinear.steady_turn(LIFTER, speed=u, lateral_acceleration=lift).radius)
    kappa = np.abs(samples.curvature)
    assert shares["grip_limit_share"] == np.mean(kappa > fold)
    assert shares["inner_rear_lift_share"] == np.mean((kappa > lifting) & (kappa <= fold))
    # and a third: the time a sine spends above a level, 1 − (2/π) asin(level / amplitude)
    amplitude = 1.6 * 9.80665

    def above(level: float) -> float:
        return 1 - 2 / math.pi * math.asin(level / amplitude)

    assert abs(shares["grip_limit_share"] - above(peak)) < 0.02
    assert abs(shares["inner_rear_lift_share"] - (above(lift) - above(peak))) < 0.02
