//! The paper's world constants, pinned against literals copied from the paper (§5.1–5.2): the five
//! range-finder directions, the 15° turn, the 200-step timeout and the three payoffs. These are
//! the values §5 states outright, so no calibration of the open choices (issue 10) may change
//! them; each check also runs through the code that uses the constant (sensing, a turn, a payoff),
//! so a constant that is right but unused would fail too.

use onlineq_core::world::{payoff, sense, step_pose, Outcome, Pose, Room, WorldConfig};
use std::f64::consts::PI;

/// §5.1: "spaced across the robots forward arc from −30° to +30° at 15° intervals".
const PAPER_RAYS_DEG: [f64; 5] = [-30.0, -15.0, 0.0, 15.0, 30.0];
/// §5.2: "turn left 15°, turn right 15°".
const PAPER_TURN_DEG: f64 = 15.0;
/// §5.2: "the trial timed-out (in the results presented in this section, this was after 200
/// steps)".
const PAPER_MAX_STEPS: u32 = 200;
/// §5.2: "a payoff given was 1"; "0.5 exp(−2 d_goal / l_room)"; "a +0.3 bonus for not crashing".
const PAPER_GOAL: f64 = 1.0;
const PAPER_CRASH_SCALE: f64 = 0.5;
const PAPER_CRASH_DECAY: f64 = 2.0;
const PAPER_TIMEOUT_BONUS: f64 = 0.3;

#[test]
fn the_paper_world_has_the_constants_of_section_5() {
    for c in [
        WorldConfig::paper(),
        WorldConfig::default(),
        WorldConfig::v0_1(),
    ] {
        assert_eq!(c.ray_angles_deg, PAPER_RAYS_DEG.to_vec());
        assert_eq!(c.turn_deg, PAPER_TURN_DEG);
        assert_eq!(c.max_steps, PAPER_MAX_STEPS);
        assert_eq!(
            (c.goal_payoff, c.crash_scale, c.crash_decay, c.timeout_bonus),
            (
                PAPER_GOAL,
                PAPER_CRASH_SCALE,
                PAPER_CRASH_DECAY,
                PAPER_TIMEOUT_BONUS
            )
        );
        // §5.2: 26 coded inputs (5 rays × 3 + distance 5 + angle 6).
        assert_eq!(c.n_inputs(), 26);
    }
}

#[test]
fn the_paper_payoffs_by_hand() {
    let c = WorldConfig::paper();
    let l = c.room_size;
    for d in [0.0, 1.0, 3.7, l] {
        let crash = 0.5 * (-2.0 * d / l).exp();
        assert_eq!(payoff(&c, Outcome::Goal, d), 1.0);
        assert!(
            (payoff(&c, Outcome::Crash, d) - crash).abs() < 1e-15,
            "d = {d}"
        );
        assert!((payoff(&c, Outcome::Timeout, d) - (crash + 0.3)).abs() < 1e-15);
        assert_eq!(payoff(&c, Outcome::Running, d), 0.0);
    }
}

#[test]
fn the_paper_turns_are_15_degrees() {
    let c = WorldConfig::paper();
    let room = Room {
        size: c.room_size,
        obstacles: vec![],
        start: Pose {
            x: 5.0,
            y: 5.0,
            heading: 1.0,
        },
        goal: [9.0, 9.0],
    };
    let (left, _) = step_pose(&c, &room, &room.start, 3); // turn left, stay
    let (right, _) = step_pose(&c, &room, &room.start, 5); // turn right, stay
    let (none, _) = step_pose(&c, &room, &room.start, 4); // keep heading, stay
    assert!((left.heading - (1.0 + 15f64.to_radians())).abs() < 1e-12);
    assert!((right.heading - (1.0 - 15f64.to_radians())).abs() < 1e-12);
    assert_eq!(none.heading, 1.0);
    assert!((15f64.to_radians() - PI / 12.0).abs() < 1e-15);
}

/// All five rays of the paper's world, each worked out by hand: from (1, 1.5), heading 0, in the
/// empty 10 × 10 room, a ray at angle a hits the right wall x = 10 after 9 / cos a, unless (for
/// a < 0) it meets the floor y = 0 first, after 1.5 / sin|a|.
#[test]
fn all_five_paper_rays_by_hand() {
    let c = WorldConfig::paper();
    let room = Room {
        size: 10.0,
        obstacles: vec![],
        start: Pose {
            x: 1.0,
            y: 1.5,
            heading: 0.0,
        },
        goal: [1.0, 4.5],
    };
    let mut out = [0.0; 7];
    sense(&c, &room, &room.start, &mut out);
    let deg = |d: f64| d.to_radians();
    let want = [
        1.5 / deg(30.0).sin(), // −30°: the floor (9 tan 30° = 5.2 > 1.5)
        1.5 / deg(15.0).sin(), // −15°: the floor (9 tan 15° = 2.4 > 1.5)
        9.0,                   // 0°: straight at the right wall
        9.0 / deg(15.0).cos(), // +15°: the right wall (9 tan 15° < 8.5)
        9.0 / deg(30.0).cos(), // +30°: the right wall (9 tan 30° = 5.2 < 8.5)
        3.0,                   // the goal's distance
        PI / 2.0,              // the goal straight to the left
    ];
    for k in 0..7 {
        assert!(
            (out[k] - want[k]).abs() < 1e-12,
            "reading {k}: got {} want {}",
            out[k],
            want[k]
        );
    }
    // Five distinct readings: an exchange of two rays would be seen.
    for i in 0..5 {
        for j in 0..i {
            assert!((want[i] - want[j]).abs() > 0.1);
        }
    }
}
