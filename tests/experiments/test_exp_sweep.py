"""Sweep configs: expansion, run ids, seed derivation, and validation before anything runs."""

from __future__ import annotations

import json

import pytest
from exp_helpers import tiny
from hypothesis import given, settings
from hypothesis import strategies as hs
from pydantic import ValidationError

from onlineq.config import CIRCLE_ROOM_SCALE, TrainConfig, world_from
from onlineq.experiments import EXPERIMENTS
from onlineq.experiments.analysis.grids import PAPER_ETAS, PAPER_LAMS, RULES
from onlineq.experiments.sweeps.spec import SweepConfig, derive_seed, make_run_id


def _grid(**grid: list) -> SweepConfig:
    return SweepConfig(base=tiny(), grid=grid)


def test_grid_expands_in_order_with_readable_ids() -> None:
    cfg = SweepConfig(base=tiny(), grid={"rule": ["mcql", "standard"], "eta": [1, 2.5]}, seeds=2)
    runs = cfg.expand()
    assert [r.run_id for r in runs] == [
        "mcql-eta1-s0",
        "mcql-eta1-s1",
        "mcql-eta2.5-s0",
        "mcql-eta2.5-s1",
        "standard-eta1-s0",
        "standard-eta1-s1",
        "standard-eta2.5-s0",
        "standard-eta2.5-s1",
    ]
    assert [(r.config.rule, r.config.eta, r.replicate) for r in runs[:3]] == [
        ("mcql", 1.0, 0),
        ("mcql", 1.0, 1),
        ("mcql", 2.5, 0),
    ]
    # everything not in the grid comes from base; each run carries its own derived seed
    assert all(r.config.trials == 40 and r.config.world.max_steps == 30 for r in runs)
    assert all(r.config.seed == r.seed for r in runs)
    assert len({r.seed for r in runs}) == len(runs)
    assert cfg.expand() == runs


def test_lead_fields_come_first_and_ids_are_path_safe() -> None:
    rid = make_run_id({"eta": 0.1, "mode": "replay", "rule": "qlambda", "world.max_steps": 30}, 3)
    assert rid == "replay-qlambda-eta0.1-max_steps30-s3"
    assert "/" not in make_run_id({"name": "../../etc"}, 0)
    assert make_run_id({"name": "../../etc"}, 0) == "name.._.._etc-s0"


def test_adding_cells_or_replicates_never_changes_existing_runs() -> None:
    small = SweepConfig(base=tiny(), grid={"rule": ["mcql"], "eta": [1.0, 2.0]}, seeds=2)
    big = SweepConfig(
        base=tiny(), grid={"rule": ["standard", "mcql"], "eta": [0.5, 1.0, 2.0, 3.0]}, seeds=3
    )
    by_id = {r.run_id: r for r in big.expand()}
    for r in small.expand():
        assert by_id[r.run_id].seed == r.seed
        assert by_id[r.run_id].config == r.config


def test_seed_depends_on_base_seed_cell_and_replicate_only() -> None:
    cell = {"eta": 2.0, "rule": "mcql"}
    s = derive_seed(0, cell, 0)
    assert derive_seed(0, dict(reversed(cell.items())), 0) == s  # key order irrelevant
    assert derive_seed(1, cell, 0) != s
    assert derive_seed(0, cell, 1) != s
    assert derive_seed(0, {**cell, "eta": 2.5}, 0) != s
    assert 0 <= s < 2**63
    # 2 and 2.0 are the same cell once validated
    a = _grid(eta=[2]).expand()[0]
    b = _grid(eta=[2.0]).expand()[0]
    assert (a.run_id, a.seed) == (b.run_id, b.seed)
    # a different base seed moves every run
    other = SweepConfig(base=tiny(seed=7), grid={"eta": [2.0]}).expand()[0]
    assert other.seed != a.seed


