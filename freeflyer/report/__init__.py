"""The generated paper report (issue 5): figures, claims and rendering from a results dataset.

    from freeflyer.report import render_report
    render_report("multirun/2025-01-01_00-00-00", "reports/paper")

Figures are built from :func:`freeflyer.load_results`'s DataFrame by one function each
(:data:`FIGURES`), on matplotlib's Agg canvas (no pyplot); :func:`claims` measures each claim of
both papers on the same data. No Hydra here: ``pipelines/report.py`` is the command line.
"""
from .animation import animate_pm4b
from .claims import CLAIMS, claims
from .data import NotInDataset, load_extras, monte_carlo_table, select_run
from .figures import (FIGURES, fig_mc_uncertainty, fig_pm2_singularity, fig_pm4a_joint_angles, fig_pm4b_snapshots,
                      fig_pm5_grasp_torque, fig_pm6_decel_ratio, fig_pm7_mb1_vs_tj, fig_pm7_seeds,
                      fig_pm_spatial_capture, fig_pm_spatial_6dof, fig_pm_table1_cost,
                      fig_uy3_deploy, fig_uy4_cyclic, fig_uy5_capture, fig_uy6_capture_3axis, fig_uy7_capture_2axis,
                      fig_uy_jstar, save_figure)
from .render import RenderResult, dataset_problems, render_report

__all__ = ["render_report", "RenderResult", "dataset_problems", "claims", "CLAIMS", "FIGURES", "NotInDataset", "animate_pm4b",
           "save_figure", "select_run", "monte_carlo_table", "load_extras",
           "fig_pm2_singularity", "fig_pm4a_joint_angles", "fig_pm4b_snapshots", "fig_pm5_grasp_torque",
           "fig_pm6_decel_ratio", "fig_pm7_mb1_vs_tj", "fig_pm7_seeds", "fig_pm_spatial_capture", "fig_pm_spatial_6dof", "fig_pm_table1_cost",
           "fig_mc_uncertainty",
           "fig_uy3_deploy", "fig_uy4_cyclic", "fig_uy5_capture", "fig_uy6_capture_3axis", "fig_uy7_capture_2axis",
           "fig_uy_jstar"]
