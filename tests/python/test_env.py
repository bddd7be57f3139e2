"""gesture2path.Env: spaces, shapes, determinism, the closed loop against the CLI, rewards, the
judge, rendering and bad input."""
import json

import numpy as np
import pytest

import gesture2path as g2p
from conftest import run_cli


def test_reset_and_step_shapes_and_dtypes(env):
    obs, info = env.reset(seed=3, options={"gesture": "circle", "participant": 1})
    c = env.config
    assert obs["rgb"].shape == (c.image_size, c.image_size, 3) and obs["rgb"].dtype == np.uint8
    assert obs["occupancy"].shape == (c.grid_size, c.grid_size)
    assert obs["occupancy"].dtype == np.int8
    assert set(np.unique(obs["occupancy"])) <= {-1, 0, 100}
    for key, n in (("pose", 3), ("goal", 2), ("velocity", 2)):
        assert obs[key].shape == (n,) and obs[key].dtype == np.float64
    assert obs["t"] == 0.0 and obs["step"] == 0
    assert obs["frame_t"] == 0.0 and obs["lidar_valid"] == 1.0  # a fresh frame, a whole scan
    assert obs["rgb"].std() > 5, "the camera frame is blank"
    # privileged truth is in info only
    assert "keypoints" not in obs and info["keypoints"].shape == (len(info["keypoint_names"]), 3)
    assert info["gesture"] == "circle" and info["participant"] == 1 and info["pool"] == "eval"
    for space_key, arr in obs.items():
        if space_key in env.observation_space:
            assert env.observation_space[space_key].shape == np.shape(arr)
    obs2, reward, terminated, truncated, info2 = env.step(np.array([0.3, 0.0]))
    assert obs2["step"] == 1 and obs2["t"] == pytest.approx(c.dt)
    assert obs2["frame_t"] == obs2["t"]
    assert isinstance(reward, float) and not terminated and not truncated
    assert env.action_space.shape == (2,)
    assert env.action_space.high[0] == pytest.approx(c.v_max)


def test_same_seed_same_observations(env):
    def rollout(seed):
        obs, _ = env.reset(seed=seed, options={"gesture": "left", "participant": 2})
        frames = [obs["rgb"].copy()]
        poses = []
        for i in range(15):
            obs, *_ = env.step([0.4, 0.1 * np.sin(i)])
            frames.append(obs["rgb"].copy())
            poses.append(obs["pose"].copy())
        return np.stack(frames), np.stack(poses)

    f1, p1 = rollout(11)
    f2, p2 = rollout(11)
    f3, _ = rollout(12)
    assert np.array_equal(f1, f2) and np.array_equal(p1, p2)
    assert not np.array_equal(f1, f3), "another seed gave the same episode"


def test_observations_are_fresh_arrays(env):
    obs, _ = env.reset(seed=1, options={"gesture": "left"})
    first = obs["rgb"]
    kept = first.copy()
    env.step([0.5, 0.0])
    assert np.array_equal(first, kept), "a returned observation changed after the next step"


def test_mpc_episode_matches_the_cli_and_reaches_the_goal(tmp_path):
    # the baseline at 0.8 m/s crosses the room well within 200 steps
    over = {"policy.baseline_cruise_mps": 0.8}
    env = g2p.Env(overrides=over)
    obs, info = env.reset(seed=5, options={"gesture": "left", "participant": 2})
    pol = g2p.MpcPolicy(env)
    pol.reset(obs, info)
    poses = [obs["pose"]]
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(pol.act(obs))
        poses.append(obs["pose"])
        if terminated or truncated:
            break
    assert terminated and not truncated and len(poses) <= 201
    assert info["at_goal"] and info["verdict"]["goal_reached"]
    assert info["verdict"]["collisions"] == 0
    assert pol.record["mpc_status"] in ("ok", "max_iterations")
    # the same episode through the C++ CLI: the same poses, step for step
    run_cli("run", "--policy", "mpc", "--gesture", "left", "--participant", "2", "--seed", "5",
            "--set", "policy.baseline_cruise_mps=0.8", "--out", str(tmp_path))
    steps = json.load(open(tmp_path / "episode.json"))["steps"]
    cli = np.array([s["pose"] for s in steps])
    assert cli.shape == np.array(poses).shape
    np.testing.assert_array_equal(cli, np.array(poses))
    verdict = json.load(open(tmp_path / "verdict.json"))["verdict"]
    assert verdict == info["verdict"]


def test_judge_of_the_trajectory_is_the_episode_verdict(env):
    obs, info = env.reset(seed=2, options={"gesture": "right", "participant": 0})
    expert = g2p.ExpertPolicy(env)
    expert.reset(obs, info)
    while True:
        obs, r, term, trunc, info = env.step(expert.act(obs))
        if term or trunc:
            break
    assert info["verdict"]["answered"], info["verdict"]["reason"]
    judged = g2p.judge(info["trajectory"], env.config)
    assert judged["verdict"] == info["verdict"]
    assert judged["metrics"] == info["metrics"]
    assert judged["answer"] == "right"
    # the same trajectory judged as another gesture is not an answer to it, and still names the
    # answer it gave
    other = dict(info["trajectory"], gesture="left")
    assert not g2p.judge(other, env.config)["verdict"]["answered"]
    assert g2p.judge(other, env.config)["answer"] == "right"