def test_paper_sweep_is_the_union_of_the_experiments_runs() -> None:
    full = SweepConfig(experiments=["all"]).expand()
    assert len(full) == 2 * len(RULES) * len(PAPER_ETAS) * len(PAPER_LAMS) + 1  # + gamma = 1
    ids = [r.run_id for r in full]
    assert len(set(ids)) == len(ids)
    assert "online-mcql-eta2-lam0.25-s0" in ids  # Table 3, shared with Fig. 5
    assert "online-mcql-eta1-lam0.5-gamma1-s0" in ids  # Fig. 8, gamma = 1
    assert all(r.config.trials == 50_000 and r.config.t_trials == 20_000 for r in full)
    quick = SweepConfig(experiments=list(EXPERIMENTS), quick=True).expand()
    assert len(quick) == 2 * 3 * 9 + 3  # grids + Table 3 robot + two Fig. 8 robots
    assert all(r.config.trials == 300 and r.config.t_trials == 120 for r in quick)
    # a single experiment gets only its runs, with the same ids and seeds as in the union
    t3 = SweepConfig(experiments=["table_3"]).expand()
    assert [(r.run_id, r.seed) for r in t3] == [
        (r.run_id, r.seed) for r in full if r.run_id == "online-mcql-eta2-lam0.25-s0"
    ]


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"experiments": ["figure_9"]}, "unknown experiment 'figure_9'"),
        ({"experiments": []}, "experiments: empty"),
        ({"grid": {}}, "grid: empty"),
        ({"grid": {"eta": []}}, "grid.eta: empty"),
        ({"grid": {"etaa": [1.0]}}, "grid.etaa: unknown field"),
        ({"grid": {"world.max_step": [1]}}, "grid.world.max_step: unknown field"),
        ({"grid": {"seed": [1, 2]}}, "grid.seed: not a grid axis"),
        ({"grid": {"trials": [10, -5]}}, "trials"),
        ({"grid": {"eta": [-1.0]}}, "eta"),
        ({"grid": {"eta": [1.0, 1]}}, "duplicate cell"),
        ({"grid": {"eta": [1.0]}, "experiments": ["table_3"]}, "exactly one"),
        ({}, "exactly one"),
        ({"grid": {"eta": [1.0]}, "quick": True}, "quick"),
        ({"grid": {"eta": [1.0]}, "seeds": 0}, "seeds"),
        ({"grid": {"eta": [1.0]}, "bogus": 1}, "bogus"),
    ],
)
def test_bad_sweeps_are_refused_with_the_field_named(kwargs: dict, needle: str) -> None:
    with pytest.raises(ValidationError) as e:
        SweepConfig(**kwargs)
    assert needle in str(e.value)


def test_negative_trials_in_base_is_refused() -> None:
    with pytest.raises(ValidationError, match="trials"):
        SweepConfig.model_validate({"base": {"trials": -3}, "grid": {"eta": [1.0]}})


def test_config_round_trips_through_json() -> None:
    cfg = SweepConfig(base=tiny(), grid={"rule": ["mcql"], "world.max_steps": [20, 30]}, seeds=2)
    again = SweepConfig.model_validate(json.loads(json.dumps(cfg.canonical())))
    assert again == cfg
    assert [r.config.world.max_steps for r in again.expand()] == [20, 20, 30, 30]


@settings(max_examples=40, deadline=None)
@given(
    etas=hs.lists(hs.floats(0.01, 10, allow_nan=False), min_size=1, max_size=4, unique=True),
    lams=hs.lists(hs.sampled_from([0.0, 0.25, 0.5, 1.0]), min_size=1, max_size=3, unique=True),
    seeds=hs.integers(1, 3),
    base_seed=hs.integers(0, 2**64 - 1),
)
def test_expansion_properties(etas: list, lams: list, seeds: int, base_seed: int) -> None:
    base = TrainConfig(trials=10, seed=base_seed)
    runs = SweepConfig(base=base, grid={"eta": etas, "lam": lams}, seeds=seeds).expand()
    assert len(runs) == len(etas) * len(lams) * seeds
    assert len({r.run_id for r in runs}) == len(runs)
    assert all(0 <= r.seed < 2**63 and r.config.seed == r.seed for r in runs)
    # dropping the last eta keeps every other run as it was
    if len(etas) > 1:
        fewer = SweepConfig(base=base, grid={"eta": etas[:-1], "lam": lams}, seeds=seeds)
        by_id = {r.run_id: r.seed for r in runs}
        assert all(by_id[r.run_id] == r.seed for r in fewer.expand())


def test_explicit_cells_run_in_order_with_the_grid_ids_and_seeds() -> None:
    cells = [{"eta": 2.0, "lam": 0.25}, {"eta": 1.0, "world.robot_radius": 0.05}]
    runs = SweepConfig(base=tiny(), cells=cells, seeds=2).expand()
    assert [r.run_id for r in runs] == [
        "eta2-lam0.25-s0",
        "eta2-lam0.25-s1",
        "eta1-robot_radius0.05-s0",
        "eta1-robot_radius0.05-s1",
    ]
    assert runs[2].config.world.robot_radius == 0.05 and runs[0].config.lam == 0.25
    grid = SweepConfig(base=tiny(), grid={"eta": [2.0], "lam": [0.25]}, seeds=2).expand()
    assert [(r.run_id, r.seed) for r in grid] == [(r.run_id, r.seed) for r in runs[:2]]
    with pytest.raises(ValidationError, match=r"cells\.etaa: unknown field"):
        SweepConfig(base=tiny(), cells=[{"etaa": 1.0}])
    with pytest.raises(ValidationError, match="cells: empty"):
        SweepConfig(base=tiny(), cells=[])
    with pytest.raises(ValidationError, match="exactly one of them"):
        SweepConfig(base=tiny(), cells=cells, grid={"eta": [1.0]})


