"""Determinism (issue 6): same config and seed, same bits; every stream from the documented
derivation; no global or time-based seeding anywhere.

Also part of this row, elsewhere in the suite (see docs/reliability.md):
``tests/experiments/test_exp_backends.py::test_one_and_two_local_workers_give_identical_stores``,
``::test_ray_and_local_give_identical_stores`` and
``tests/experiments/test_exp_resume.py`` / ``tests/reliability/test_crash_safety.py`` (killed and
resumed sweeps equal a straight one).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import random
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import onlineq
from onlineq import _core
from onlineq.experiments.sweeps.spec import derive_seed as sweep_seed

REPO = Path(__file__).resolve().parents[2]
LOG_FIELDS = ("payoff", "outcome", "steps", "updates", "temperature")


def _cfg(**kw: Any) -> onlineq.TrainConfig:
    base: dict[str, Any] = {"trials": 25, "t_trials": 15, "t_start": 0.5, "seed": 11}
    base.update(kw)
    base.setdefault("world", {"max_steps": 30})
    return onlineq.TrainConfig.model_validate(base)


def _fingerprint(res: onlineq.TrainResult) -> str:
    """SHA-256 over the raw bytes of every log array, the weights and the exploration state."""
    h = hashlib.sha256()
    for name in LOG_FIELDS:
        arr = np.ascontiguousarray(getattr(res, name))
        h.update(name.encode() + str(arr.dtype).encode() + arr.tobytes())
    h.update(np.ascontiguousarray(res.agent._core.params()).tobytes())
    h.update(res.agent._core.rng_json().encode())
    return h.hexdigest()


LEARNERS = list(
    itertools.product(("standard", "mcql", "qlambda"), ("online", "replay"), ("separate", "shared"))
)


@pytest.mark.parametrize(("rule", "mode", "architecture"), LEARNERS)
def test_repeated_runs_are_bit_identical_for_every_learner(
    rule: str, mode: str, architecture: str
) -> None:
    cfg = _cfg(rule=rule, mode=mode, architecture=architecture)
    a, b = onlineq.train(cfg), onlineq.train(cfg)
    for name in LOG_FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name
    assert a.agent._core.params().tobytes() == b.agent._core.params().tobytes()
    assert a.agent._core.rng_json() == b.agent._core.rng_json()
    # and the seed matters: another seed gives other rooms, weights and exploration
    c = onlineq.train(cfg.model_copy(update={"seed": 12}))
    assert _fingerprint(c) != _fingerprint(a)
    assert a.agent._core.params().tobytes() != c.agent._core.params().tobytes()


_CHILD = """
import random, sys, hashlib, numpy as np
random.seed(987654321)
np.random.seed(4242)
np.random.default_rng().random(10)
import onlineq
sys.path.insert(0, {here!r})
from test_determinism import _cfg, _fingerprint
print(_fingerprint(onlineq.train(_cfg(rule={rule!r}, mode={mode!r}))))
"""


@pytest.mark.parametrize(("rule", "mode"), [("mcql", "online"), ("qlambda", "replay")])
def test_same_bits_in_a_fresh_process_whatever_the_global_random_state(
    rule: str, mode: str
) -> None:
    """A run depends on its config only: not on the process, the hash seed, or global RNGs."""
    here = str(Path(__file__).parent)
    random.seed(1)
    np.random.seed(2)
    local = _fingerprint(onlineq.train(_cfg(rule=rule, mode=mode)))
    for hashseed in ("0", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": hashseed}
        out = subprocess.run(
            [sys.executable, "-c", _CHILD.format(here=here, rule=rule, mode=mode)],
            capture_output=True,
            text=True,
            env=env,
            check=True,
            timeout=120,
        )
        assert out.stdout.strip() == local


# ---- Gymnasium's reset(seed=) is the trainer's room sequence --------------------------------


def _train_through_gymnasium(cfg: onlineq.TrainConfig) -> tuple[dict[str, np.ndarray], Any]:
    """`onlineq.train`'s loop (Fig. 1/2 around run_trial), written against the public API:
    the Gymnasium env for the world, `onlineq.Agent` for the learner."""
    env = gym.make("onlineq/RobotNav-v0", world=cfg.world, seeding="streams").unwrapped
    agent = onlineq.Agent.from_config(cfg)  # the agent `train` starts from
    log: dict[str, list[Any]] = {k: [] for k in LOG_FIELDS}
    for k in range(cfg.trials):
        t = cfg.temperature(k)
        obs, _ = env.reset(seed=cfg.seed) if k == 0 else env.reset()
        before = agent.updates
        a = agent.begin(obs, temperature=t)
        while True:
            obs, r, term, trunc, info = env.step(a)
            if term or trunc:
                if trunc and cfg.bootstrap_timeout:
                    agent.end(r, bootstrap_obs=obs, temperature=t)
                else:
                    agent.end(r)
                break
            a = agent.step(0.0, obs, temperature=t)
        log["payoff"].append(r)
        log["outcome"].append(int(info["outcome"]))
        log["steps"].append(info["steps"])
        log["updates"].append(agent.updates - before)
        log["temperature"].append(t)
    return {k: np.asarray(v) for k, v in log.items()}, agent


@pytest.mark.parametrize(
    "kw",
    [
        {"rule": "mcql", "mode": "online"},
        {"rule": "qlambda", "mode": "online", "architecture": "shared"},
        {"rule": "standard", "mode": "replay", "bootstrap_timeout": True},
        {
            "rule": "mcql",
            "mode": "online",
            "world": {"max_steps": 25, "obstacles": {"kind": "circles"}},
        },
    ],
)
def test_gymnasium_reset_seed_replays_the_trainer_bit_for_bit(kw: dict[str, Any]) -> None:
    """reset(seed=s) then plain resets give exactly the rooms `train` uses for seed s: driving the
    same learner through the env reproduces `train`'s per-trial log and final weights."""
    cfg = _cfg(**kw)
    res = onlineq.train(cfg)
    log, agent = _train_through_gymnasium(cfg)
    assert len(set(res.outcome.tolist())) >= 2, "too few outcomes for a meaningful comparison"
    np.testing.assert_array_equal(log["outcome"], res.outcome)
    np.testing.assert_array_equal(log["steps"], res.steps)
    np.testing.assert_array_equal(log["updates"], res.updates)
    assert log["payoff"].tobytes() == res.payoff.tobytes()
    assert log["temperature"].tobytes() == res.temperature.tobytes()
    assert agent._core.params().tobytes() == res.agent._core.params().tobytes()
    # a different reset seed is a different room sequence (the comparison can fail)
    other, _ = _train_through_gymnasium(cfg.model_copy(update={"seed": cfg.seed + 1}))
    assert not np.array_equal(other["steps"], res.steps) or not np.array_equal(
        other["payoff"], res.payoff
    )