def test_bystanders_in_info_and_in_the_judged_trajectory():
    env = g2p.Env(overrides={"scenario.bystanders.count": 2})
    obs, info = env.reset(seed=4, options={"gesture": "left", "participant": 1})
    assert info["bystanders"].shape == (2, 3) and info["bystander_clearances"].shape == (2,)
    assert info["bystander_velocities"].shape == (2, 2) and not info["collision_bystander"]
    expert = g2p.ExpertPolicy(env)
    expert.reset(obs, info)
    start = info["bystanders"].copy()
    while True:
        obs, r, term, trunc, info = env.step(expert.act(obs))
        if term or trunc:
            break
    assert not np.allclose(info["bystanders"][:, :2], start[:, :2]), "the walkers did not walk"
    tr = info["trajectory"]
    assert tr["bystanders"].shape == (2, len(tr["t"]), 3)
    judged = g2p.judge(tr, env.config)
    assert judged["verdict"] == info["verdict"] and "bystander_collisions" in judged["verdict"]
    assert len(judged["metrics"]["bystanders"]) == 2
    # a bystander put where the robot drove is a collision the judge counts
    on_path = np.array(tr["bystanders"])
    on_path[0, :, :2] = tr["robot"][len(tr["t"]) // 2, :2]
    hit = g2p.judge(dict(tr, bystanders=on_path), env.config)["verdict"]
    assert hit["bystander_collisions"] == 1 and not hit["passed"]
    with pytest.raises(ValueError, match="'bystanders' must be"):
        g2p.judge(dict(tr, bystanders=on_path[:, :5]), env.config)
    env.close()


def test_reward_is_progress_minus_penalties(env):
    obs, info = env.reset(seed=4, options={"gesture": "left"})
    d0 = info["goal_distance"]
    obs, reward, *_, info = env.step([0.5, 0.0])
    assert info["person_clearance"] > 1.2 and not info["collision"]
    assert reward == pytest.approx(d0 - info["goal_distance"])
    # driving into the person: a collision costs collision_penalty once per contact
    e = g2p.Env(collision_penalty=100.0)
    obs, info = e.reset(seed=4, options={"gesture": "left"})
    rewards, collided = [], False
    for _ in range(300):
        person = info["person_pose"][:2]
        obs, r, term, trunc, info = e.step(_towards(obs, person))
        rewards.append(r)
        if info["collision"]:
            collided = True
            break
        if term or trunc:
            break
    assert collided, "the robot never touched the person it drove at"
    assert rewards[-1] < -90


def _towards(obs, target):
    x, y, th = obs["pose"]
    heading = np.arctan2(target[1] - y, target[0] - x)
    err = np.arctan2(np.sin(heading - th), np.cos(heading - th))
    return np.array([0.6 if abs(err) < 0.5 else 0.0, 2.0 * err])


def test_waypoint_actions_drive_the_mpc(tmp_path):
    env = g2p.Env(action="waypoint", overrides={"policy.max_episode_s": 60})
    obs, info = env.reset(seed=7, options={"gesture": "left", "participant": 3})
    assert env.action_space.shape == (2,)
    for _ in range(600):
        obs, r, term, trunc, info = env.step(obs["goal"])
        if term or trunc:
            break
    assert term and info["verdict"]["goal_reached"]
    assert info["mpc"]["target"] == pytest.approx(obs["goal"])


def test_render_is_a_top_down_picture(env):
    obs, info = env.reset(seed=1, options={"gesture": "follow"})
    for _ in range(30):
        obs, *_ = env.step([0.5, 0.0])
    img = env.render()
    assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10, "the picture has almost no content"


def test_bad_input_raises_with_the_cpp_message(env, tmp_path):
    with pytest.raises(g2p.Error, match="gesture"):
        env.reset(seed=1, options={"gesture": "wave"})
    with pytest.raises(ValueError, match="unknown options"):
        env.reset(seed=1, options={"gestur": "left"})
    env.reset(seed=1, options={"gesture": "left"})
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step([0.1, 0.2, 0.3])
    with pytest.raises(g2p.Error, match="not finite"):
        env.step([float("nan"), 0.0])
    with pytest.raises(g2p.Error, match="does not exist"):
        g2p.Gesture2PathPolicy(tmp_path / "missing.pt", env)
    with pytest.raises(g2p.Error, match="participant"):
        env.reset(seed=1, options={"gesture": "left", "participant": -1})
    with pytest.raises(g2p.Error, match="no_such_key"):
        g2p.Env(overrides={"sim.no_such_key": 1})
    with pytest.raises(g2p.Error):
        g2p.Env(config=str(tmp_path / "missing.yaml"))
    # the env still works after the errors
    obs, _ = env.reset(seed=1, options={"gesture": "left"})
    env.step([0.2, 0.0])


def test_step_after_the_end_raises():
    env = g2p.Env(overrides={"policy.max_episode_s": 0.3})
    env.reset(seed=1, options={"gesture": "left"})
    results = [env.step([0.0, 0.0]) for _ in range(3)]
    assert results[-1][3] is True and results[-1][2] is False  # truncated, not terminated
    assert "verdict" in results[-1][4]
    with pytest.raises(g2p.Error, match="ended"):
        env.step([0.0, 0.0])