def test_a_world_preset_changes_every_run_world_but_no_id_or_seed() -> None:
    paper = SweepConfig(experiments=["table_3", "figure_8"]).expand()
    circle = SweepConfig(experiments=["table_3", "figure_8"], world="circle").expand()
    assert [(r.run_id, r.seed) for r in circle] == [(r.run_id, r.seed) for r in paper]
    room = world_from("paper").room_size
    assert {r.config.world.room_size for r in circle} == {CIRCLE_ROOM_SCALE * room}
    assert {r.config.world.room_size for r in paper} == {room}
    with pytest.raises(ValidationError, match="world: world = 'nowhere'"):
        SweepConfig(experiments=["table_3"], world="nowhere")
    with pytest.raises(ValidationError, match="not both"):
        SweepConfig(base=tiny(), experiments=["table_3"], world="circle")


def test_an_experiment_minimum_of_seeds_applies_to_its_cells_only() -> None:
    from onlineq.experiments import REGISTRY
    from onlineq.experiments.sweeps.registry import Runs, experiment

    cell = {"mode": "online", "rule": "mcql", "eta": 2.0, "lam": 0.25}  # Table 3's robot
    extra = {"rule": "standard", "eta": 0.5}
    runs = Runs(full=(cell, extra), quick=(cell, extra), seeds=3)
    try:
        experiment("five_seeds", "T", group="calibration", runs=runs)(lambda store, out: None)
        cfg = SweepConfig(experiments=["figure_8", "five_seeds"])
        ids = [r.run_id for r in cfg.expand()]
        assert ids.count("online-mcql-eta1-lam0.5-s0") == 1 and not any(
            i.startswith("online-mcql-eta1-lam0.5-s1") for i in ids
        )
        assert [i for i in ids if i.startswith("online-mcql-eta2-lam0.25")] == [
            f"online-mcql-eta2-lam0.25-s{k}" for k in range(3)
        ]
        assert [i for i in ids if i.startswith("standard")] == [
            f"standard-eta0.5-s{k}" for k in range(3)
        ]
        # replicate 0 keeps the seed it has in the paper's sweep
        t3 = SweepConfig(experiments=["table_3"]).expand()[0]
        assert next(r for r in cfg.expand() if r.run_id == t3.run_id).seed == t3.seed
        assert len(SweepConfig(experiments=["five_seeds"], seeds=4).expand()) == 8
    finally:
        REGISTRY.pop("five_seeds", None)


def test_a_cell_world_preset_pins_its_runs_and_leads_their_ids() -> None:
    # A study pinned to a named world keeps its world whatever the sweep's world is; its
    # world.<field> keys change that preset, and the preset leads the run id and enters the seed.
    from onlineq.config import world_from

    cell = {"world": "circle", "world.robot_radius": 0.05, "mode": "online", "rule": "mcql"}
    plain = {"mode": "online", "rule": "mcql"}
    runs = SweepConfig(base=tiny(), cells=[cell, plain]).expand()
    pinned, default = runs
    want = world_from("circle").model_copy(update={"robot_radius": 0.05})
    assert pinned.config.world == want
    assert default.config.world == tiny().world
    assert pinned.run_id == "circle-online-mcql-robot_radius0.05-s0"
    assert pinned.cell == cell
    assert pinned.seed == derive_seed(tiny().seed, cell, 0) != default.seed
    # the sweep-level preset does not override the cell's own
    again = SweepConfig(base=TrainConfig(trials=40), cells=[cell], world="paper").expand()[0]
    assert again.config.world == want
    assert again.cell == cell and again.run_id == pinned.run_id


@pytest.mark.parametrize(
    ("world", "needle"),
    [("nope", "world = 'nope'"), ({"room_size": 5.0}, "a world preset name")],
)
def test_a_bad_cell_world_preset_is_refused_with_the_field_named(
    world: object, needle: str
) -> None:
    with pytest.raises(ValidationError, match=needle):
        SweepConfig(base=tiny(), cells=[{"world": world, "mode": "online"}])


def test_nested_world_keys_reach_sub_configs_and_unknown_ones_are_named() -> None:
    cell = {"world.obstacles.count_max": 9, "world.coding.angle_scale_deg": 5.0}
    run = SweepConfig(base=tiny(), cells=[cell]).expand()[0]
    assert run.config.world.obstacles.count_max == 9
    assert run.config.world.coding.angle_scale_deg == 5.0
    assert run.cell == cell
    for bad, needle in [
        ({"world.obstacles.nope": 1}, "unknown field 'nope' of world.obstacles"),
        ({"world.room_size.x": 1}, "'room_size' has no sub-fields"),
        ({"world.nope": 1}, "unknown field 'nope' of world;"),
    ]:
        with pytest.raises(ValidationError, match=needle):
            SweepConfig(base=tiny(), cells=[bad])
