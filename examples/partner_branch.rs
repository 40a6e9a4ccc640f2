//! Whether the other branch of a bench leg has a J2 solution where `fast` finds none: from the
//! drawn (truth-branch) J2 solution, pseudo-arclength continuation in the time of flight along
//! the N-revolution family, through its shortest-tof fold and back to the leg's tof, where the
//! curve's other point is the partner (for two-body motion exactly the other branch's Keplerian
//! solution). The partner is then verified like any solution (accurate propagation, family,
//! minimum radius), so the answer does not rest on fast's or sn's iteration.
//!
//! `cargo run --release --example partner_branch -- [per-N] [N,N,..] [body]` (default 100 legs
//! per N = 5, 10, 15, 18, 20, Jupiter, default seed): for each other-branch solve that `fast`
//! does not converge, whether a partner was found, its family and its minimum radius. The
//! corrector works in the production propagator (to 1e-6 km there), so a partner's accurate
//! miss is metres at high N: it counts when below 1 km. A partner not found is not proof that
//! none exists (the corrector fails on many legs). Results: `docs/design/fast.md#partners`.

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::dynamics::{PropagationOptions, State, propagate_with_velocity_partials};
use j2lambert::kepler::Branch;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::reference::propagate_reference;
use j2lambert::solve::verify::{verification_options, verify};
use j2lambert::solve::{Leg, Method, SolveOptions, solve_with_model};
use j2lambert::{Matrix3, Vector3};
use nalgebra::{Matrix4, Vector4};

/// Continuation steps before giving up.
const MAX_STEPS: usize = 3000;
/// Corrector tolerance on the miss, km.
const CORRECT_KM: f64 = 1e-6;

/// `x = (v0, tau)` with tof = tau * period: the miss `r(tof) - rf` and its 3x4 Jacobian.
fn residual(
    leg: &Leg,
    x: &Vector4<f64>,
    period_s: f64,
    opts: &PropagationOptions,
) -> Option<(Vector3<f64>, [Vector4<f64>; 3])> {
    let v0 = Vector3::new(x[0], x[1], x[2]);
    let tof = x[3] * period_s;
    if tof.is_nan() || tof <= 0.0 {
        return None;
    }
    let (p, block) =
        propagate_with_velocity_partials(&leg.body, &State::new(leg.r0, v0), tof, opts).ok()?;
    let f = p.state.r - leg.rf;
    let h: Matrix3<f64> = block.fixed_view::<3, 3>(0, 0).into_owned();
    let dt = p.state.v * period_s;
    let rows = [0, 1, 2].map(|i| Vector4::new(h[(i, 0)], h[(i, 1)], h[(i, 2)], dt[i]));
    Some((f, rows))
}

/// The unit null vector of the 3x4 Jacobian (signed 3x3 minors).
fn tangent(rows: &[Vector4<f64>; 3]) -> Vector4<f64> {
    let minor = |skip: usize| {
        let cols: Vec<usize> = (0..4).filter(|&c| c != skip).collect();
        Matrix3::from_fn(|i, j| rows[i][cols[j]]).determinant()
    };
    let t = Vector4::new(minor(0), -minor(1), minor(2), -minor(3));
    t / t.norm()
}

/// Newton on `[F; t . (x - xp)] = 0` from the predictor `xp`.
fn correct(
    leg: &Leg,
    xp: &Vector4<f64>,
    t: &Vector4<f64>,
    period_s: f64,
    opts: &PropagationOptions,
) -> Option<(Vector4<f64>, [Vector4<f64>; 3])> {
    let mut x = *xp;
    for _ in 0..10 {
        let (f, rows) = residual(leg, &x, period_s, opts)?;
        if f.norm() < CORRECT_KM {
            return Some((x, rows));
        }
        let a = Matrix4::from_rows(&[
            rows[0].transpose(),
            rows[1].transpose(),
            rows[2].transpose(),
            t.transpose(),
        ]);
        let g = Vector4::new(f.x, f.y, f.z, t.dot(&(x - xp)));
        x -= a.lu().solve(&g)?;
    }
    None
}

