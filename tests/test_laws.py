"""Laws are pluggable: a law defined here (a pure-pursuit follower) is registered and flown through `fwjsb run`
without touching sim.py; a law's keys are validated as its own; the refactor changed no recorded Flores value."""

import math
from typing import Literal, NamedTuple

import pandas as pd
import pytest
from pydantic import Field

from fwjsb.cli import main as cli
from fwjsb.control import registry
from fwjsb.control.law import LawOutput, LawSpec
from fwjsb.core.spec import Number, Section, num
from fwjsb.core.states import NAN, Command

CIRCLE = """
name: pursuit-circle
duration_s: 60
initial: {x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 40}
"""


class PursuitGains(Section):
    lookahead_m: Number = num(25.0, gt=1.0, le=500.0)


class PursuitSpec(LawSpec):
    law: Literal["pure_pursuit"] = "pure_pursuit"
    gains: PursuitGains = Field(default_factory=PursuitGains)


class PursuitDiagnostics(NamedTuple):
    target_x_m: float
    target_y_m: float
    bearing_error_rad: float


class PurePursuit:
    """Aim at the path point `lookahead_m` ahead of the closest one; bank = atan(2 V^2 sin(eta) / (L g))."""

    diagnostics = PursuitDiagnostics

    def __init__(self, setup):
        self.path, self.v_ref = setup.path, setup.airspeed_ref_mps
        self.lookahead = setup.scenario.controller.gains.lookahead_m
        self.h_ref = setup.scenario.references.altitude_hold_m
        self.s = 0.0

    def reset(self, st):
        self.s = self.path.closest_s(st.x_m, st.y_m)

    def step(self, st):
        self.s = self.path.follow_s(st.x_m, st.y_m, self.s)
        tx, ty = self.path.point(self.s + self.lookahead)
        eta = math.atan2(ty - st.y_m, tx - st.x_m) - st.course_rad
        eta = math.atan2(math.sin(eta), math.cos(eta))
        bank = math.atan(2.0 * st.ground_speed_mps**2 * math.sin(eta) / (self.lookahead * 9.80665))
        pitch = 0.05 + 0.02 * (self.h_ref - st.h_m)  # a crude altitude hold: it is a toy
        throttle = min(1.0, max(0.0, 0.45 + 0.2 * (self.v_ref - st.v_mps)))
        command = Command(NAN, pitch, NAN, NAN, throttle=throttle, bank_rad=bank)
        e_d = self.path.frenet(self.s, st.x_m, st.y_m)[1]
        return LawOutput(command, 0.0, e_d, self.s, PursuitDiagnostics(tx, ty, eta))

    def flight_columns(self, frame):
        return {}

    def flight_metrics(self, frame, common):
        return {}


@pytest.fixture()
def pure_pursuit():
    registry.register(registry.Law("pure_pursuit", PursuitSpec, PurePursuit, "attitude", plants=("jsbsim",)))
    yield
    registry.unregister("pure_pursuit")


def test_a_law_defined_in_a_test_flies_through_fwjsb_run(pure_pursuit, tmp_path, capsys):
    f = tmp_path / "pursuit.yaml"
    f.write_text(CIRCLE + "controller: {law: pure_pursuit, gains: {lookahead_m: 30}}\n")
    assert cli.main(["run", str(f), "--out", str(tmp_path / "run"), "--no-rrd"]) == 0, capsys.readouterr().err
    df = pd.read_parquet(tmp_path / "run" / "timeseries.parquet")
    assert {"target_x_m", "target_y_m", "bearing_error_rad", "cross_track_m"} <= set(df.columns)
    assert "e_d_m" not in df.columns and "lyapunov_v" not in df.columns  # the paper's columns are its own
    late = df[df.t_s >= 30.0]
    # it tracks, with the steady offset a pursuit of a point on the circle keeps (0.73 m outside, as flown)
    assert 0.1 < late.cross_track_m.abs().mean() < 3.0
    assert late.throttle.between(0.0, 1.0).all() and late.phi_cmd_rad.abs().max() <= math.radians(45.0) + 1e-9


def test_a_wrong_gain_for_the_chosen_law_is_one_located_line(pure_pursuit, tmp_path, capsys):
    f = tmp_path / "bad.yaml"
    f.write_text(CIRCLE + "controller:\n  law: pure_pursuit\n  gains: {lookahed_m: 30}\n")
    assert cli.main(["validate", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "line 9: controller.gains.lookahed_m: unknown key (did you mean lookahead_m?)" in err


@pytest.mark.parametrize(("law", "gain", "hint"), [("l1_tecs", "k_v", "l1_period_s"), ("npfg_tecs", "l1_period_s", ""),
                                                   ("flores", "l1_period_s", "")])
def test_a_gain_of_another_law_is_refused_at_its_line(tmp_path, capsys, law, gain, hint):
    f = tmp_path / "bad.yaml"
    f.write_text(CIRCLE + f"controller:\n  law: {law}\n  gains:\n    {gain}: 3\n")
    assert cli.main(["validate", str(f)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"line 10: controller.gains.{gain}: unknown key" in err


def test_an_unknown_law_names_the_registered_ones(tmp_path, capsys):
    f = tmp_path / "bad.yaml"
    f.write_text(CIRCLE + "controller: {law: l1_tesc}\n")
    assert cli.main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert "controller.law: must be one of flores, l1_tecs, npfg_tecs, got 'l1_tesc' (did you mean l1_tecs?)" in err


def test_an_autopilot_law_is_refused_on_the_point_mass_plant_and_a_flores_metric_under_another_law(tmp_path, capsys):
    f = tmp_path / "bad.yaml"
    f.write_text(CIRCLE + "plant: reduced\ncontroller: {law: l1_tecs}\n")
    assert cli.main(["validate", str(f)]) == 2
    assert "controller.law: l1_tecs flies on plant: jsbsim only" in capsys.readouterr().err
    f.write_text(CIRCLE + "controller: {law: npfg_tecs}\nexpect: {max: {along_track_rms_m: 3}}\n")
    assert cli.main(["validate", str(f)]) == 2
    assert "expect.max.along_track_rms_m: a metric of flores only" in capsys.readouterr().err


def test_the_shipped_laws_cannot_be_unregistered():
    with pytest.raises(ValueError, match="shipped"):
        registry.unregister("flores")


def test_the_tracking_metrics_are_the_geometric_distance_not_the_paper_laws_particle_error():
    """The paper's literal circle: its particle rides along with the airplane (e_d ~ 22 m RMS) while the airplane
    flies an orbit far outside the circle: the common metric, the distance to the path, says so."""
    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.flight.loop import run
    from fwjsb.scenario.loader import load_scenario

    m = run(load_scenario(SCENARIO_DIR / "paper-circle-literal.yaml")).metrics
    assert m["cross_track_rms_m"] > 3 * m["particle_cross_track_rms_m"] > 30.0
