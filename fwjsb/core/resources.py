"""Where the shipped aircraft and scenarios live, in a checkout and when installed."""

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parents[1]  # fwjsb/
AIRCRAFT_DIR = PACKAGE_DIR / "aircraft"
SCENARIO_DIR = PACKAGE_DIR / "scenarios"


def aircraft_names() -> list[str]:
    """Names of the shipped aircraft (folders aircraft/NAME/ holding NAME.xml)."""
    return sorted(p.name for p in AIRCRAFT_DIR.iterdir() if (p / f"{p.name}.xml").is_file())


def scenario_files() -> list[Path]:
    return sorted(SCENARIO_DIR.glob("*.yaml"))
