//! Prints `[[legs]]` tables of solvable exact-180/360-degree Jupiter legs, drawn as
//! `j2lambert bench --stress` draws them (src/bench/stress.rs: a turned orbit whose J2 arc
//! ends exactly on r0's line, so the leg is known to be solvable), for
//! scenarios/stress-180-360.toml. Positions in km, tof in s, normal = the known solution's
//! angular momentum; the first draw of each (angle, N) that `fast` solves is printed.
//!
//! `cargo run --release --example stress_legs`

use j2lambert::Body;
use j2lambert::bench::stress::{StressAngle, stress_case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Method, SolveOptions, solve_with_model};

fn main() {
    let body = Body::builtin("jupiter").unwrap();
    let ranges = SampleRanges::default_for(&body.name);
    let lib = ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|e| &e.guess);
    for (angle, revs) in [
        (StressAngle::Deg180, 3u32),
        (StressAngle::Deg360, 0),
        (StressAngle::Deg360, 1),
    ] {
        for k in 0..50 {
            let c = stress_case_at(&body, &ranges, angle, revs, 2026, k).case;
            let s =
                solve_with_model(&c.leg, Method::Fast, &SolveOptions::default(), model).unwrap();
            if !s.converged {
                continue;
            }
            let l = &c.leg;
            let n = l.normal.unwrap();
            println!("[[legs]]");
            println!("name = \"{} deg, {revs} revolutions\"", angle.degrees());
            println!(
                "departure = {{ position = [{:?}, {:?}, {:?}] }}",
                l.r0.x, l.r0.y, l.r0.z
            );
            println!(
                "arrival = {{ position = [{:?}, {:?}, {:?}] }}",
                l.rf.x, l.rf.y, l.rf.z
            );
            println!("tof = {:?}", l.tof_s);
            println!("revs = {revs}");
            if revs > 0 {
                println!("branch = \"{}\"", l.branch);
            }
            println!(
                "prograde = {}",
                l.direction == j2lambert::kepler::Direction::Prograde
            );
            println!("normal = [{:?}, {:?}, {:?}]", n.x, n.y, n.z);
            println!(
                "# draw {k}; fast: {} iterations, miss {:.1e} km\n",
                s.iterations, s.miss_km
            );
            break;
        }
    }
}
