"""Scenarios: chase and capture, attitude slew, U&Y joint motion and line tasks, the closed
loop that runs them, the scenario-kind protocol (:mod:`freeflyer.scenarios.kind`), the built-in
kinds (:mod:`freeflyer.scenarios.kinds`) and :func:`~freeflyer.scenarios.maneuver.run_maneuver`
(config -> run, through ``scenario._target_`` and ``controller._target_``)."""
