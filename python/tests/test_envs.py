"""The Gymnasium environments: the checker passes in both modes and dtypes, episodes are
reproducible by seed (realism options on too), the vector environment equals its
environments stepped one by one, autoreset follows Gymnasium's next-step and same-step
modes (no bogus transitions), partial resets, the SB3 adapter where SB3 is installed, and
the built-in controllers as a scripted setpoint policy reach the wall and hold F_d within
5 %."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import muav
from muav.envs import WallContactEnv, WallContactVectorEnv


def quintic(s):
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s * s)


def scripted_action(env, info):
    """The built-in controllers as the policy: the tip reference ramps (quintic, 0.5 s) to
    F_d / k_e inside the wall, where the impedance law settles at exactly F_d, and the force
    reference is F_d."""
    s = env.unwrapped.settings
    target = info["wall_distance"] + info["force_desired"] / info["stiffness"]
    tip = target * quintic(info["t"] / 0.5)
    return np.array(
        [2 * tip / s["tip_range"] - 1, 2 * info["force_desired"] / s["force_range"] - 1],
        dtype=np.float32,
    )


@pytest.mark.parametrize("mode", ["setpoint", "actuators"])
def test_check_env_passes(mode):
    env = gymnasium.make("muav/WallContact-v0", action_mode=mode, render_mode="rgb_array")
    assert env.spec.max_episode_steps == 1000
    check_env(env.unwrapped, skip_render_check=False)
    space = env.unwrapped.observation_space
    assert space.dtype == np.float32 and np.all(np.isfinite(space.low))
    assert np.all(np.isfinite(space.high))
    names = env.unwrapped.observation_names
    assert not set(names) & set(env.unwrapped.action_names) and "a" not in names
    check_env(WallContactEnv(action_mode=mode, dtype="float64"))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    assert frame.min() < 100 < frame.max()  # something is drawn on the white background


@pytest.mark.parametrize("mode", ["setpoint", "actuators"])
def test_the_same_seed_gives_the_same_episode(mode):
    def episode(seed):
        env = WallContactEnv(action_mode=mode)
        obs, info = env.reset(seed=seed)
        out = [obs.copy()]
        rng = np.random.default_rng(1)
        for _ in range(40):
            obs, r, term, trunc, info = env.step(env.action_space.sample() * 0 + rng.uniform(-1, 1, env.action_space.shape))
            out.append(np.append(obs, r))
        return info, np.concatenate(out)

    (ia, a), (ib, b) = episode(11), episode(11)
    assert ia == ib and a.tobytes() == b.tobytes()
    ic, _ = episode(12)
    assert ic["wall_distance"] != ia["wall_distance"]
    # the next episode without a seed continues the stream: again reproducible
    e1, e2 = WallContactEnv(), WallContactEnv()
    e1.reset(seed=3), e2.reset(seed=3)
    assert e1.reset()[1] == e2.reset()[1]


def test_options_override_the_drawn_parameters():
    env = WallContactEnv()
    _, info = env.reset(seed=0, options={"wall_distance": 0.09, "stiffness": 100.0, "force_desired": 1.0})
    assert (info["wall_distance"], info["stiffness"], info["force_desired"]) == (0.09, 100.0, 1.0)
    with pytest.raises(ValueError, match="force_desired"):
        env.reset(options={"force_desired": -1.0})
    with pytest.raises(ValueError, match="action: entry 0 must be finite"):
        env.step(np.array([np.nan, 0.0]))


def test_scripted_setpoint_policy_holds_the_desired_force():
    env = gymnasium.make("muav/WallContact-v0", action_mode="setpoint")
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        forces = []
        for _ in range(990):  # up to the 10-s time limit
            obs, r, term, trunc, info = env.step(scripted_action(env, info))
            assert not term
            forces.append(info["contact_force"])
        f_d = info["force_desired"]
        assert max(forces) > 0
        last = np.array(forces[-100:])
        assert np.all(np.abs(last - f_d) < 0.05 * f_d), (seed, f_d, last.min(), last.max())
        assert obs.dtype == np.float32
        assert obs[-1] == np.float32(f_d) and obs[-2] == np.float32(info["contact_force"])


@pytest.mark.parametrize("mode", ["setpoint", "actuators"])
def test_the_vector_env_equals_single_envs(mode):
    n = 4
    venv = WallContactVectorEnv(num_envs=n, action_mode=mode)
    obs, _ = venv.reset(seed=100)
    singles = [WallContactEnv(action_mode=mode) for _ in range(n)]
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=100 + i)
        np.testing.assert_array_equal(obs[i], o)
    rng = np.random.default_rng(0)
    ended = [False] * n
    resets = 0
    for _ in range(60):
        a = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, rew, term, trunc, _ = venv.step(a)
        for i, e in enumerate(singles):
            if ended[i]:  # next-step autoreset: the single env is reset by hand
                o, _ = e.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, _ = e.step(a[i])
            assert obs[i].tobytes() == o.tobytes() and rew[i] == r
            assert (term[i], trunc[i]) == (te, tr)
            ended[i] = te or tr
    if mode == "actuators":
        assert resets > 0  # random thrusts end episodes: autoreset was exercised


def test_autoreset_is_next_step():
    venv = WallContactVectorEnv(num_envs=3, time_limit=0.05, infos=True)
    if hasattr(gymnasium.vector, "AutoresetMode"):
        assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs0, info0 = venv.reset(seed=5)
    a = np.zeros(venv.action_space.shape, dtype=np.float32)
    for k in range(4):
        obs, rew, term, trunc, info = venv.step(a)
        assert not trunc.any() and not term.any()
    obs, rew, term, trunc, info = venv.step(a)  # step 5: t = 0.05 s, truncated
    assert trunc.all() and not term.any()
    ended = info["wall_distance"].copy()
    obs, rew, term, trunc, info = venv.step(a)  # the reset step
    assert not trunc.any() and not term.any() and np.all(rew == 0)
    assert np.all(info["t"] == 0) and np.all(info["wall_distance"] != ended)
    # the new episodes are those a single env draws after its first
    singles = [WallContactEnv(time_limit=0.05) for _ in range(3)]
    for i, e in enumerate(singles):
        e.reset(seed=5 + i)
        o, inf = e.reset()
        np.testing.assert_array_equal(obs[i], o)
        assert inf["wall_distance"] == info["wall_distance"][i]


def test_a_user_scenario_sets_the_task():
    sc = muav.Scenario.builtin("force-tracking")
    sc["wall.stiffness"] = 300.0
    env = WallContactEnv(scenario=sc, wall_distance=(0.08, 0.08))
    assert env.settings["stiffness"] == (150.0, 1500.0)
    _, info = env.reset(seed=1)
    assert info["wall_distance"] == 0.08
    with pytest.raises(ValueError, match="wall"):
        WallContactEnv(scenario=muav.Scenario.builtin("lyapunov-hold"))
    with pytest.raises(TypeError, match="unknown setting"):
        WallContactEnv(stifness=(1, 2))


def test_a_two_joint_arm_from_its_scenario_holds_the_desired_force():
    """The arm2-force scenario's two-joint arm (CLIK tip control) in the environment, no code:
    its joints are in the observation and the scripted policy holds F_d within 5 %."""
    env = WallContactEnv(scenario=muav.Scenario.builtin("arm2-force"))
    names = env.settings["observation_names"]
    assert "q_shoulder" in names and "qdot_elbow" in names
    check_env(env)
    obs, info = env.reset(seed=0)
    forces = []
    for _ in range(990):
        obs, r, term, trunc, info = env.step(scripted_action(env, info))
        assert not term
        forces.append(info["contact_force"])
    last = np.array(forces[-100:])
    assert np.all(np.abs(last - info["force_desired"]) < 0.05 * info["force_desired"])


def test_an_episode_terminates_when_a_rotor_meets_a_surface():
    """The wall's plane as a surface checked against the vehicle: the paper's rotors reach
    past it, so the first step terminates and names the rotor in info["collision"]; the
    same scenario without that surface runs on."""
    base = muav.Scenario.builtin("force-tracking")
    point, normal = base["wall.point"], base["wall.normal"]
    text = base.to_toml() + (
        f'\n[[surfaces]]\nkind = "plane"\npoint = {list(point)}\nnormal = {list(normal)}\n'
        "stiffness = 100.0\n"
    )
    for sc, hits in [(muav.Scenario.from_toml(text), True), (base, False)]:
        env = WallContactEnv(scenario=sc, wall_distance=(0.1, 0.1))
        _, info = env.reset(seed=0)
        _, _, term, _, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        assert term == hits
        if hits:
            assert info["collision"].startswith("rotor "), info
        else:
            assert info["collision"] is None


def test_constructors_take_their_documented_arguments():
    venv = WallContactVectorEnv(num_envs=2, seed=None)
    a, _ = WallContactVectorEnv(num_envs=2, seed=7).reset()
    b, _ = WallContactVectorEnv(num_envs=2, seed=7).reset()
    assert a.tobytes() == b.tobytes() and a.dtype == np.float32
    o, _ = WallContactEnv(seed=7).reset()
    assert o.tobytes() == a[0].tobytes()
    assert venv.observation_space.shape == (2, 16)
    with pytest.raises(ValueError, match="dtype"):
        WallContactEnv(dtype="float16")
    with pytest.raises(ValueError, match="reward_weights: unknown key"):
        WallContactEnv(reward_weights={"forse": 1.0})
    with pytest.raises(ValueError, match="observation_delay"):
        WallContactEnv(observation_delay=-1)
    WallContactEnv(randomize={"vehicle_mass": (0.9, 1.1)})  # setpoint mode too
    with pytest.raises(ValueError, match="randomize.motor_time_constant"):
        WallContactEnv(randomize={"motor_time_constant": (0.9, 1.1)})  # no lag in the scenario
    with pytest.raises(ValueError, match="autoreset_mode"):
        WallContactVectorEnv(num_envs=2, autoreset_mode="later")


def test_same_step_autoreset_has_no_bogus_transitions():
    """Every episode is exactly as long as the time limit: no step is a reset step, the ending
    step carries the final observation, and the next observation starts the next episode."""
    n = 3
    venv = WallContactVectorEnv(num_envs=n, time_limit=0.05, autoreset_mode="same-step")
    if hasattr(gymnasium.vector, "AutoresetMode"):
        assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    obs, _ = venv.reset(seed=5)
    singles = [WallContactEnv(time_limit=0.05) for _ in range(n)]
    for i, e in enumerate(singles):
        e.reset(seed=5 + i)
    a = np.zeros(venv.action_space.shape, dtype=np.float32)
    lengths, steps = [], np.zeros(n, dtype=int)
    for k in range(17):
        obs, rew, term, trunc, info = venv.step(a)
        steps += 1
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(a[i])
            assert rew[i] == r and (term[i], trunc[i]) == (te, tr)
            if te or tr:
                assert info["_final_obs"][i]
                assert info["final_obs"][i].tobytes() == o.tobytes()
                o, _ = e.reset()
                lengths.append(steps[i])
                steps[i] = 0
            assert obs[i].tobytes() == o.tobytes()
    assert lengths == [5] * (3 * n)


def test_a_reset_mask_resets_only_the_chosen_environments():
    venv = WallContactVectorEnv(num_envs=3, infos=True)
    venv.reset(seed=1)
    a = np.zeros(venv.action_space.shape, dtype=np.float32)
    for _ in range(3):
        venv.step(a)
    obs, info = venv.reset(options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_allclose(info["t"], [0.03, 0.0, 0.03])
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": [1, 0, 1]})


def test_realism_options_repeat_with_the_seed():
    kw = dict(
        action_mode="actuators",
        observation_noise={"gyro": 0.02, "force": 0.05, "position": 0.01},
        observation_bias_walk={"attitude": 0.01, "velocity": 0.02},
        observation_delay=1,
        action_delay=1,
        motor_time_constant=0.03,
        randomize={"vehicle_mass": (0.9, 1.1), "k_t": (0.95, 1.05), "arm_mass": (0.8, 1.2)},
    )

    def run(seed):
        venv = WallContactVectorEnv(num_envs=4, **kw)
        obs, _ = venv.reset(seed=seed)
        out = [obs.copy()]
        rng = np.random.default_rng(0)
        for _ in range(30):
            a = rng.uniform(-0.6, -0.5, venv.action_space.shape).astype(np.float32)
            obs, r, *_ = venv.step(a)
            out += [obs.copy(), r.copy()]
        return b"".join(x.tobytes() for x in out)

    assert run(3) == run(3) and run(3) != run(4)
    env = WallContactEnv(**kw)
    assert env.settings["motor_time_constant"] == 0.03
    check_env(env)


def test_the_sb3_adapter_stores_only_real_transitions():
    pytest.importorskip("stable_baselines3")
    from muav.envs.sb3 import WallContactSB3VecEnv

    venv = WallContactSB3VecEnv(num_envs=4, time_limit=0.05)
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, 16) and obs.dtype == np.float32
    lengths, steps = [], np.zeros(4, dtype=int)
    for _ in range(12):
        obs, rew, dones, infos = venv.step(np.zeros((4, 2), dtype=np.float32))
        steps += 1
        for i in np.flatnonzero(dones):
            assert infos[i]["TimeLimit.truncated"] and "terminal_observation" in infos[i]
            lengths.append(steps[i])
            steps[i] = 0
    assert lengths == [5] * 8


def test_ppo_trains_on_64_environments_through_the_sb3_adapter_without_bogus_transitions():
    """PPO's rollout buffer over WallContactVectorEnv(64): in every environment the episode
    starts are exactly the time limit (5 control periods) apart, so no stored transition
    spans a reset, and every finished episode is 5 steps long."""
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from muav.envs.sb3 import WallContactSB3VecEnv

    torch.set_num_threads(1)
    venv = VecMonitor(WallContactSB3VecEnv(num_envs=64, time_limit=0.05, seed=0))
    model = PPO("MlpPolicy", venv, n_steps=12, batch_size=256, n_epochs=1, seed=0)
    model.learn(2 * 64 * 12)
    assert model.num_timesteps == 2 * 64 * 12
    lengths = [ep["l"] for ep in model.ep_info_buffer]
    assert len(lengths) == 100 and set(lengths) == {5}
    starts = model.rollout_buffer.episode_starts  # (n_steps, num_envs)
    for i in range(64):
        k = np.flatnonzero(starts[:, i])
        assert len(k) >= 2 and set(np.diff(k)) == {5}
