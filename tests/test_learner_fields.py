"""The learner's fields are stated once, in the core (`AGENT_FIELDS`, `learn/config.rs`), and
every Python form of them is built from that table: `LearnerConfig`, `TrainConfig`, `Agent(...)`,
`Agent.config`, the command line's options and the docs' table. Likewise the column logs
(`_core.*_LOG_COLUMNS`), the limits, the world presets and the linear schedule."""

from __future__ import annotations

import ast
import inspect
import json
import re
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

import onlineq
from onlineq import _core, config
from onlineq.continuing import ContinuingResult
from onlineq.training import EvalResult, TrainResult, TrialBatch

ROOT = Path(__file__).parents[1]
FIELDS = config.LEARNER_FIELDS
TRAIN_FIELDS = [f["name"] for f in FIELDS if f["train"]]

HISTORICAL_ORDER = [
    "rule",
    "mode",
    "architecture",
    "eta",
    "lam",
    "gamma",
    "n_hidden",
    "init_range",
    "output",
    "bias",
    "momentum",
    "step_size",
    "kappa",
    "prev_q",
    "replay_targets",
    "replay_updates",  # issue 30: stored configs without it validate to its default
    "replay_passes",
    "trials",
    "seed",
    "t_start",
    "t_end",
    "t_trials",
    "exploration",
    "epsilon_start",
    "epsilon_end",
    "epsilon_trials",
    "bootstrap_timeout",
    "world",
]
"""`TrainConfig`'s keys as every stored config, run id and manifest has them: kept byte for byte."""


def test_the_core_table_lists_every_field_of_the_cores_agent_config_once() -> None:
    core = json.loads(_core.Agent("{}", 0).config_json())
    assert [f["name"] for f in FIELDS] == list(core)
    assert {f["name"]: f["default"] for f in FIELDS} == core
    assert [f["name"] for f in FIELDS if not f["train"]] == ["n_inputs", "n_actions"]


def test_learner_config_and_train_config_are_built_from_the_table() -> None:
    assert list(onlineq.LearnerConfig.model_fields) == TRAIN_FIELDS
    assert list(onlineq.TrainConfig.model_fields) == HISTORICAL_ORDER
    for f in FIELDS:
        if not f["train"]:
            continue
        model = onlineq.TrainConfig.model_fields[f["name"]]
        assert model.default == f["default"] and model.description == f["help"], f["name"]
        bounds = {
            type(m).__name__.lower(): getattr(m, type(m).__name__.lower()) for m in model.metadata
        }
        for end, (inc, exc) in (("min", ("ge", "gt")), ("max", ("le", "lt"))):
            if f[end] is None:
                assert inc not in bounds and exc not in bounds, f["name"]
            else:
                assert bounds[inc if f[f"{end}_inclusive"] else exc] == f[end], f["name"]
    c = onlineq.TrainConfig(eta=2.0, kappa=3.0, mode="Replay", momentum=0.5)
    assert isinstance(c, onlineq.LearnerConfig)
    assert list(json.loads(c.to_core_json())) == HISTORICAL_ORDER
    assert c.learner_options() == {n: getattr(c, n) for n in TRAIN_FIELDS}


@pytest.mark.parametrize(
    "kw",
    [{"eta": 2e6}, {"kappa": 1e13}, {"n_hidden": 4097}, {"init_range": 101.0}, {"lam": 1.5}],
)
def test_the_tables_limits_hold_in_python_and_in_the_core_alike(kw: dict[str, float]) -> None:
    (name,) = kw
    with pytest.raises(ValidationError, match=name):
        onlineq.TrainConfig(**kw)
    with pytest.raises(ValueError, match=f"agent.{name}"):
        onlineq.Agent(**kw)
    at_limit = {n: v for n, v in [("eta", 1e6), ("kappa", 1e12), ("n_hidden", 4096)] if n == name}
    if at_limit:
        onlineq.TrainConfig(**at_limit, trials=1)
        onlineq.Agent(**at_limit)


