//! Benchmarks of the robot world: one step with sensing and coding, the coding alone, one ray
//! cast, one room generation (paper world, §5.1–5.2); a room whose obstacles may not overlap; one
//! step of the continuing world (§7).

use criterion::{criterion_group, criterion_main, Criterion};
use onlineq_core::rng::Rng;
use onlineq_core::world::{
    cast_ray, generate_room, ContinuingConfig, ContinuingWorld, Outcome, RoomSequence, World,
    WorldConfig,
};
use std::hint::black_box;

/// `World::step` + `World::observe` with a fixed pseudo-random action stream (`p_straight`: the
/// chance of "straight + move", else a uniform action), starting a new room (pre-generated, so
/// generation is not timed) whenever a trial ends.
fn bench_steps(c: &mut Criterion, name: &str, p_straight: f64) {
    let cfg = WorldConfig::paper();
    let seq = RoomSequence::new(1);
    let rooms: Vec<_> = (0..64).map(|k| seq.room(&cfg, k).unwrap()).collect();
    let mut world = World::new(cfg.clone(), rooms[0].clone()).unwrap();
    let mut inputs = vec![0.0; cfg.n_inputs()];
    let mut rng = Rng::from_seed(7);
    let mut next_room = 1;
    c.bench_function(name, |b| {
        b.iter(|| {
            let a = if rng.uniform() < p_straight {
                1
            } else {
                (rng.next_u64() % 6) as usize
            };
            let r = world.step(black_box(a)).unwrap();
            world.observe(&mut inputs);
            black_box(&inputs);
            if r.outcome != Outcome::Running {
                // Cloning a stored room is the only allocation, once per trial.
                world.reset(rooms[next_room % rooms.len()].clone());
                next_room += 1;
            }
        })
    });
}

/// Mostly forward moves so trials last a while, as a learning robot's do.
fn step_sense_code(c: &mut Criterion) {
    bench_steps(c, "world/step+observe", 0.8);
}

/// Uniform random actions (as `onlineq bench` uses): two thirds of the steps turn, so the ray
/// directions must be recomputed.
fn step_sense_code_uniform(c: &mut Criterion) {
    bench_steps(c, "world/step+observe/uniform", 0.0);
}

/// The coding alone: `World::observe` (26 sigmoidal units of the 7 readings) at a fixed pose.
fn observe(c: &mut Criterion) {
    let cfg = WorldConfig::paper();
    let world = World::new(cfg.clone(), RoomSequence::new(1).room(&cfg, 0).unwrap()).unwrap();
    let mut inputs = vec![0.0; cfg.n_inputs()];
    c.bench_function("world/observe", |b| {
        b.iter(|| {
            black_box(&world).observe(&mut inputs);
            black_box(&inputs);
        })
    });
}

fn ray_cast(c: &mut Criterion) {
    let cfg = WorldConfig::paper();
    let room = RoomSequence::new(1).room(&cfg, 0).unwrap();
    let o = [room.start.x, room.start.y];
    let max_range = cfg.effective_max_range();
    let mut angle = 0.0f64;
    c.bench_function("world/cast_ray", |b| {
        b.iter(|| {
            angle += 0.1;
            black_box(cast_ray(&room, black_box(o), angle, max_range))
        })
    });
}

fn room_generation(c: &mut Criterion) {
    let cfg = WorldConfig::paper();
    let mut rng = Rng::from_seed(3);
    c.bench_function("world/generate_room", |b| {
        b.iter(|| black_box(generate_room(&cfg, &mut rng).unwrap()))
    });
}

/// Generation when obstacles may overlap neither each other nor the walls (redraws).
fn room_generation_apart(c: &mut Criterion) {
    let mut cfg = WorldConfig::paper();
    cfg.obstacles = cfg.obstacles.with_overlap(false, false);
    let mut rng = Rng::from_seed(3);
    c.bench_function("world/generate_room/apart", |b| {
        b.iter(|| black_box(generate_room(&cfg, &mut rng).unwrap()))
    });
}

/// One continuing step with observation, mostly forward moves (events and new rooms included).
fn continuing_step(c: &mut Criterion) {
    let cfg = WorldConfig::paper();
    let mut world = ContinuingWorld::new(cfg.clone(), ContinuingConfig::default(), 1).unwrap();
    let mut inputs = vec![0.0; cfg.n_inputs()];
    let mut rng = Rng::from_seed(7);
    c.bench_function("world/continuing_step+observe", |b| {
        b.iter(|| {
            let a = if rng.uniform() < 0.8 {
                1
            } else {
                (rng.next_u64() % 6) as usize
            };
            black_box(world.step(black_box(a)).unwrap());
            world.observe(&mut inputs);
            black_box(&inputs);
        })
    });
}

criterion_group!(
    benches,
    step_sense_code,
    step_sense_code_uniform,
    observe,
    ray_cast,
    room_generation,
    room_generation_apart,
    continuing_step
);
criterion_main!(benches);
