"""Custom worlds: the circle world of Fig. 7 and a denser room of your own, trained and tested.

A world is a `WorldConfig` (docs/world.md): a named preset (`onlineq.world_from("circle")`) or
any of its fields changed. This example builds two:

- **the circle world** (Fig. 7, right): the preset ``"circle"``, a room 2.5 times larger with
  10-20 circular obstacles, the robot, sensors and payoffs of the paper's world;
- **a denser room**: the paper's room with 8-12 polygonal obstacles instead of 3-5.

It trains one on-line MCQ-L robot in the paper's world (η = 2, λ = 0.25: Table 3's) and one in
the denser room, tests both greedily on new rooms of each world (the circle world is the paper's
test of generalisation: a robot trained among polygons meets circles), and can draw a few rooms
of each world to PNGs.

    python examples/custom_world.py                          # 20,000 trials each, 200 test rooms
    python examples/custom_world.py --trials 2000 --png out/ # + out/rooms_<world>.png

Prints one line per (trained in, tested in) pair: mean greedy payoff and the outcome counts.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import onlineq


def dense_room(count_min: int = 8, count_max: int = 12) -> onlineq.WorldConfig:
    """The paper's world with `count_min`-`count_max` polygonal obstacles per room (3-5 in the
    paper's, §5.1); every other field (room size, robot, sensors, payoffs) unchanged."""
    paper = onlineq.world_from("paper")
    obstacles = onlineq.PolygonsConfig(
        **{**paper.obstacles.model_dump(), "count_min": count_min, "count_max": count_max}
    )
    return paper.model_copy(update={"obstacles": obstacles})


def worlds() -> dict[str, onlineq.WorldConfig]:
    """The three worlds of this example by name: the paper's, the circle world, the denser room."""
    return {"paper": onlineq.world_from("paper"), "circle": onlineq.world_from("circle"),
            "dense": dense_room()}  # fmt: skip


def run(trials: int, rooms: int, seed: int = 0) -> dict[tuple[str, str], onlineq.EvalResult]:
    """Trains MCQ-L for `trials` trials in the paper's world and in the denser room, and tests
    each greedily on `rooms` new rooms of every world: {(trained in, tested in): EvalResult}."""
    ws = worlds()
    results = {}
    for trained_in in ("paper", "dense"):
        cfg = onlineq.TrainConfig(eta=2.0, lam=0.25, trials=trials, seed=seed, world=ws[trained_in])
        agent = onlineq.train(cfg).agent
        for tested_in, w in ws.items():
            results[trained_in, tested_in] = onlineq.evaluate(
                agent, rooms=rooms, world=w, seed=seed + 1
            )
    return results


def draw_rooms(out: Path, n: int = 3, seed: int = 0) -> list[Path]:
    """`n` rooms of each world, with the robot's rays, as `out`/rooms_<world>.png."""
    from onlineq.plots import rooms_figure, save

    out.mkdir(parents=True, exist_ok=True)
    return [
        save(rooms_figure(n=n, seed=seed, world=w, cols=n), out / f"rooms_{name}.png")
        for name, w in worlds().items()
    ]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--trials", type=int, default=20_000, help="training trials per robot")
    p.add_argument("--rooms", type=int, default=200, help="test rooms per world")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--png", type=Path, default=None, help="directory for pictures of the rooms")
    args = p.parse_args(argv)
    for (trained_in, tested_in), ev in run(args.trials, args.rooms, args.seed).items():
        print(
            f"trained in {trained_in:5s}, tested in {tested_in:6s}: mean payoff "
            f"{ev.mean_payoff:.3f}  goal {ev.goal}, crash {ev.crash}, timeout {ev.timeout}"
        )
    if args.png is not None:
        for path in draw_rooms(args.png, seed=args.seed):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