# ---- the documented derivation (crates/onlineq-core/src/rng.rs), re-implemented --------------

M64 = (1 << 64) - 1


def _splitmix64(state: int) -> tuple[int, int]:
    state = (state + 0x9E3779B97F4A7C15) & M64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return state, z ^ (z >> 31)


def _fnv1a(name: str) -> int:
    h = 0xCBF29CE484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001B3) & M64
    return h


def _stream_seed(seed: int, name: str) -> int:
    return _splitmix64(seed ^ _fnv1a(name))[1]


def _index_seed(seed: int, index: int) -> int:
    return _splitmix64((seed + index * 0xD1B54A32D192ED03) & M64)[1]


class _Xoshiro:
    """xoshiro256++ seeded by four SplitMix64 outputs, as documented in rng.rs."""

    def __init__(self, seed: int) -> None:
        self.s = []
        for _ in range(4):
            seed, out = _splitmix64(seed)
            self.s.append(out)

    @staticmethod
    def _rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & M64

    def next_u64(self) -> int:
        s = self.s
        result = (self._rotl((s[0] + s[3]) & M64, 23) + s[0]) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result

    def uniform(self) -> float:
        return (self.next_u64() >> 11) * (1.0 / (1 << 53))

    def range(self, lo: float, hi: float) -> float:
        return lo + (hi - lo) * self.uniform()


@pytest.mark.parametrize("seed", [0, 1, 2**63 + 5, 2**64 - 1])
def test_every_stream_follows_the_documented_derivation(seed: int) -> None:
    """Weights, exploration and rooms are exactly the rng.rs streams of the run seed."""
    # "weights": one U(-r, r) per parameter, in flat order
    agent = onlineq.Agent(seed=seed, init_range=0.3, n_hidden=2)
    rng = _Xoshiro(_stream_seed(seed, "weights"))
    expect = np.array([rng.range(-0.3, 0.3) for _ in range(agent._core.params().size)])
    assert agent._core.params().tobytes() == expect.tobytes()
    # "exploration": the generator's state
    assert json.loads(agent._core.rng_json())["s"] == _Xoshiro(_stream_seed(seed, "exploration")).s
    # "rooms": room k from derive_index(derive_seed(seed, "rooms"), k); with no obstacles and no
    # start-goal distance the draws are count, goal x, y, start x, y, heading
    world = onlineq.WorldConfig(
        min_start_goal=0.0, obstacles={"kind": "circles", "count_min": 0, "count_max": 0}
    )
    L, g, r = world.room_size, world.goal_radius, world.robot_radius
    env = gym.make("onlineq/RobotNav-v0", world=world, seeding="streams").unwrapped
    env.reset(seed=seed)
    for k in range(3):
        room = json.loads(_core.generate_room(world.to_core_json(), seed, k))
        rng = _Xoshiro(_index_seed(_stream_seed(seed, "rooms"), k))
        rng.next_u64()  # the obstacle count
        goal = [rng.range(g, L - g), rng.range(g, L - g)]
        start = [rng.range(r, L - r), rng.range(r, L - r)]
        heading = rng.range(0.0, 2 * math.pi)
        assert room["goal"] == goal
        assert [room["start"]["x"], room["start"]["y"], room["start"]["heading"]] == [
            *start,
            heading,
        ]
        assert env.room == room  # and the env's reset(seed=) sequence is that stream
        env.reset()


