"""The inertia build-up of uav3kg: components with masses, positions and shapes -> CG, I_x, I_y, I_z, I_xz.

    python -m tools.inertia            # print the table; --write also sets the XML and docs/aircraft.md

Positions are in JSBSim's structural frame (x aft from the nose, y right, z up, metres), as in the aircraft XML.
Each component is a point mass, a thin rectangular plate (wing, tail surfaces) or a slender rod (the fuselage),
with its own inertia about its centroid added (parallel-axis theorem). The wiring, covering and fasteners are placed
where they put the CG at the XML's CG (x = 0.30 m, the wing's quarter chord), within the fuselage.
Sources for the masses are in docs/aircraft.md (typical parts of a 3 kg, 2 m electric survey airplane).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
XML = ROOT / "fwjsb" / "aircraft" / "uav3kg" / "uav3kg.xml"
DOC = ROOT / "docs" / "aircraft.md"
CG_X_M = 0.30  # the XML's CG (and aerodynamic reference point): the quarter chord of a wing from x = 0.225 m


@dataclass(frozen=True)
class Part:
    name: str
    mass_kg: float
    x_m: float  # centroid, aft from the nose
    z_m: float  # centroid, up from the thrust line
    shape: str = "point"  # point | plate_xy (span along y, chord along x) | plate_xz (vertical) | rod_x
    size_a_m: float = 0.0  # plate: span (y) or height (z); rod: length
    size_b_m: float = 0.0  # plate: chord (x)
    source: str = ""


PARTS = (
    Part("motor, propeller, spinner", 0.22, 0.00, 0.00, source="850 Kv outrunner 0.15 kg + 12x6 prop 0.04 + mount"),
    Part("ESC", 0.05, 0.08, 0.00, source="40 A ESC"),
    Part("battery (3S 4000 mAh LiPo)", 0.33, 0.05, -0.02, source="LiPo data sheets: 0.30-0.35 kg"),
    Part("payload (camera)", 0.40, 0.12, -0.05, source="survey camera class"),
    Part("avionics (autopilot, GPS, receiver, 4 servos)", 0.22, 0.30, 0.00, source="Pixhawk-class set"),
    Part("landing gear", 0.18, 0.28, -0.12, source="tricycle gear, wire legs, wheels"),
    Part("wing (2.0 m x 0.30 m, foam and spar)", 0.95, 0.375, 0.04, "plate_xy", 2.0, 0.30,
         source="wing loading 5 kg/m^2 class: ~1.6 kg/m^2 of wing structure"),
    Part("fuselage pod and tail boom (1.1 m)", 0.35, 0.50, 0.00, "rod_x", 1.10, source="carbon boom + pod"),
    Part("horizontal tail (0.60 m x 0.15 m)", 0.08, 1.15, 0.00, "plate_xy", 0.60, 0.15, source="0.09 m^2 (XML)"),
    Part("vertical tail (0.25 m x 0.18 m)", 0.05, 1.17, 0.12, "plate_xz", 0.25, 0.18, source="0.05 m^2 (XML)"),
)
WIRING_KG = 0.17  # wiring, covering, fasteners: placed to put the CG at CG_X_M
PUBLISHED = (  # for comparison (kg, kg m^2)
    ("Skywalker X8, a 2.1 m flying wing (Gryte et al., ICUAS 2018)", 3.36, 1.229, 0.1702, 0.8808, 0.9343),
    ("Aerosonde, 2.9 m, 4x the mass (Beard and McLain, Small Unmanned Aircraft, 2012)", 13.5, 0.8244, 1.135,
     1.759, 0.1204),
    ("the values linearised in issue 16's table (I_y 0.2, I_z 0.45)", 3.0, None, 0.2, 0.45, None),
)


def _own(p: Part) -> np.ndarray:
    """(I_xx, I_yy, I_zz) of the part about its own centroid."""
    m, a, b = p.mass_kg, p.size_a_m, p.size_b_m
    if p.shape == "plate_xy":  # in the x-y plane: span a along y, chord b along x
        return np.array([m * a * a / 12, m * b * b / 12, m * (a * a + b * b) / 12])
    if p.shape == "plate_xz":  # vertical: height a along z, chord b along x
        return np.array([m * a * a / 12, m * (a * a + b * b) / 12, m * b * b / 12])
    if p.shape == "rod_x":
        return np.array([0.0, m * a * a / 12, m * a * a / 12])
    return np.zeros(3)


def build_up() -> dict:
    parts = list(PARTS)
    moment = sum(p.mass_kg * p.x_m for p in parts)
    total = sum(p.mass_kg for p in parts) + WIRING_KG
    wiring_x = (CG_X_M * total - moment) / WIRING_KG
    if not 0.0 <= wiring_x <= 1.1:
        raise ValueError(f"the CG cannot be put at {CG_X_M} m: the wiring would sit at x = {wiring_x:.2f} m")
    parts.append(Part("wiring, covering, fasteners", WIRING_KG, wiring_x, 0.0, source="placed to set the CG"))
    cg_x = sum(p.mass_kg * p.x_m for p in parts) / total
    cg_z = sum(p.mass_kg * p.z_m for p in parts) / total
    ixx = iyy = izz = ixz = 0.0
    for p in parts:
        dx, dz = p.x_m - cg_x, p.z_m - cg_z
        own = _own(p)
        ixx += own[0] + p.mass_kg * dz * dz
        iyy += own[1] + p.mass_kg * (dx * dx + dz * dz)
        izz += own[2] + p.mass_kg * dx * dx
        ixz += p.mass_kg * dx * dz  # the product of inertia, +integral x z dm (the XML's ixz; same in body axes)
    return {"parts": parts, "mass_kg": total, "cg_x_m": cg_x, "cg_z_m": cg_z,
            "ixx": ixx, "iyy": iyy, "izz": izz, "ixz": ixz}


def table(b: dict) -> str:
    from fwjsb.airframe.variants import INERTIA_VARIANTS

    paper = INERTIA_VARIANTS["paper_inertia"]
    rows = ["| part | mass (kg) | x (m) | z (m) | shape | source |", "|---|---:|---:|---:|---|---|"]
    for p in b["parts"]:
        shape = {"point": "point", "rod_x": f"rod {p.size_a_m:g} m"}.get(p.shape,
                                                                          f"plate {p.size_a_m:g} x {p.size_b_m:g} m")
        rows.append(f"| {p.name} | {p.mass_kg:.2f} | {p.x_m:.3f} | {p.z_m:.2f} | {shape} | {p.source} |")
    rows.append(f"| **total** | **{b['mass_kg']:.2f}** | CG {b['cg_x_m']:.3f} | {b['cg_z_m']:.3f} | | |")
    rows += ["", "| | I_x | I_y | I_z | I_xz (kg m^2) |", "|---|---:|---:|---:|---:|",
             f"| uav3kg, this build-up (the default, `realistic`) | {b['ixx']:.3f} | {b['iyy']:.3f} | "
             f"{b['izz']:.3f} | {b['ixz']:.4f} |",
             "| uav3kg `paper_inertia` (the paper's I_y; fwjsb's earlier I_x, I_z) | "
             f"{paper['ixx']:.3f} | {paper['iyy']:.3f} | {paper['izz']:.3f} | {paper['ixz']:g} |"]
    for name, m, ix, iy, iz, ixz in PUBLISHED:
        cells = " | ".join("-" if v is None else f"{v:.3f}" for v in (ix, iy, iz, ixz))
        rows.append(f"| {name}, {m:g} kg | {cells} |")
    return "\n".join(rows)


def write_xml(b: dict) -> None:
    from fwjsb.airframe.variants import set_xml_number

    text = XML.read_text()
    for tag in ("ixx", "iyy", "izz", "ixz"):
        text = set_xml_number(text, tag, f"{b[tag]:.4f}", str(XML))
    XML.write_text(text)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true", help="set the XML's inertias and docs/aircraft.md's table")
    args = ap.parse_args()
    b = build_up()
    print(table(b))
    if args.write:
        from fwjsb.outputs.markdown import replace_block

        write_xml(b)
        replace_block(DOC, "inertia", table(b))


if __name__ == "__main__":
    main()
