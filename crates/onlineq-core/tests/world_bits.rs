//! The world's bits are frozen: a digest of every generated room, raw reading, coded input, pose,
//! outcome and payoff along random trials in 12,000 rooms of seven configs (version 0.1's world,
//! its circle world, the "odd" config of `tests/test_crosscheck_world.py`, a dense polygon world,
//! an almost point-sized robot, a point robot, the start/goal clearance and no-overlap options),
//! 140,000 `cast_ray` calls, and 120,000 steps of the continuing world (new goals in the same
//! room, relocations, new rooms), compared with digests recorded before the performance work of
//! issue 13.
//!
//! Experiments are computed on this code while it is optimised, so the world's hot path
//! (`World::step`, `sense`, `observe`, `reset`) must give the same bits as before, not merely
//! close values. Every step also checks that the [`World`] agrees bit for bit with the plain
//! specification functions ([`step_pose`], [`sense`], [`code`]) at the same pose.
//!
//! The digests are FNV-1a over the IEEE-754 bits of every value, one per config and per kind of
//! value, so a failure names what changed. They depend on the platform's libm (`sin`, `cos`,
//! `atan2`, `hypot`, `exp`) as every recorded run does. Update them only on purpose, for a
//! documented change of the world's arithmetic: run with `--nocapture` to print the new table.
//!
//! # References
//! §5.1–5.2 (the world whose readings, payoffs and coding are fingerprinted).

use onlineq_core::rng::Rng;
use onlineq_core::world::{
    cast_ray, code, sense, step_pose, ContinuingConfig, ContinuingWorld, Obstacle, ObstacleConfig,
    Outcome, Relocation, RoomSequence, World, WorldConfig,
};

/// Running FNV-1a 64 digest of f64 bits and small integers, with a value count.
#[derive(Clone, Copy)]
struct Digest {
    h: u64,
    n: u64,
}

impl Digest {
    fn new() -> Digest {
        Digest {
            h: 0xCBF2_9CE4_8422_2325,
            n: 0,
        }
    }

    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.h ^= u64::from(b);
            self.h = self.h.wrapping_mul(0x0000_0100_0000_01B3);
        }
        self.n += 1;
    }

    fn f64s(&mut self, vs: &[f64]) {
        for v in vs {
            self.u64(v.to_bits());
        }
    }
}

/// One digest per kind of value.
struct Digests {
    rooms: Digest,
    raw: Digest,
    coded: Digest,
    poses: Digest,
    outcomes: Digest,
    payoffs: Digest,
}

impl Digests {
    fn new() -> Digests {
        Digests {
            rooms: Digest::new(),
            raw: Digest::new(),
            coded: Digest::new(),
            poses: Digest::new(),
            outcomes: Digest::new(),
            payoffs: Digest::new(),
        }
    }

    /// The goal of a continuing world's current trial (it moves within a room).
    fn f64s_goal(&mut self, goal: [f64; 2]) {
        self.rooms.f64s(&goal);
    }