/// The partner of the J2 solution `v0` of `leg` (same N, the other side of the shortest-tof
/// fold) at the leg's tof, or why none was found.
fn partner(leg: &Leg, v0: Vector3<f64>) -> Result<Vector3<f64>, String> {
    let opts = PropagationOptions::default();
    let period_s = leg.tof_s / (leg.revs as f64 + 1.0);
    let tau_leg = leg.revs as f64 + 1.0;
    let mut x = Vector4::new(v0.x, v0.y, v0.z, tau_leg);
    let (_, rows) = residual(leg, &x, period_s, &opts).ok_or("no start propagation")?;
    let mut t = tangent(&rows);
    if t[3] > 0.0 {
        t = -t;
    }
    let mut ds = 0.02;
    let mut folded = false;
    for _ in 0..MAX_STEPS {
        let xp = x + t * ds;
        let Some((xn, rows)) = correct(leg, &xp, &t, period_s, &opts) else {
            ds *= 0.5;
            if ds < 1e-7 {
                return Err(format!("corrector failed at tof {:.4} periods", x[3]));
            }
            continue;
        };
        let mut tn = tangent(&rows);
        if tn.dot(&t) < 0.0 {
            tn = -tn;
        }
        if !folded && tn[3] > 0.0 {
            folded = true;
        }
        if folded && xn[3] >= tau_leg {
            // Back at the leg's tof: Newton in v0 alone from the point between.
            let w = (tau_leg - x[3]) / (xn[3] - x[3]);
            let mut v = Vector3::new(
                x[0] + w * (xn[0] - x[0]),
                x[1] + w * (xn[1] - x[1]),
                x[2] + w * (xn[2] - x[2]),
            );
            for _ in 0..10 {
                let (f, rows) =
                    residual(leg, &Vector4::new(v.x, v.y, v.z, tau_leg), period_s, &opts)
                        .ok_or("no propagation at the leg's tof")?;
                if f.norm() < CORRECT_KM {
                    return Ok(v);
                }
                let h = Matrix3::from_fn(|i, j| rows[i][j]);
                v -= h.lu().solve(&f).ok_or("singular at the leg's tof")?;
            }
            return Err("Newton at the leg's tof failed".into());
        }
        x = xn;
        t = tn;
        ds = (ds * 1.5).min(0.5);
    }
    Err(format!(
        "no return to the leg's tof in {MAX_STEPS} steps (folded: {folded}, at {:.4} periods)",
        x[3]
    ))
}

fn main() {
    let per: usize = std::env::args().nth(1).map_or(100, |s| s.parse().unwrap());
    let revs: Vec<u32> = std::env::args()
        .nth(2)
        .map_or(vec![5, 10, 15, 18, 20], |s| {
            s.split(',').map(|x| x.parse().unwrap()).collect()
        });
    let name = std::env::args().nth(3).unwrap_or_else(|| "jupiter".into());
    let body = Body::builtin(&name).unwrap();
    let lib = ModelLibrary::builtin();
    let model = lib.get(&name).map(|e| &e.guess);
    let ranges = SampleRanges::default_for(&name);
    let opts = SolveOptions::default();
    let mut tally = std::collections::BTreeMap::<String, usize>::new();
    for &n in &revs {
        for k in 0..per {
            let c = case_at(&body, &ranges, n, DEFAULT_SEED, k);
            let branch = if c.leg.branch == Branch::Left {
                Branch::Right
            } else {
                Branch::Left
            };
            let leg = Leg {
                branch,
                ..c.leg.clone()
            };
            let Ok(s) = solve_with_model(&leg, Method::Fast, &opts, model) else {
                continue;
            };
            if s.converged {
                continue;
            }
            let verdict = match partner(&c.leg, c.v0_true) {
                Err(why) => {
                    *tally
                        .entry(format!("{} -> none found", s.status))
                        .or_default() += 1;
                    format!("no partner ({why})")
                }
                Ok(v) => {
                    let vo = verification_options(&leg, opts.tol_km, &opts.propagation);
                    match verify(&leg, &v, &vo) {
                        Err(e) => format!("partner not verified ({e})"),
                        Ok(ver) => {
                            let status = ver.status(&leg, opts.tol_km, false);
                            let kind = if ver.miss_km >= 1.0 {
                                "not verified"
                            } else if ver.family != leg.family() {
                                "another family"
                            } else if ver.propagation.min_radius_km < leg.min_radius() {
                                "an impact"
                            } else {
                                "a solution above the surface"
                            };
                            let mut what = format!(
                                "{kind} ({}; status {status}, accurate miss {:.3e} km, min radius {:.0} km)",
                                ver.family, ver.miss_km, ver.propagation.min_radius_km
                            );
                            if kind.starts_with("a solution") {
                                // The independent extended-precision integrator's word on it.
                                let b = &leg.body;
                                let a = propagate_reference(
                                    b.mu_km3_s2,
                                    b.radius_km,
                                    b.j2,
                                    leg.r0.into(),
                                    v.into(),
                                    leg.tof_s,
                                );
                                let miss = (Vector3::from(a.r) - leg.rf).norm();
                                what += &format!(
                                    "; reference integrator: miss {miss:.3e} km, min radius {:.0} km",
                                    a.min_radius_km
                                );
                            }
                            *tally.entry(format!("{} -> {kind}", s.status)).or_default() += 1;
                            format!(
                                "partner is {what}; |v0 - fast's v0| = {:.3} km/s, |v0 - truth| = {:.3} km/s",
                                (v - s.v0).norm(),
                                (v - c.v0_true).norm()
                            )
                        }
                    }
                }
            };
            if verdict.starts_with("partner not") {
                *tally
                    .entry(format!("{} -> none found", s.status))
                    .or_default() += 1;
            }
            println!("N = {n:2} case {k:3}: fast {}; {verdict}", s.status);
        }
    }
    println!(
        "\nfast's status -> the partner (within 1 km in the accurate propagation, family, minimum radius):"
    );
    for (k, v) in &tally {
        println!("  {k}: {v}");
    }
}
