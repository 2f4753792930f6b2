"""recal.register on numpy arrays: every method on a real cloud with a known motion, the result's fields, the
degeneracy report, and that the GIL is released while it runs."""

import threading
import time

import numpy as np
import pytest

import recal
from conftest import pose_distance, rigid, shared_data, transformed

METHODS = ["icp", "nicp", "gicp", "ndt", "symmetric"]


@pytest.fixture(scope="module")
def bunny():
    cloud = recal.read_point_cloud(str(shared_data("pcl_bunny/bun0.pcd")))
    return np.asarray(cloud.points, dtype=np.float64), np.asarray(cloud.normals, dtype=np.float64)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_finds_a_known_motion_of_the_bunny(bunny, method):
    target, _ = bunny
    T_true = rigid([0.2, 1, 0.1], 8, [0.012, -0.008, 0.005])
    source = transformed(target, np.linalg.inv(T_true))
    options = {"ndt_resolution": 0.02} if method == "ndt" else {}
    result = recal.register(source, target, method=method, max_correspondence_distance=0.03, **options)
    assert result.converged, result
    translation_m, rotation_deg = pose_distance(result.T_target_source, T_true)
    # NDT's Gaussians smear the surface: its optimum is near, not at, the truth.
    assert translation_m < (2e-3 if method == "ndt" else 1e-4), result
    assert rotation_deg < (0.5 if method == "ndt" else 0.01), result


def test_the_result_has_every_field_with_units_and_shapes(bunny):
    target, normals = bunny
    T_true = rigid([0, 0, 1], 5, [0.01, 0, 0])
    source = transformed(target, np.linalg.inv(T_true))
    r = recal.register(source, target, "nicp", np.eye(4), 0.05, target_normals=normals)
    assert r.status == "converged" and r.converged
    assert r.T_target_source.shape == (4, 4) and r.T_target_source.dtype == np.float64
    assert r.covariance.shape == (6, 6) and np.allclose(r.covariance, r.covariance.T)
    assert r.hessian.shape == (6, 6) and r.gradient.shape == (6,)
    assert r.relative_eigenvalues.shape == (6,) and r.relative_eigenvalues[-1] == pytest.approx(1.0)
    assert r.degenerate_directions == [] and r.degenerate_dofs == 0
    assert 0.99 <= r.fitness <= 1.0 and r.inlier_rmse < 1e-4
    assert r.iterations >= 1 and r.num_source_points == len(source) and r.num_inliers <= r.num_correspondences
    assert r.time_ms > 0 and isinstance(r.criterion, str)
    assert "converged" in repr(r)


def test_a_plane_leaves_three_directions_unconstrained():
    grid = np.stack(np.meshgrid(np.linspace(-0.5, 0.5, 60), np.linspace(-0.5, 0.5, 60)), -1).reshape(-1, 2)
    plane = np.column_stack([grid, np.zeros(len(grid))])
    normals = np.tile([0.0, 0.0, 1.0], (len(plane), 1))
    r = recal.register(plane + [0, 0, 0.01], plane, "nicp", target_normals=normals)
    assert r.degenerate_dofs == 3
    descriptions = [d.description for d in r.degenerate_directions]
    assert sum(d.startswith("translation") for d in descriptions) == 2, descriptions
    assert all(np.linalg.norm(d.translation) in (0.0, pytest.approx(1.0)) for d in r.degenerate_directions)
    assert r.T_target_source[2, 3] == pytest.approx(-0.01, abs=1e-6)


def test_clouds_too_far_apart_are_a_status_not_an_exception(bunny):
    target, _ = bunny
    r = recal.register(target + [5.0, 0, 0], target, "icp", max_correspondence_distance=0.01)
    assert r.status == "too_few_correspondences" and not r.converged


def test_float32_float64_and_strided_views_give_the_same_pose(bunny):
    target, _ = bunny
    source = transformed(target, rigid([1, 0, 0], 4, [0, 0.01, 0]))
    wide = np.zeros((len(source), 6))
    wide[:, ::2] = source  # a non-contiguous view
    results = [recal.register(s, target, "icp") for s in (source, source.astype(np.float32), wide[:, ::2])]
    for r in results[1:]:
        assert np.array_equal(r.T_target_source, results[0].T_target_source)


def test_results_do_not_depend_on_the_thread_count(bunny):
    target, _ = bunny
    source = transformed(target, rigid([0, 1, 0], 6, [0.005, 0, 0.01]))
    one = recal.register(source, target, "gicp", num_threads=1)
    two = recal.register(source, target, "gicp", num_threads=2)
    assert np.array_equal(one.T_target_source, two.T_target_source)
    assert np.array_equal(one.covariance, two.covariance)


def test_the_initial_guess_and_the_iteration_budget_are_used(bunny):
    target, _ = bunny
    T_true = rigid([0, 0, 1], 30, [0.05, 0.02, 0])
    source = transformed(target, np.linalg.inv(T_true))
    guided = recal.register(source, target, "nicp", init=T_true, max_correspondence_distance=0.01)
    assert guided.converged and guided.iterations <= 3
    capped = recal.register(source, target, "icp", max_iterations=2, max_correspondence_distance=0.2)
    assert capped.status == "max_iterations" and capped.iterations == 2


def count_wakeups_during(call):
    """How often a Python thread that sleeps 1 ms at a time runs while `call` runs in this thread."""
    wakeups, running = [0], [True]

    def ticker():
        while running[0]:
            time.sleep(0.001)
            wakeups[0] += 1

    thread = threading.Thread(target=ticker)
    thread.start()
    time.sleep(0.01)
    before = wakeups[0]
    start = time.perf_counter()
    call()
    elapsed = time.perf_counter() - start
    during = wakeups[0] - before
    running[0] = False
    thread.join()
    return during, elapsed


def test_the_gil_is_released_while_registering():
    # Held, the ticker could not run once during the call; released, it runs every few milliseconds.
    rng = np.random.default_rng(1)
    target = rng.uniform(-1, 1, (150_000, 3))
    source = target + [0.002, 0, 0]
    during, elapsed = count_wakeups_during(lambda: recal.register(source, target, "icp", max_iterations=5))
    assert elapsed > 0.05, "the call is too short to tell"
    assert during >= 10, f"the ticker ran {during} times during a {elapsed:.3f} s registration"