    fn all(&self) -> [(&'static str, Digest); 6] {
        [
            ("rooms", self.rooms),
            ("raw", self.raw),
            ("coded", self.coded),
            ("poses", self.poses),
            ("outcomes", self.outcomes),
            ("payoffs", self.payoffs),
        ]
    }
}

// The worlds are written on version 0.1's (frozen), not on `paper()` (which the calibration of
// issue 10 will change): the digests pin the code, not the default world.

fn odd() -> WorldConfig {
    WorldConfig {
        robot_radius: 0.35,
        move_distance: 0.6,
        turn_deg: 40.0,
        max_steps: 60,
        ray_angles_deg: vec![-90.0, -10.0, 0.0, 45.0],
        max_range: Some(4.0),
        ..WorldConfig::v0_1()
    }
}

fn dense() -> WorldConfig {
    WorldConfig {
        obstacles: ObstacleConfig::polygons(10, 20, 10, 0.3, 1.2),
        ..WorldConfig::v0_1()
    }
}

fn point_robot() -> WorldConfig {
    WorldConfig {
        robot_radius: 1e-4,
        goal_radius: 0.3,
        ..WorldConfig::v0_1()
    }
}

/// A point robot (`robot_radius = 0`: the swept-disc test is a segment test).
fn point_robot_zero() -> WorldConfig {
    WorldConfig {
        robot_radius: 0.0,
        ..point_robot()
    }
}

/// The world options of issue 10: clearances around start and goal, obstacles apart.
fn options() -> WorldConfig {
    WorldConfig {
        start_clearance: 0.3,
        goal_clearance: Some(0.8),
        obstacles: ObstacleConfig::polygons(3, 6, 6, 0.4, 1.2).with_overlap(false, false),
        ..WorldConfig::v0_1()
    }
}

/// The configs: (name, config, rooms, run seed).
fn configs() -> Vec<(&'static str, WorldConfig, u64, u64)> {
    vec![
        ("paper", WorldConfig::v0_1(), 3000, 11),
        (
            "circle",
            WorldConfig::circle_world_of(WorldConfig::v0_1()),
            1500,
            12,
        ),
        ("odd", odd(), 1500, 13),
        ("dense", dense(), 1500, 14),
        ("point", point_robot(), 1500, 15),
        ("point0", point_robot_zero(), 1500, 16),
        ("options", options(), 1500, 17),
    ]
}

fn digest_room(d: &mut Digest, room: &onlineq_core::world::Room) {
    for o in &room.obstacles {
        match o {
            Obstacle::Polygon {
                vertices,
                centre,
                bound_radius,
            } => {
                d.u64(vertices.len() as u64);
                for v in vertices {
                    d.f64s(v);
                }
                d.f64s(centre);
                d.f64s(&[*bound_radius]);
            }
            Obstacle::Circle { centre, radius } => {
                d.f64s(centre);
                d.f64s(&[*radius]);
            }
        }
    }
    d.f64s(&[room.start.x, room.start.y, room.start.heading]);
    d.f64s(&room.goal);
}

/// Buffers for the readings of one pose.
struct Readings {
    raw: Vec<f64>,
    fresh: Vec<f64>,
    obs: Vec<f64>,
    coded: Vec<f64>,
}

impl Readings {
    fn new(cfg: &WorldConfig) -> Readings {
        let (n_raw, n_in) = (cfg.n_raw(), cfg.n_inputs());
        Readings {
            raw: vec![0.0; n_raw],
            fresh: vec![0.0; n_raw],
            obs: vec![0.0; n_in],
            coded: vec![0.0; n_in],
        }
    }

