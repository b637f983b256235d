"""Scenarios: chase and capture, attitude slew, U&Y joint motion and line tasks, the closed
loop that runs them, and :func:`~freeflyer.scenarios.maneuver.run_maneuver` (config -> run)."""
