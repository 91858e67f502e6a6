"""The autopilots' laws fly the 6-DOF airplane: the bounds of the issue with the retuned gains, the retune is
what its search picks, and `fwjsb compare` flies every law on the same scenarios."""

import math
import subprocess
import sys

import pandas as pd
import pytest

from fwjsb.control import baselines
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

LAWS = ("l1_tecs", "npfg_tecs")
ONE_ORBIT_S = 2 * math.pi * 40.0 / 12.9  # the R = 40 m circle at the cruise airspeed: 19.5 s


def fly(name, law, *sets):
    return run(load_scenario(SCENARIO_DIR / f"{name}.yaml", [f"controller={{law: {law}}}", *sets]))


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_holds_the_calm_circle_within_2_m_rms_after_one_orbit(law):
    m = fly("circle-r40-calm", law, f"expect.after_s={ONE_ORBIT_S}").metrics
    assert m["fault"] is None and m["cross_track_rms_m"] <= 2.0, m["cross_track_rms_m"]
    assert m["altitude_rms_m"] < 0.5 and m["airspeed_rms_mps"] < 0.5  # TECS holds height and speed together


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_settles_on_the_line_from_30_m_within_2_m(law):
    flight = fly("line-offset-30m", law)
    m = flight.metrics
    assert m["fault"] is None and m["settling_time_s"] < 20.0, m["settling_time_s"]  # and stays in the band
    assert abs(flight.frame.cross_track_m.iloc[0]) == pytest.approx(30.0)


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_flies_the_3_mps_wind_circle_without_a_fault(law):
    m = fly("circle-r40-wind-3mps", law).metrics
    assert m["fault"] is None and m["status"] == "completed"
    assert m["cross_track_rms_m"] < 2.0


def test_the_bank_command_turns_towards_the_path_on_both_sides():
    """Left of a northbound line the lateral acceleration and the bank are to the right (> 0), and the reverse."""
    for y0, sign in ((-30.0, 1.0), (30.0, -1.0)):
        for law in LAWS:
            sets = [f"initial.y_m={y0}", "initial.heading_deg=0", "duration_s=1"]
            df = fly("line-offset-30m", law, *sets).frame
            assert sign * df.lateral_accel_cmd_mps2.iloc[0] > 0 and sign * df.phi_cmd_rad.iloc[1] > 0, (law, y0)


def test_the_retuned_periods_are_what_the_search_on_the_calm_circle_picks():
    from tools.retune_baselines import search

    assert search("l1_tecs")[1] == baselines.RETUNED_L1_PERIOD_S
    assert search("npfg_tecs")[1] == baselines.RETUNED_NPFG_PERIOD_S


def test_published_tuning_is_the_autopilots_defaults():
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: l1_tecs, tuning: published}"])
    assert baselines.l1_params(sc).period_s == 17.0 and baselines.l1_params(sc).damping == 0.75
    tecs = baselines.tecs_params(sc, None, 12.9)
    assert (tecs.time_const_s, tecs.throttle_cruise, tecs.climb_max_mps, tecs.sink_min_mps) == (5.0, 0.45, 5.0, 2.0)
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs, tuning: published}"])
    npfg = baselines.npfg_params(sc, None, 12.9)
    assert (npfg.period_s, npfg.damping, npfg.roll_time_constant_s) == (10.0, 0.7, 0.5)


def test_the_airframe_figures_are_this_airplanes(airframe, design_airspeed):
    """TRIM_THROTTLE, TECS_CLMB_MAX and TECS_SINK_MIN from the energy balance at cruise; NPFG_ROLL_TC the bank loop's
    2 zeta / w = 0.316 s."""
    fig = baselines.airframe_figures(airframe, design_airspeed)
    assert 0.4 < fig["throttle_cruise"] < 0.6 and 0.3 < fig["sink_min_mps"] < 2.0 and 4.0 < fig["climb_max_mps"] < 8.0
    assert baselines.roll_time_constant_s() == pytest.approx(2 * 1.26 / 7.98)


