"""The plotting functions work headless for any trajectory, with and without obstacles or dt."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import rnnik  # noqa: E402
import rnnik._geometry  # noqa: E402
from rnnik import metrics, plot  # noqa: E402


@pytest.fixture(scope="module")
def run(circle) -> metrics.ScenarioRun:
    return metrics.run_scenario(circle)


def test_plot_functions_with_new_figures(run) -> None:
    sc, traj = run.scenario, run.trajectory
    ax = plot.plot_arm_3d(sc.robot, traj, sc.waypoints, sc.obstacles, every=25)
    assert ax.name == "3d" and ax.get_xlabel() == "x (m)" and ax.get_zlabel() == "z (m)"
    assert ax.get_legend() is not None
    fig = plot.plot_joints(sc.robot, traj, sc.dt, q0=sc.q0)
    assert len([a for a in fig.axes if a.get_visible()]) == 8  # 7 joints + speeds
    assert fig.axes[0].get_ylabel() == "angle (deg)"
    ax = plot.plot_tracking_error(traj, sc.dt, position_tol=1e-9)
    assert ax.get_yscale() == "log" and "(m)" in ax.get_ylabel() and ax.get_xlabel() == "time (s)"
    ax = plot.plot_clearance(traj, sc.dt, sc.safety_margin, unconstrained=run.unconstrained_clearance,
                             link_names=sc.robot.link_names)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("safety margin" in label for label in labels)
    assert any("without the obstacle" in label for label in labels)
    plt.close("all")


def test_plots_of_a_path_without_obstacles_or_dt(pa10: rnnik.Robot, circle) -> None:
    traj = rnnik.Solver(pa10).track(circle.waypoints[:15], circle.q0)
    ax = plot.plot_arm_3d(pa10, traj, circle.waypoints[:15])
    assert ax.get_title()
    fig = plot.plot_joints(pa10, traj)  # no dt: waypoint index, no speed panel
    assert len([a for a in fig.axes if a.get_visible()]) == 7
    ax = plot.plot_tracking_error(traj)
    assert ax.get_xlabel() == "waypoint"
    ax = plot.plot_clearance(traj)  # inf clearance everywhere: still draws
    assert ax.get_ylabel() == "link-obstacle clearance (m)"
    empty = rnnik.Solver(pa10).track(np.zeros((0, 3)), circle.q0, dt=0.1)
    plot.plot_arm_3d(pa10, empty, np.zeros((0, 3)))
    plot.plot_tracking_error(empty)
    plot.plot_clearance(empty, safety_margin=0.01)
    plt.close("all")


def test_save_scenario_figures(run, tmp_path) -> None:
    files = plot.save_scenario_figures(run.scenario, run.trajectory, tmp_path / "figs",
                                       unconstrained_clearance=run.unconstrained_clearance, dpi=60)
    assert [f.name for f in files] == [f"circle_{name}.png" for name in plot.FIGURE_NAMES]
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert plt.get_fignums() == []  # drawn off pyplot


def test_arm_figure_draws_every_shape(run) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from test_viewer import all_shapes, shape

    sc, traj = run.scenario, run.trajectory
    shapes = all_shapes()
    ax = plot.plot_arm_3d(sc.robot, traj, sc.waypoints, shapes, every=50)
    drawn = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(drawn) == len(shapes)
    # One polygon per mesh face, and the view holds the bounded shapes (the crate's far corner).
    meshes = rnnik._geometry.obstacle_meshes(shapes)
    ax.figure.canvas.draw()  # the 3-D polygons are projected at draw time
    assert [len(c.get_paths()) for c in drawn] == [len(m.faces) for m in meshes]
    assert ax.get_ylim()[0] <= -0.55 and ax.get_zlim()[1] >= 1.05
    # A sphere of radius 0 has no faces: drawn as a point.
    ax = plot.plot_arm_3d(sc.robot, traj, sc.waypoints, [rnnik.Sphere(center=(0.6, 0.0, 0.5), radius=0.0)])
    ax.figure.canvas.draw()
    assert not [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    # A shape it cannot draw: InputError, before anything is drawn.
    ax = plot.plot_arm_3d(sc.robot, traj, sc.waypoints, [])
    before = len(ax.lines)
    with pytest.raises(rnnik.InputError, match="cannot draw a shape of type 'Cone'"):
        plot.plot_arm_3d(sc.robot, traj, sc.waypoints, [shape("Cone", radius=1.0)], ax=ax)
    assert len(ax.lines) == before
    plt.close("all")


def test_arm_figure_draws_the_link_bodies_at_each_shown_posture() -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from test_viewer import BODY_ROBOTS, body_triangles, panda_line

    poses, traj = panda_line()
    for kind, (make, geometry, _shapes, triangles) in BODY_ROBOTS.items():
        robot = make()
        ax = plot.plot_arm_3d(robot, traj, poses[:, :3, 3], every=2)
        ax.figure.canvas.draw()  # the 3-D polygons are projected at draw time
        drawn = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
        # Postures 0, 2 and 4: one surface each, holding every triangle of that posture's bodies.
        assert [c.get_gid() for c in drawn] == [plot.LINK_BODIES_GID] * 3, kind
        expected = [body_triangles(robot, traj.q[k])[1] for k in (0, 2, 4)]
        assert [len(c.get_paths()) for c in drawn] == expected == [triangles] * 3, kind
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert f"link bodies ({geometry})" in labels
        plt.close("all")
    # Bare segments: no body surface.
    ax = plot.plot_arm_3d(rnnik.Robot.panda(collision="segments"), traj, poses[:, :3, 3], every=2)
    assert not [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    plt.close("all")