    /// Checks `world`'s raw readings and coded inputs against the plain `sense` and `code` at
    /// its pose, bit for bit, and digests them with the pose.
    fn check_and_digest(&mut self, cfg: &WorldConfig, world: &World, d: &mut Digests, at: &str) {
        let pose = world.pose();
        world.sense(&mut self.raw);
        sense(cfg, world.room(), &pose, &mut self.fresh);
        assert_eq!(self.raw, self.fresh, "World::sense vs sense, {at}");
        world.observe(&mut self.obs);
        let n_rays = cfg.ray_angles_deg.len();
        code(&cfg.coding, n_rays, &self.raw, &mut self.coded);
        assert_eq!(self.obs, self.coded, "World::observe vs code, {at}");
        d.raw.f64s(&self.raw);
        d.coded.f64s(&self.obs);
        d.poses.f64s(&[pose.x, pose.y, pose.heading]);
    }
}

/// Random trials of `cfg` in `n_rooms` rooms of run `seed`, one `World` reset from room to room
/// (as training does); every step is checked against the plain functions and digested.
fn run_config(cfg: &WorldConfig, n_rooms: u64, seed: u64) -> Digests {
    let mut d = Digests::new();
    let seq = RoomSequence::new(seed);
    let mut rng = Rng::stream(seed, "world-bits-actions");
    let mut readings = Readings::new(cfg);
    let mut world = World::new(cfg.clone(), seq.room(cfg, 0).unwrap()).unwrap();
    // Straight moves, turns with and without moving, and the do-nothing action.
    let weights = [0.22, 0.38, 0.22, 0.07, 0.04, 0.07];
    for k in 0..n_rooms {
        let room = seq.room(cfg, k).unwrap();
        digest_room(&mut d.rooms, &room);
        if k > 0 {
            world.reset(room.clone());
        }
        loop {
            let pose = world.pose();
            readings.check_and_digest(cfg, &world, &mut d, &format!("room {k}"));
            let u = rng.uniform();
            let mut a = 0;
            let mut acc = weights[0];
            while u >= acc && a + 1 < weights.len() {
                a += 1;
                acc += weights[a];
            }
            let (expect, _) = step_pose(cfg, &room, &pose, a);
            let r = world.step(a).unwrap();
            let p = world.pose();
            assert_eq!(
                [p.x, p.y, p.heading].map(f64::to_bits),
                [expect.x, expect.y, expect.heading].map(f64::to_bits),
                "World::step vs step_pose, room {k}, action {a}"
            );
            d.outcomes.u64(r.outcome as u64);
            d.payoffs.f64s(&[r.payoff]);
            if r.outcome != Outcome::Running {
                let p = world.pose();
                d.poses.f64s(&[p.x, p.y, p.heading]);
                break;
            }
        }
    }
    d
}

/// `steps` random steps of the continuing world (new goals in the same room via
/// `World::restart` at the robot's pose, relocations, new rooms): raw readings, coded inputs,
/// poses, events and payoffs, each step checked against the plain `sense` and `code`.
fn run_continuing(cfg: &WorldConfig, relocation: Relocation, steps: u64, seed: u64) -> Digests {
    let mut d = Digests::new();
    let c = ContinuingConfig {
        goals_per_room: 4,
        relocation,
        timeout_payoff: true,
    };
    let mut w = ContinuingWorld::new(cfg.clone(), c, seed).unwrap();
    let mut rng = Rng::stream(seed, "world-bits-continuing");
    let mut readings = Readings::new(cfg);
    let mut room_index = u64::MAX;
    for _ in 0..steps {
        let world = w.world();
        if w.room_index() != room_index {
            room_index = w.room_index();
            digest_room(&mut d.rooms, world.room());
        }
        readings.check_and_digest(cfg, world, &mut d, "continuing");
        d.f64s_goal(world.room().goal);
        // Mostly forward, so that goals are reached and new goals set.
        let a = if rng.uniform() < 0.6 {
            1
        } else {
            (rng.next_u64() % 6) as usize
        };
        let r = w.step(a).unwrap();
        d.outcomes.u64(r.event as u64 + 8 * u64::from(r.new_room));
        d.payoffs.f64s(&[r.payoff]);
    }
    d
}

/// Rays from anywhere (also outside the room and inside obstacles) in any direction.
fn rays(cfg: &WorldConfig, seed: u64, n: usize) -> Digest {
    let mut d = Digest::new();
    let seq = RoomSequence::new(seed);
    let mut rng = Rng::stream(seed, "world-bits-rays");
    let l = cfg.room_size;
    for k in 0..n {
        let room = seq.room(cfg, (k / 50) as u64).unwrap();
        let o = [rng.range(-0.2 * l, 1.2 * l), rng.range(-0.2 * l, 1.2 * l)];
        let angle = rng.range(-10.0, 10.0);
        d.f64s(&[cast_ray(&room, o, angle, cfg.effective_max_range())]);
    }
    d
}

/// The recorded digests: config, kind, values, FNV-1a. The first five configs were recorded at
/// commit 47af4c7 (before issue 13); `point0`, `options` and the continuing world, which did not
/// exist then, at 5874b77 (main with the world options, before issue 13's changes reached the
/// world), where the first five still gave the same digests.
const EXPECTED: &[(&str, &str, u64, u64)] = &[
    ("paper", "rooms", 177150, 0x3f741c6b51cad756),
    ("paper", "raw", 407344, 0x90e3129179b98942),
    ("paper", "coded", 1512992, 0x8c41035e00cf0be9),
    ("paper", "poses", 183576, 0x0569e3e6a428e6dd),
    ("paper", "outcomes", 58192, 0x3dba0991056e7806),
    ("paper", "payoffs", 58192, 0x80c05520bf56d571),
    ("paper", "cast_ray", 20000, 0x48c48c7e22152afa),
    ("circle", "rooms", 75609, 0x53bc6897d7c75016),
    ("circle", "raw", 426622, 0x51fcc351b0065e78),
    ("circle", "coded", 1584596, 0x06188d97e7e8c90c),
    ("circle", "poses", 187338, 0x0d78760c712089a9),
    ("circle", "outcomes", 60946, 0xddbd67ba0a2d6645),
    ("circle", "payoffs", 60946, 0xc2b6cc840a7f5838),
    ("circle", "cast_ray", 20000, 0x4d5ca074bacf763a),
    ("odd", "rooms", 88308, 0x4f762ed06f394a55),
    ("odd", "raw", 78714, 0x129b7df550f1175e),
    ("odd", "coded", 301737, 0xf09e714d5435617a),
    ("odd", "poses", 43857, 0xec8a54e5a3849143),
    ("odd", "outcomes", 13119, 0x38b5bda29ffca4a5),
    ("odd", "payoffs", 13119, 0x1377c8b2c5cc75cc),
    ("odd", "cast_ray", 20000, 0x3c88110084f57381),
    ("dense", "rooms", 375166, 0xd73078781f06a7c3),
    ("dense", "raw", 127547, 0x5d9f26fd359ea7bd),
    ("dense", "coded", 473746, 0x25df9cec12160b40),
    ("dense", "poses", 59163, 0xa0c52dc636617097),
    ("dense", "outcomes", 18221, 0x2136da480a3a1205),
    ("dense", "payoffs", 18221, 0x733266a4950668d7),
    ("dense", "cast_ray", 20000, 0x0d6ae152d7d07c84),
    ("point", "rooms", 87452, 0x2f2f683afc5ed869),
    ("point", "raw", 223342, 0xee1ab667bd6d0972),
    ("point", "coded", 829556, 0x0d0f8f1d96996e69),
    ("point", "poses", 100218, 0x8c29e3282660d909),
    ("point", "outcomes", 31906, 0xb3d24ee380f19a66),
    ("point", "payoffs", 31906, 0xab8d30868d66f9da),
    ("point", "cast_ray", 20000, 0x87a54aa9682a0263),
    ("point0", "rooms", 88370, 0xab02141d568d0986),
    ("point0", "raw", 226254, 0xa85e3fb4d2860283),
    ("point0", "coded", 840372, 0xcdaf49c21f817d41),
    ("point0", "poses", 101466, 0xb0f268f211ec7946),
    ("point0", "outcomes", 32322, 0x6629783d138954c5),
    ("point0", "payoffs", 32322, 0xef3b5aaceec17304),
    ("point0", "cast_ray", 20000, 0x51be0ea72700153b),
    ("options", "rooms", 98906, 0xb63f47f642bbbef5),
    ("options", "raw", 211743, 0x06b02f06e872219a),
    ("options", "coded", 786474, 0x190544bc32872e50),
    ("options", "poses", 95247, 0x155668d21c51a360),
    ("options", "outcomes", 30249, 0x259c7f3c83c5de26),
    ("options", "payoffs", 30249, 0x30977981a6025205),
    ("options", "cast_ray", 20000, 0x00231d8dfb14fd55),
    ("continuing", "rooms", 299588, 0x6fcb4c03e888f911),
    ("continuing", "raw", 420000, 0x79fe839c12e7e9ff),
    ("continuing", "coded", 1560000, 0xd756f55123c0c413),
    ("continuing", "poses", 180000, 0xad1478dfbd1da0d0),
    ("continuing", "outcomes", 60000, 0xfa34fc2b3b6d37af),
    ("continuing", "payoffs", 60000, 0xb2bf107787298a60),
    ("continuing-same-room", "rooms", 121718, 0x2415273e3fd9e865),
    ("continuing-same-room", "raw", 420000, 0xb4f44b6dd7731b89),
    ("continuing-same-room", "coded", 1560000, 0x72ed497f712e803b),
    ("continuing-same-room", "poses", 180000, 0x6613a26483ae752c),
    (
        "continuing-same-room",
        "outcomes",
        60000,
        0x0a3c5e6aecc78d6c,
    ),
    ("continuing-same-room", "payoffs", 60000, 0xa38afd9979bd2a57),
];

#[test]
fn world_bits_are_unchanged() {
    let mut got: Vec<(String, &str, u64, u64)> = Vec::new();
    for (name, cfg, n_rooms, seed) in configs() {
        let d = run_config(&cfg, n_rooms, seed);
        for (kind, dg) in d.all() {
            got.push((name.to_string(), kind, dg.n, dg.h));
        }
        let r = rays(&cfg, seed, 20_000);
        got.push((name.to_string(), "cast_ray", r.n, r.h));
    }
    for (name, relocation, seed) in [
        ("continuing", Relocation::NewRoom, 18),
        ("continuing-same-room", Relocation::SameRoom, 19),
    ] {
        let d = run_continuing(&WorldConfig::v0_1(), relocation, 60_000, seed);
        for (kind, dg) in d.all() {
            got.push((name.to_string(), kind, dg.n, dg.h));
        }
    }
    let table: String = got
        .iter()
        .map(|(c, k, n, h)| format!("    (\"{c}\", \"{k}\", {n}, 0x{h:016x}),\n"))
        .collect();
    println!("const EXPECTED: &[(&str, &str, u64, u64)] = &[\n{table}];");
    let mut bad = Vec::new();
    for (c, k, n, h) in &got {
        let want = EXPECTED.iter().find(|e| e.0 == c && e.1 == *k);
        match want {
            Some(&(_, _, wn, wh)) if wn == *n && wh == *h => {}
            Some(&(_, _, wn, wh)) => bad.push(format!(
                "{c}/{k}: {n} values digest 0x{h:016x}, recorded {wn} values 0x{wh:016x}"
            )),
            None => bad.push(format!("{c}/{k}: no recorded digest")),
        }
    }
    assert!(
        bad.is_empty(),
        "the world's bits changed:\n{}\n(new table printed above with --nocapture)",
        bad.join("\n")
    );
}