def test_the_wind_the_autopilots_estimate_is_the_true_wind_in_a_banked_turn():
    """Ground velocity minus the air velocity rotated by the attitude: no false wind from alpha sin(phi) in a bank."""
    flight = fly("circle-r40-wind-6mps", "npfg_tecs", "duration_s=40")
    df = flight.frame.iloc[400:]  # after 10 s, in the turn
    from fwjsb.core.states import ReducedState
    from fwjsb.flight.recorder import STATE_COLUMNS

    wind = flight.scenario.environment.wind_vector_ned_mps
    for row in df.iloc[::80].itertuples(index=False):
        st = ReducedState(*(getattr(row, c) for c in STATE_COLUMNS))
        va = baselines.air_velocity_ne(st)
        vg = (st.ground_speed_mps * math.cos(st.course_rad), st.ground_speed_mps * math.sin(st.course_rad))
        assert abs(st.phi_rad) > math.radians(5)
        assert vg[0] - va[0] == pytest.approx(wind[0], abs=0.05) and vg[1] - va[1] == pytest.approx(wind[1], abs=0.05)


def test_fwjsb_compare_flies_three_laws_on_three_scenarios(tmp_path):
    out = tmp_path / "cmp"
    files = [str(SCENARIO_DIR / f"{n}.yaml") for n in ("circle-r40-calm", "line-offset-30m", "circle-r40-wind-3mps")]
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "compare", *files, "--laws", "flores,l1_tecs,npfg_tecs",
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    df = pd.read_parquet(out / "comparison.parquet")
    assert len(df) == 9 and set(df.law) == {"flores", "l1_tecs", "npfg_tecs"}
    assert df.fault.isna().all()  # null, as in metrics.json
    assert (out / "comparison.rrd").stat().st_size > 0 and (out / "circle-r40-calm.png").is_file()
    from rerun.chunk import RrdReader

    entities = {c.entity_path for c in RrdReader(str(out / "comparison.rrd")).stream().collect().stream()}
    for law in ("flores", "l1_tecs", "npfg_tecs"):  # one entity tree per law, on one recording
        assert f"/circle-r40-calm/{law}/world/airplane" in entities
        assert f"/circle-r40-calm/{law}/telemetry/cross_track" in entities
    assert "| circle-r40-calm | l1_tecs, retuned |" in (out / "comparison.md").read_text()


def test_compare_refuses_an_unknown_law_before_flying(tmp_path):
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "compare", str(SCENARIO_DIR / "circle-r40-calm.yaml"),
                        "--laws", "flores,px4", "--out", str(tmp_path / "c")], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--laws: unknown law 'px4'" in r.stderr
    assert not (tmp_path / "c").exists()


def test_compare_sends_a_controller_key_to_the_laws_that_have_it_and_refuses_to_change_the_law(tmp_path):
    from fwjsb.core.errors import InputError
    from fwjsb.studies import compare

    f = SCENARIO_DIR / "circle-r40-calm.yaml"
    plan = compare.plan_flights([f], ["flores", "l1_tecs"], ["controller.gains.l1_period_s=5"])
    assert [sc.controller.law for _, _, sc in plan] == ["flores", "l1_tecs"]
    assert plan[1][2].controller.gains.l1_period_s == 5.0
    with pytest.raises(InputError, match="compare chooses each flight's law"):
        compare.plan_flights([f], ["flores"], ["controller={law: npfg_tecs}"])
    with pytest.raises(InputError, match="no law of flores has this key"):
        compare.plan_flights([f], ["flores"], ["controller.gains.l1_period_s=5"])
    with pytest.raises(InputError, match="--laws l1_tecs: .*flies on plant: jsbsim only"):
        compare.plan_flights([SCENARIO_DIR / "paper-sec4-reduced.yaml"], ["l1_tecs"], [])