def test_the_cross_field_rules_are_the_cores_words() -> None:
    with pytest.raises(ValueError) as core:
        _core.check_agent_config(json.dumps({"momentum": 0.5}))
    with pytest.raises(ValidationError) as py:
        onlineq.TrainConfig(momentum=0.5)
    reason = str(core.value).split(": ", 2)[-1]  # "invalid config: agent.momentum = 0.5: ..."
    assert "must be 0 on-line" in reason and reason in str(py.value)
    # the network's size is checked with the world's inputs, not the paper's 26
    wide = {
        "ray_angles_deg": [float(a) for a in range(-90, 90)],
        "coding": {"range_centres": [0.5 * (k + 1) for k in range(40)]},
    }
    with pytest.raises(ValidationError, match="n_hidden = 4096: network too large"):
        onlineq.TrainConfig(n_hidden=4096, world=wide)
    onlineq.TrainConfig(n_hidden=4096)


def test_agent_takes_every_field_of_the_table_with_its_default() -> None:
    sig = inspect.signature(onlineq.Agent)
    names = list(sig.parameters)
    assert names[:11] == [
        "rule", "mode", "eta", "lam", "gamma", "n_inputs", "n_actions", "n_hidden",
        "architecture", "init_range", "seed",
    ]  # fmt: skip
    assert sorted(names) == sorted([f["name"] for f in FIELDS] + ["seed"])
    for f in FIELDS:
        assert sig.parameters[f["name"]].default == f["default"], f["name"]
    assert onlineq.Agent().config == {f["name"]: f["default"] for f in FIELDS}
    assert onlineq.Agent("qlambda", "replay", 2.0).config["eta"] == 2.0  # positions as ever
    with pytest.raises(TypeError, match="kapa"):
        onlineq.Agent(kapa=2.0)
    with pytest.raises(TypeError):
        onlineq.Agent("mcql", "online", 1.0, 0.5, 0.99, 26, 6, 3, "separate", 0.1, 0, "sigmoid")
    cfg = onlineq.TrainConfig(mode="replay", momentum=0.25, kappa=5.0, seed=9)
    a = onlineq.Agent.from_config(cfg)
    assert {k: a.config[k] for k in TRAIN_FIELDS} == cfg.learner_options()
    assert list(onlineq.agent.AgentConfigDict.__annotations__) == [f["name"] for f in FIELDS]
    for f in FIELDS:
        assert f["name"] in (onlineq.Agent.__doc__ or ""), f["name"]


def _values(f: dict) -> str:
    if f["type"] == "choice":
        return " \\| ".join(f"`{c!r}`".replace("'", '"') for c in f["choices"])
    if f["type"] == "bool":
        return "`true` \\| `false`"
    lo = ("[" if f["min_inclusive"] else "(") + f"{f['min']:g}"
    if f["max"] is None:
        return f"{lo}, ∞)"
    return f"{lo}, {f['max']:g}" + ("]" if f["max_inclusive"] else ")")


def _default(f: dict) -> str:
    d = f["default"]
    return f'`"{d}"`' if isinstance(d, str) else f"`{json.dumps(d)}`"


def expected_docs_table() -> list[str]:
    """The docs' table of the learner's fields, one row per field of the core's table."""
    rows = ["| field | values | default | help |", "|---|---|---|---|"]
    for f in FIELDS:
        run = "" if f["train"] else " (not a `TrainConfig` field: the world's)"
        rows.append(f"| `{f['name']}` | {_values(f)} | {_default(f)} | {f['help']}{run} |")
    return rows


def test_the_docs_table_of_the_learners_fields_is_the_cores() -> None:
    text = (ROOT / "docs" / "algorithms.md").read_text("utf-8")
    block = re.search(r"<!-- learner-fields -->\n(.*?)\n<!-- /learner-fields -->", text, re.S)
    assert block, "docs/algorithms.md: the <!-- learner-fields --> table is missing"
    expected = expected_docs_table()
    assert block.group(1).splitlines() == expected, "\n".join(["expected:", *expected])


def test_the_command_line_offers_every_field_a_run_takes() -> None:
    from onlineq.cli.options import RENAMES, field_options

    made = {o.path[-1]: o for o, _, _ in field_options(onlineq.TrainConfig)}
    for name in TRAIN_FIELDS:
        assert f"--{RENAMES.get(name, name).replace('_', '-')}" in made[name].flags, name


