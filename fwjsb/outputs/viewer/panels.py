"""What the viewer shows: the instrument panels (each a quantity with its unit), their tabs, the colours, and the
blueprints that lay them out for one flight, a comparison of laws and a sweep.

A panel is one time-series entity with several series (`Series`): what was measured (the truth), what was
demanded (the setpoint: a lighter shade), and on a sensed flight what the law read (the estimate: a darker one). A
series whose column a flight does not record is left out; a panel whose `needs` a flight does not record is left
out of that flight (the paper's panels only on the paper's law, the navigation filter's only on sensed flights).
Angles are shown in degrees and angular rates in deg/s (the recorded columns stay SI).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import rerun.blueprint as rrb

DEG = 180.0 / math.pi
TIMELINE = "sim_time"  # seconds of flight


@dataclass(frozen=True)
class Series:
    label: str
    column: str  # a recorded column, or a derived one (flight_log.DERIVED)
    role: str = "measured"  # "measured", "setpoint" or "estimate"


@dataclass(frozen=True)
class Panel:
    entity: str  # <prefix>/telemetry/<entity>
    title: str  # the quantity and its unit
    series: tuple[Series, ...]
    tab: str
    scale: float = 1.0
    needs: tuple[str, ...] = ()  # recorded columns without which the panel is not this flight's

    def series_of(self, columns) -> tuple[Series, ...]:
        """The series this flight has (all of them, or none when it lacks the panel's needs)."""
        if not all(c in columns for c in self.needs):
            return ()
        return tuple(s for s in self.series if s.column in columns)


S = Series
PAPER, L1, NPFG, NAV = ("e_s_m",), ("l1_nu_rad",), ("feasibility",), ("nav_sd_pos_n_m",)
PANELS = (
    # flight: where the airplane is against where it should be
    Panel("airspeed", "airspeed (m/s)", (S("v", "airspeed_mps"), S("v demand", "airspeed_ref_mps", "setpoint"),
                                         S("v estimate", "airspeed_mps_meas", "estimate")), "flight"),
    Panel("altitude", "altitude (m)", (S("h", "h_m"), S("h demand", "altitude_demand_m", "setpoint"),
                                       S("h estimate", "h_m_meas", "estimate")), "flight"),
    Panel("cross_track", "cross-track error (m, > 0 right of the path)", (S("cross-track", "cross_track_m"),),
          "flight"),
    Panel("bank", "bank angle (deg)", (S("phi", "phi_rad"), S("phi command", "phi_cmd_rad", "setpoint"),
                                       S("phi estimate", "phi_rad_meas", "estimate")), "flight", DEG),
    Panel("pitch", "pitch, flight path and attack angles (deg)",
          (S("theta", "theta_rad"), S("theta command", "theta_cmd_rad", "setpoint"), S("gamma", "gamma_rad"),
           S("gamma demand", "gamma_ref_rad", "setpoint"), S("alpha", "alpha_rad"),
           S("theta estimate", "theta_rad_meas", "estimate")), "flight", DEG),
    Panel("sideslip", "sideslip angle (deg)", (S("beta", "beta_rad"), S("beta estimate", "beta_rad_meas", "estimate")),
          "flight", DEG),
    Panel("speeds", "ground speed and airspeed (m/s)",
          (S("ground speed", "ground_speed_mps"), S("airspeed", "airspeed_mps"),
           S("ground speed estimate", "ground_speed_mps_meas", "estimate")), "flight"),
    Panel("wind", "wind, where the air goes (m/s)",
          (S("north (scenario's mean)", "wind_north_mean_mps", "setpoint"),
           S("east (scenario's mean)", "wind_east_mean_mps", "setpoint"),
           S("north estimate", "nav_wind_north_mps", "estimate"), S("east estimate", "nav_wind_east_mps", "estimate")),
          "flight"),
    # airplane: what it did to get there
    Panel("rates", "body rates (deg/s)", (S("p", "p_rad_s"), S("q", "q_rad_s"), S("r", "r_rad_s"),
                                          S("q command", "q_cmd_rad_s", "setpoint"),
                                          S("p gyro", "p_rad_s_meas", "estimate"),
                                          S("q gyro", "q_rad_s_meas", "estimate"),
                                          S("r gyro", "r_rad_s_meas", "estimate")), "airplane", DEG),
    Panel("controls", "controls (throttle 0..1, surfaces -1..1)",
          (S("throttle", "throttle"), S("elevator", "elevator"), S("aileron", "aileron"), S("rudder", "rudder")),
          "airplane", needs=("aileron",)),
    Panel("thrust", "thrust (N)", (S("T", "thrust_n"), S("T command", "thrust_cmd_n", "setpoint")), "airplane"),
    Panel("power", "electric power (W)", (S("power", "power_w"),), "airplane"),
    Panel("energy", "energy used (Wh)", (S("energy", "energy_wh"),), "airplane"),
    Panel("load", "load factor (g)", (S("n", "load_factor"),), "airplane"),
    # the paper's law (Flores et al.): its errors at the virtual particle, its torque and yaw-rate commands, its V
    Panel("particle_errors", "errors at the virtual particle (m)", (S("e_s", "e_s_m"), S("e_d", "e_d_m")),
          "paper's law", needs=PAPER),
    Panel("tau", "pitch torque command tau (N m)", (S("tau", "tau_cmd_n_m"),), "paper's law", needs=PAPER),
    Panel("omega", "yaw-rate command omega (deg/s)", (S("omega", "omega_cmd_rad_s"),), "paper's law", DEG,
          needs=PAPER),
    Panel("lyapunov", "Lyapunov function V (the paper's mixed units)", (S("V", "lyapunov_v"),), "paper's law",
          needs=PAPER),
    # ArduPlane: L1 and AP_TECS
    Panel("l1", "L1: lateral acceleration demand (m/s^2)", (S("a_lat demand", "lateral_accel_cmd_mps2", "setpoint"),),
          "ArduPilot L1 + TECS", needs=L1),
    Panel("l1_angle", "L1: angle to the L1 point nu (deg)", (S("nu", "l1_nu_rad"),), "ArduPilot L1 + TECS", DEG,
          needs=L1),
    Panel("ap_tecs", "TECS: total energy error (J/kg)", (S("STE error", "ste_error_j_per_kg"),),
          "ArduPilot L1 + TECS", needs=L1),
    Panel("ap_tecs_demands", "TECS: demands (m, m/s)",
          (S("height demand", "height_demand_m", "setpoint"), S("airspeed demand", "airspeed_demand_mps", "setpoint"),
           S("climb rate demand", "climb_rate_demand_mps", "setpoint")), "ArduPilot L1 + TECS", needs=L1),
    # PX4: NPFG and its TECS
    Panel("npfg", "NPFG: lateral acceleration demand (m/s^2)",
          (S("a_lat demand", "lateral_accel_cmd_mps2", "setpoint"),), "PX4 NPFG + TECS", needs=NPFG),
    Panel("npfg_wind", "NPFG: feasibility (0..1) and period (s)",
          (S("feasibility", "feasibility"), S("period", "npfg_period_s")), "PX4 NPFG + TECS", needs=NPFG),
    Panel("px4_tecs", "TECS: energy rates (W/kg)",
          (S("STE rate", "ste_rate_estimate_w_per_kg"),
           S("STE rate setpoint", "ste_rate_setpoint_w_per_kg", "setpoint"),
           S("SEB rate", "seb_rate_estimate_w_per_kg"),
           S("SEB rate setpoint", "seb_rate_setpoint_w_per_kg", "setpoint")),
          "PX4 NPFG + TECS", needs=NPFG),
    Panel("px4_tecs_demands", "TECS: setpoints (m, m/s)",
          (S("altitude reference", "altitude_reference_m", "setpoint"),
           S("airspeed setpoint", "airspeed_setpoint_mps", "setpoint"),
           S("height rate setpoint", "height_rate_setpoint_mps", "setpoint")), "PX4 NPFG + TECS", needs=NPFG),
    # the navigation filter (sensed flights): its error against the truth, and the 1-sigma it claims
    Panel("nav_position", "position error of the estimate (m)",
          (S("north error", "nav_error_north_m"), S("east error", "nav_error_east_m"),
           S("down error", "nav_error_down_m"), S("north 1-sigma", "nav_sd_pos_n_m", "setpoint"),
           S("east 1-sigma", "nav_sd_pos_e_m", "setpoint")), "navigation", needs=NAV),
    Panel("nav_attitude", "attitude error of the estimate (deg)",
          (S("roll error", "nav_error_roll_rad"), S("pitch error", "nav_error_pitch_rad"),
           S("yaw error", "nav_error_yaw_rad"), S("roll 1-sigma", "nav_sd_att_x_rad", "setpoint"),
           S("yaw 1-sigma", "nav_sd_att_z_rad", "setpoint")), "navigation", DEG, needs=NAV),
    Panel("nav_gyro_bias", "gyro bias, estimated and true (deg/s)",
          (S("x estimate", "nav_gyro_bias_x_rad_s", "estimate"), S("y estimate", "nav_gyro_bias_y_rad_s", "estimate"),
           S("z estimate", "nav_gyro_bias_z_rad_s", "estimate"), S("x true", "imu_gyro_bias_x_rad_s"),
           S("y true", "imu_gyro_bias_y_rad_s"), S("z true", "imu_gyro_bias_z_rad_s")), "navigation", DEG, needs=NAV),
)
TABS = tuple(dict.fromkeys(p.tab for p in PANELS))


def panels_of(columns) -> list[tuple[Panel, tuple[Series, ...]]]:
    """The panels a flight with these columns (recorded and derived) shows, with their series."""
    found = [(p, p.series_of(columns)) for p in PANELS]
    return [(p, series) for p, series in found if series]


# One colour per law, everywhere (3D, top view, every panel); a single flight is drawn in the first
LAW_COLOURS = ((40, 120, 230), (230, 120, 30), (150, 60, 200), (30, 160, 90), (200, 50, 90), (120, 120, 120))
SERIES_HUES = ((40, 120, 230), (230, 120, 30), (30, 160, 90), (200, 50, 90), (150, 60, 200), (120, 90, 50),
               (100, 100, 100))
DESIRED_COLOUR = (60, 200, 60, 140)  # translucent, drawn beneath the flown tracks (a figure-eight's would hide them)
OUTCOME_COLOURS = {"passed": (40, 170, 80), "missed": (230, 150, 30), "fault": (210, 40, 40)}


LAW_COLOUR_NAMES = ("blue", "orange", "purple", "green", "red", "grey")


def law_colour(k: int) -> tuple[int, int, int]:
    return LAW_COLOURS[k % len(LAW_COLOURS)]


def law_colour_name(k: int) -> str:
    return LAW_COLOUR_NAMES[k % len(LAW_COLOUR_NAMES)]


def _mix(colour, white: float) -> list[int]:
    return [int(round(c + (255 - c) * white)) if white >= 0 else int(round(c * (1 + white))) for c in colour]


def series_style(series: tuple[Series, ...], law: str | None, colour) -> tuple[list[str], list[list[int]], list[float]]:
    """Names, colours and widths of a panel's series. A single flight (law None): a hue per measured series, its
    setpoint lighter and thinner, its estimate darker. A comparison: every series in the law's colour (lighter for
    setpoints, darker for estimates), each name starting with the law's."""
    names, colours, widths = [], [], []
    k = 0
    for s in series:
        base = colour if law is not None else SERIES_HUES[k % len(SERIES_HUES)]
        if law is not None and s.role == "measured":
            base = _mix(colour, 0.3 * min(k, 2))  # a law's several measured series: shades of its colour
        if s.role == "measured":
            k += 1
        shade = {"measured": 0.0, "setpoint": 0.55, "estimate": -0.45}[s.role]
        names.append(f"{law}: {s.label}" if law is not None else s.label)
        colours.append(_mix(base, shade))
        widths.append(1.0 if s.role == "setpoint" else 1.8)
    return names, colours, widths


TRAIL = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                             end=rrb.TimeRangeBoundary.cursor_relative())  # the track flown up to the time cursor


