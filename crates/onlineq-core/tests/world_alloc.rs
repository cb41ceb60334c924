//! The world's hot path allocates nothing: `World::step`, `observe` and `sense` never, and
//! `World::reset` not once the per-room buffers (edges, bounding discs, the per-pose candidate
//! list, the lazily built capsule sides) have grown to the rooms' size. The cos/sin cache and the
//! coding tables are allocated in `World::new` only.
//!
//! The counting global allocator of `counting_alloc` (this test binary only) records the
//! allocations made by this thread.
mod counting_alloc;

use counting_alloc::allocations;
use onlineq_core::rng::Rng;
use onlineq_core::world::{ObstacleConfig, Outcome, Room, RoomSequence, World, WorldConfig};

/// Trials with random actions in `rooms`, one `World` reset from room to room.
fn run(world: &mut World, rooms: Vec<Room>, rng: &mut Rng, raw: &mut [f64], obs: &mut [f64]) {
    for room in rooms {
        world.reset(room);
        loop {
            world.sense(raw);
            world.observe(obs);
            let r = world.step((rng.next_u64() % 6) as usize).unwrap();
            if r.outcome != Outcome::Running {
                break;
            }
        }
    }
}

#[test]
fn step_observe_sense_and_reset_do_not_allocate() {
    let dense = WorldConfig {
        obstacles: ObstacleConfig::polygons(10, 20, 10, 0.3, 1.2),
        ..WorldConfig::paper()
    };
    let point = WorldConfig {
        robot_radius: 0.0,
        ..WorldConfig::paper()
    };
    for cfg in [
        WorldConfig::paper(),
        WorldConfig::circle_world(),
        dense,
        point,
    ] {
        let seq = RoomSequence::new(5);
        let rooms: Vec<Room> = (0..60).map(|k| seq.room(&cfg, k).unwrap()).collect();
        let (warm, counted) = (rooms.clone(), rooms.clone());
        let mut world = World::new(cfg.clone(), rooms[0].clone()).unwrap();
        let (mut raw, mut obs) = (vec![0.0; cfg.n_raw()], vec![0.0; cfg.n_inputs()]);
        let mut rng = Rng::from_seed(3);
        run(&mut world, warm, &mut rng, &mut raw, &mut obs);
        let before = allocations();
        run(&mut world, counted, &mut rng, &mut raw, &mut obs);
        assert_eq!(allocations() - before, 0, "{:?}", cfg.obstacles);
    }
}