# --- the column logs --------------------------------------------------------------------------
def _stub_typed_dicts() -> dict[str, list[tuple[str, str]]]:
    tree = ast.parse((ROOT / "python" / "onlineq" / "_core.pyi").read_text("utf-8"))
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name.startswith("_"):
            out[node.name] = [
                (s.target.id, ast.unparse(s.annotation))
                for s in node.body
                if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name)
            ]
    return out


_STUB_DTYPE = {"_F64": "float64", "_U8": "uint8", "_U32": "uint32"}


def _dtype_of(annotation: str) -> str:
    m = re.fullmatch(r"npt\.NDArray\[np\.(\w+)\]", annotation)
    return m.group(1) if m else _STUB_DTYPE.get(annotation, annotation)


@pytest.mark.parametrize(
    ("columns", "typed_dict"),
    [
        (_core.TRIAL_LOG_COLUMNS, "_TrialBatch"),
        (_core.TRIAL_LOG_COLUMNS, "_TrainOutput"),
        (_core.EVAL_LOG_COLUMNS, "_EvalOutput"),
        (_core.WINDOW_LOG_COLUMNS, "_Windows"),
    ],
)
def test_the_stub_types_each_column_the_core_lists(columns, typed_dict) -> None:
    stub = [(n, _dtype_of(a)) for n, a in _stub_typed_dicts()[typed_dict] if n != "start"]
    assert stub[: len(columns)] == list(columns)


@pytest.mark.parametrize(
    ("columns", "cls", "renamed"),
    [
        (_core.TRIAL_LOG_COLUMNS, TrialBatch, {}),
        (_core.TRIAL_LOG_COLUMNS, TrainResult, {}),
        (_core.EVAL_LOG_COLUMNS, EvalResult, {}),
        (_core.WINDOW_LOG_COLUMNS, ContinuingResult, {"steps": "window_steps"}),
    ],
)
def test_the_python_results_hold_each_column_in_the_cores_order(columns, cls, renamed) -> None:
    fields = [f for f in cls.__dataclass_fields__]
    names = [renamed.get(n, n) for n, _ in columns]
    at = [fields.index(n) for n in names]
    assert at == sorted(at) and at == list(range(at[0], at[0] + len(at))), (cls, fields)


def test_a_run_gives_the_columns_the_core_lists_with_their_dtypes() -> None:
    cfg = onlineq.TrainConfig(trials=3, world={"max_steps": 20})
    out = _core.train(cfg.to_core_json())
    for name, dtype in _core.TRIAL_LOG_COLUMNS:
        assert out[name].dtype == np.dtype(dtype) and len(out[name]) == 3, name
    assert ("trial", *(n for n, _ in _core.TRIAL_LOG_COLUMNS)) == onlineq.metrics.CSV_COLUMNS


# --- limits, presets, schedule ----------------------------------------------------------------
def test_limits_and_presets_are_the_cores() -> None:
    limits = json.loads(_core.limits_json())
    for name in ("MAX_PARAMS", "MAX_TRIALS", "MAX_TEMPERATURE", "MAX_ROOM_DRAWS", "MAX_OBSTACLES"):
        assert getattr(config, name) == limits[name], name
    for name in _core.world_preset_names():
        assert onlineq.WorldConfig.preset(name).model_dump(mode="json") == json.loads(
            _core.world_preset(name)
        )
    v01, paper = json.loads(_core.world_preset("v0.1")), json.loads(_core.world_preset("paper"))
    assert v01 == config.V0_1_WORLD
    changed = {k for k in paper if paper[k] != v01[k]}
    assert set(config.PAPER_CHANGES) == changed and changed  # the paper's world is not v0.1's
    from onlineq.reference import world as ref_world

    assert v01 == ref_world.DEFAULT_CONFIG


def test_one_linear_schedule() -> None:
    from onlineq.tasks import linear_schedule

    cfg = onlineq.TrainConfig(t_start=0.3, t_end=0.05, t_trials=7, epsilon_trials=0)
    f = linear_schedule(0.3, 0.05, 7)
    for k in range(10):
        assert cfg.temperature(k) == f(k) == _core.linear_schedule(0.3, 0.05, 7, k)
    assert [f(k) for k in (0, 7, 100)] == [0.3, 0.05, 0.05]
    assert cfg.epsilon(0) == cfg.epsilon_end  # no schedule: the end value at once
    assert f(1) == 0.3 + (0.05 - 0.3) * 1 / 7  # §5.2's straight line, to the bit
