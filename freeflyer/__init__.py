"""freeflyer: dynamics and control of free-flying space robots with several manipulators.

Implements Papadopoulos & Moosavian (barycentric-vector dynamics, MB1/MB2/TJ
control, chase and capture) and Umetani & Yoshida (generalized Jacobian, RMRC).
"""
from freeflyer.model.description import RobotDescription, load_description, parse_robot
from freeflyer.results.dataset import load_results, load_run_table, results_dataset
from freeflyer.model.robot import Robot, builtin_robot_names, load_robot

__all__ = ["Robot", "RobotDescription", "load_robot", "load_description", "parse_robot", "builtin_robot_names",
           "load_results", "load_run_table", "results_dataset"]
__version__ = "0.1.0"
