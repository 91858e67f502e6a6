"""`fwjsb list`: the shipped scenarios, aircraft and the registered laws."""

from __future__ import annotations

from fwjsb.cli.stop import EXIT_OK


def cmd_list(args) -> int:
    from fwjsb.core.resources import aircraft_names, scenario_files
    from fwjsb.scenario.loader import load_scenario

    rows = []
    for p in scenario_files():
        sc = load_scenario(p)
        rows.append((p.name, sc.plant, sc.controller.label, sc.description.splitlines()[0] if sc.description else ""))
    print("scenarios:")
    header = ("file", "plant", "law", "description")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(3)]
    for row in [header, *rows]:
        print("  " + "  ".join(f"{cell:{w}}" for cell, w in zip(row[:3], widths, strict=True)) + "  " + row[3])
    print("aircraft:")
    for name in aircraft_names():
        print(f"  {name}")
    from fwjsb.control import registry

    registry.load_entry_points()
    print("laws:")
    width = max(len(name) for name in registry.LAWS)
    for name, law in registry.LAWS.items():
        shipped = "" if name in registry.BUILT_IN else "  (a plug-in)"
        print(f"  {name:{width}}  {law.description}{shipped}")
    return EXIT_OK
