"""One task frame for both dimensions: the layout follows from n_e, the task and search from it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hctctrl import models
from hctctrl.exceptions import ConfigurationError
from hctctrl.sim.components import components_for, spatial_components
from hctctrl.sim.frames import PLANAR, SPATIAL, PlanarFrame, TaskFrame
from hctctrl.sim.task import CircleTask, TaskParams, searched_joints


def test_planar_frame_is_the_papers_layout():
    """Planar: q = (x, z, theta, q_m), s = (0, -1), the circle in x-z, pitch searched."""
    f = TaskFrame(2)
    assert f == PLANAR and f.planar
    q = np.arange(5.0)
    assert list(q[f.position]) == [0.0, 1.0] and list(q[f.attitude]) == [2.0]
    assert list(q[f.joints]) == [3.0, 4.0] and f.n_pose == 3
    assert list(f.s) == [0.0, -1.0] and not f.s.flags.writeable
    assert (f.tangent_axis, f.second_axis, f.normal_axis, f.searched_attitude) == (0, 1, 1, 2)


def test_spatial_frame_is_the_marine_layout():
    """Spatial: q = (x, y, z, roll, pitch, yaw, q_m), s = (0, 0, -1), circle in x-y."""
    f = TaskFrame(3)
    assert f == SPATIAL and not f.planar
    q = np.arange(9.0)
    assert list(q[f.position]) == [0.0, 1.0, 2.0] and list(q[f.attitude]) == [3.0, 4.0, 5.0]
    assert list(q[f.joints]) == [6.0, 7.0, 8.0]
    assert list(f.s) == [0.0, 0.0, -1.0]
    assert (f.tangent_axis, f.second_axis, f.normal_axis, f.searched_attitude) == (0, 1, 2, 4)


@pytest.mark.parametrize("frame", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_force_vector_and_along_s_invert_each_other(frame):
    """along_s(force_vector(F)) == F; an out array is written in place."""
    out = np.full(frame.n_e, np.nan)
    v = frame.force_vector(12.5, out)
    assert v is out and frame.along_s(v) == 12.5
    assert np.array_equal(v, -12.5 * np.eye(frame.n_e)[-1])


def test_other_dimensions_are_refused_with_the_choices():
    with pytest.raises(ConfigurationError, match=r"TaskFrame\(n_e=4\).*one of \[2, 3\]"):
        TaskFrame(4)


def test_former_name_is_the_planar_frame():
    assert PlanarFrame is TaskFrame and PlanarFrame() == PLANAR


def test_frame_of_a_system_follows_its_dimension():
    assert TaskFrame.of_system(models.paper_planar()) is PLANAR
    assert TaskFrame.of_system(models.spatial_example()) is SPATIAL
    assert components_for(models.paper_planar()).frame is PLANAR
    assert components_for(models.spatial_example()).frame is SPATIAL
    assert spatial_components().frame is SPATIAL


@pytest.mark.parametrize("frame", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_circle_moves_in_the_frames_plane(frame):
    """Position on the circle through the start, in the tangent/second plane; others fixed."""
    start = np.array([1.0, 2.0, 3.0])[: frame.n_e]
    params = TaskParams(radius=0.5, period=10.0, t_hold=0.5, t_ramp=1.0)
    task = CircleTask(start, params, frame)
    assert np.array_equal(task.reference(0.0)[0], start)
    i, j = frame.tangent_axis, frame.second_axis
    for t in (0.7, 1.2, 3.0, 8.0):
        ref = task.reference(t)
        assert ref.shape == (3, frame.n_e)
        a, w, al = task.angle(t)
        assert ref[0, i] == pytest.approx(0.5 + 0.5 * math.cos(a), abs=1e-15)
        assert ref[0, j] == pytest.approx(start[j] + 0.5 * math.sin(a), abs=1e-15)
        assert ref[1, j] == pytest.approx(0.5 * w * math.cos(a), abs=1e-15)
        others = [k for k in range(frame.n_e) if k not in (i, j)]
        assert np.array_equal(ref[0, others], start[others])
        assert not np.any(ref[1:, others])
        assert task.z_ref(t) == (ref[0, frame.normal_axis], ref[1, frame.normal_axis])


def test_posture_grid_is_the_frames():
    """Planar: every joint on 9 values; spatial: the first three joints on 5 values."""
    planar, spatial = models.paper_planar(), models.work_class()
    assert searched_joints(planar, PLANAR) == list(range(planar.n_m))
    assert spatial.n_m > 3 and searched_joints(spatial, SPATIAL) == [0, 1, 2]
    assert (PLANAR.posture_steps, SPATIAL.posture_steps) == (9, 5)