def test_run_seeds_of_a_sweep_follow_the_documented_derivation() -> None:
    """Run seed = first 63 bits of BLAKE2b-64 of the canonical JSON (sweep.py's docstring)."""
    cell = {"mode": "online", "rule": "mcql", "eta": 2.0, "lam": 0.25}
    text = json.dumps(
        {"base_seed": 7, "cell": cell, "replicate": 3}, sort_keys=True, separators=(",", ":")
    )
    expect = int.from_bytes(hashlib.blake2b(text.encode(), digest_size=8).digest(), "big") >> 1
    assert sweep_seed(7, cell, 3) == expect


# ---- no global or time-based seeding anywhere --------------------------------------------------

_PY_FORBIDDEN = [
    (r"\bnp\.random\.seed\(|\bnumpy\.random\.seed\(", "global NumPy seeding"),
    (
        r"\bnp\.random\.(rand|randn|randint|random|choice|shuffle|permutation|uniform|normal)\(",
        "the global NumPy generator",
    ),
    (r"\bRandomState\(", "a legacy NumPy RandomState"),
    (r"\bdefault_rng\(\s*\)", "an unseeded (OS-entropy) NumPy generator"),
    (r"^\s*(import random\b|from random import)", "the stdlib global random module"),
    (r"\brandom\.seed\(", "global stdlib seeding"),
    (r"\b(secrets\.|os\.urandom|SystemRandom)", "OS entropy"),
    (r"seed.*\btime\.|\btime\..*seed", "a time-based seed"),
]
_RS_FORBIDDEN = [
    (r"\bthread_rng\b|\brand::|\bgetrandom\b|\bfrom_entropy\b|\bOsRng\b", "OS/global randomness"),
    (r"\bSystemTime\b|\bUNIX_EPOCH\b", "wall-clock time"),
    (r"\bHashMap\b|\bHashSet\b|\bRandomState\b", "randomly seeded hashing (iteration order)"),
    (r"\bInstant::now\b", "timing (allowed only in the benchmark modules)"),
]
_RS_ALLOWED = {("Instant::now", "bench.rs")}


def _hits(files: list[Path], rules: list[tuple[str, str]], allowed: set[tuple[str, str]]) -> list:
    found = []
    for f in files:
        for n, line in enumerate(f.read_text("utf-8").splitlines(), 1):
            code = line.split("#", 1)[0] if f.suffix == ".py" else line.split("//", 1)[0]
            for pattern, why in rules:
                m = re.search(pattern, code)
                if m and not any(tok in code and f.name == name for tok, name in allowed):
                    where = f.relative_to(REPO) if f.is_relative_to(REPO) else f
                    found.append(f"{where}:{n}: {why}: {line.strip()}")
    return found


def test_no_global_or_time_based_seeding_in_the_sources(tmp_path: Path) -> None:
    py = sorted((REPO / "python" / "onlineq").rglob("*.py"))
    rs = sorted(
        p
        for c in ("onlineq-core", "onlineq-py")
        for p in (REPO / "crates" / c / "src").rglob("*.rs")
    )
    assert len(py) > 10 and len(rs) > 10
    hits = _hits(py, _PY_FORBIDDEN, set()) + _hits(rs, _RS_FORBIDDEN, _RS_ALLOWED)
    assert not hits, "\n".join(hits)
    # the scan is live: it does find a planted offender
    planted = tmp_path / "planted.py"
    planted.write_text("import numpy as np\nnp.random.seed(int(time.time()))\n")
    whys = {h.split(": ")[1] for h in _hits([planted], _PY_FORBIDDEN, set())}
    assert {"global NumPy seeding", "a time-based seed"} <= whys
    planted_rs = tmp_path / "planted.rs"
    planted_rs.write_text("let mut r = rand::thread_rng(); // seeded from the OS\n")
    assert len(_hits([planted_rs], _RS_FORBIDDEN, _RS_ALLOWED)) == 1


def test_no_random_number_crate_is_compiled_into_the_library() -> None:
    """Neither the core nor the extension links a random-number crate, even transitively (dev
    dependencies such as proptest's `rand` are not part of the library)."""
    import shutil

    if shutil.which("cargo") is None:
        pytest.skip("cargo not on PATH")
    rngs = {"rand", "rand_core", "rand_chacha", "getrandom", "fastrand", "oorandom"}
    for crate in ("onlineq-core", "onlineq-py"):
        out = subprocess.run(
            ["cargo", "tree", "--offline", "-p", crate, "-e", "normal", "--prefix", "none"],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=120,
        )
        if out.returncode != 0:
            pytest.skip(f"cargo tree failed: {out.stderr.strip()[:200]}")
        names = {line.split()[0] for line in out.stdout.splitlines() if line.strip()}
        assert crate in names and "serde" in names  # the listing is real
        assert not names & rngs, f"{crate} links {sorted(names & rngs)}"