def _spatial(origin: str, contents: list[str] | None = None, title: str = "") -> rrb.Vertical:
    kw3, kw2 = ({"contents": [f"{c}/world/**" for c in contents]}, {"contents": [f"{c}/top/**" for c in contents]}) \
        if contents else ({}, {})
    return rrb.Vertical(
        rrb.Spatial3DView(origin=f"{origin}/world" if not contents else origin, name=f"{title}3D (east, north, up; m)",
                          time_ranges=TRAIL, **kw3),
        rrb.Spatial2DView(origin=f"{origin}/top" if not contents else origin, name="top view (north up; m)",
                          time_ranges=TRAIL, **kw2),
        rrb.TextDocumentView(origin=f"{origin}/legend", name="legend"),
        row_shares=[6, 4, 1.4])


def _tabs(panels: list[Panel], prefix: str, laws: list[str] | None) -> rrb.Tabs:
    tabs = []
    for tab in TABS:
        views = []
        for p in (p for p in panels if p.tab == tab):
            contents = [f"{prefix}/{law}/telemetry/{p.entity}" for law in laws] if laws else f"$origin/{p.entity}"
            views.append(rrb.TimeSeriesView(origin=f"{prefix}/telemetry" if not laws else prefix, name=p.title,
                                            contents=contents, plot_legend=rrb.PlotLegend(rrb.Corner2D.LeftTop)))
        if views:
            tabs.append(rrb.Grid(*views, name=tab))
    return rrb.Tabs(*tabs)


