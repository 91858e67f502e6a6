"""The README's two lines and the generated docs stay true."""

import re
import subprocess
import sys
from pathlib import Path

from rerun.chunk import RrdReader

from fwjsb.outputs.markdown import read_block

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _line_after(marker: str) -> str:
    block = README.split(marker, 1)[1]
    return re.search(r"```\n(.+?)\n```", block, re.S).group(1).strip()


def test_ci_runs_the_readme_test_line_verbatim():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "<!-- test-line -->" in ci and "bash -c \"$line\"" in ci
    assert "pytest" in _line_after("<!-- test-line -->")


def test_readme_main_job_flies_paper_circle_and_leaves_a_readable_rrd(tmp_path):
    line = _line_after("<!-- main-job -->")
    command = line.split("&&")[-1].strip()
    assert command == ".venv/bin/fwjsb run scenarios/paper-circle.yaml", command
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", str(ROOT / "scenarios" / "paper-circle.yaml")],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1 and runs[0].name.startswith("paper-circle-")
    entities = {c.entity_path for c in RrdReader(str(runs[0] / "flight.rrd")).stream().collect().stream()}
    assert {"/world/airplane", "/world/desired_path", "/telemetry/airspeed"} <= entities


def test_scenario_key_reference_is_current():
    from tools.scenario_doc import DOC, reference

    assert read_block(DOC, "keys") == reference().strip(), "run: python -m tools.scenario_doc"


def test_the_json_schema_is_current_and_fwjsb_schema_prints_it():
    import json
    import subprocess
    import sys

    from tools.scenario_doc import SCHEMA, schema_text

    assert SCHEMA.read_text() == schema_text(), "run: python -m tools.scenario_doc"
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "schema"], capture_output=True, text=True)
    schema = json.loads(r.stdout)
    assert r.returncode == 0 and schema["title"] == "fwjsb scenario"
    assert schema["additionalProperties"] is False and "path" in schema["required"]


def test_the_modes_and_inertia_tables_in_docs_aircraft_are_current():
    from fwjsb.outputs.aircraft_report import envelope_table
    from tools.inertia import DOC, build_up, table

    assert read_block(DOC, "modes") == envelope_table().strip(), "run: python -m tools.modes_table --write"
    assert read_block(DOC, "inertia") == table(build_up()).strip(), "run: python -m tools.inertia --write"
