"""Control laws behind one interface: `step(state) -> output` with `output.command` a Command."""