def flight_blueprint(panels: list[Panel]) -> rrb.Blueprint:
    """One flight: 3D, top view and legend on the left; the panels on the right, a tab per group."""
    return rrb.Blueprint(rrb.Horizontal(_spatial(""), _tabs(panels, "", None), column_shares=[2, 3]),
                         collapse_panels=True)


def comparison_blueprint(scenarios: list[str], laws_of: dict[str, list[str]],
                         panels_of_scenario: dict[str, list[Panel]]) -> rrb.Blueprint:
    """A tab per scenario: its laws overlaid in 3D and in the top view, each panel holding every law that has it."""
    tabs = []
    for sc in scenarios:
        laws = laws_of[sc]
        tabs.append(rrb.Horizontal(
            _spatial(f"/{sc}", [f"/{sc}"] + [f"/{sc}/{law}" for law in laws], f"{sc}: "),
            _tabs(panels_of_scenario[sc], f"/{sc}", laws), column_shares=[2, 3], name=sc))
    return rrb.Blueprint(rrb.Tabs(*tabs), collapse_panels=True)


SWEEP_METRICS = (("cross_track_rms_m", "cross-track RMS (m)"), ("cross_track_max_m", "cross-track max (m)"),
                 ("airspeed_rms_mps", "airspeed RMS (m/s)"), ("altitude_rms_m", "altitude RMS (m)"),
                 ("energy_wh", "energy (Wh)"))


def outcome(fault: str, passed: bool) -> str:
    """A sweep's flight as the viewer colours it: faulted, met its bounds, or missed one."""
    return "fault" if fault not in ("none", None) else ("passed" if passed else "missed")


def sweep_blueprint(tracks: bool = True) -> rrb.Blueprint:
    """A sweep: every finished flight's metrics against its index (green passed, orange missed a bound, red faulted)
    and, streamed as it flies, each flight's track in the same colours (sweep.rrd, written after, keeps no tracks)."""
    metrics = [rrb.TimeSeriesView(origin=f"/metrics/{name}", name=title,
                                  time_ranges=rrb.VisibleTimeRange("flight", start=rrb.TimeRangeBoundary.infinite(),
                                                                   end=rrb.TimeRangeBoundary.infinite()))
               for name, title in SWEEP_METRICS]
    legend = rrb.TextDocumentView(origin="/legend", name="legend")
    if not tracks:
        return rrb.Blueprint(rrb.Vertical(rrb.Grid(*metrics), legend, row_shares=[8, 1]), collapse_panels=True)
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Vertical(rrb.Spatial3DView(origin="/world", name="tracks (east, north, up; m)"),
                     rrb.Spatial2DView(origin="/top", name="top view (north up; m)"), legend, row_shares=[6, 4, 1.4]),
        rrb.Grid(*metrics), column_shares=[2, 3]), collapse_panels=True)
