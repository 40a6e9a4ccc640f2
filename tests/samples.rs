//! The five-step sample generator, sample files, features and the model library.

use j2lambert::Body;
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::kepler::{Branch, Transfer, propagate_kepler};
use j2lambert::learn::dataset::{Recipe, build_dataset, train_guess_model};
use j2lambert::learn::features::SampleForm;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::network::{Activation, MlpConfig, TrainOptions};
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::learn::sample_file::{SampleHeader, SampleWriter, read_samples};
use j2lambert::learn::samples::{Sample, drawn_family, family_matched, generate_range};
use std::path::PathBuf;

fn jupiter() -> Body {
    Body::builtin("jupiter").unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("j2l-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn samples(n: usize, seed: u64) -> Vec<Sample> {
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    generate_range(&body, &ranges, seed, 0, n, &PropagationOptions::default()).unwrap()
}

#[test]
fn samples_obey_the_five_steps() {
    let body = jupiter();
    let opts = PropagationOptions::default();
    let ranges = SampleRanges::default_for("jupiter");
    for s in samples(40, 3) {
        // Step 1: inside the box.
        let r = s.r0.norm() / body.radius_km;
        assert!((ranges.rp_min_r * 0.999..=ranges.ra_max_r * 1.001).contains(&r));
        assert!(s.tof_s > 0.0 && s.tof_s < ranges.tof_max_periods * s.period_s);
        // Step 2: rf is the J2 propagation of the true state.
        let end = propagate(&body, &State::new(s.r0, s.v0), s.tof_s, &opts).unwrap();
        assert_eq!(end.state.r, s.rf);
        // Step 3: v_d solves the Keplerian problem r0 -> rf in tof with its N and branch.
        let (rk, _) = propagate_kepler(body.mu_km3_s2, &s.r0, &s.v_d, s.tof_s).unwrap();
        assert!(
            (rk - s.rf).norm() < 1e-6 * s.rf.norm(),
            "{}",
            (rk - s.rf).norm()
        );
        assert_eq!(s.branch == Branch::Single, s.revs == 0);
        // Step 4: r_fd is the J2 arrival of v_d.
        let guess = propagate(&body, &State::new(s.r0, s.v_d), s.tof_s, &opts).unwrap();
        assert_eq!(guess.state.r, s.r_fd);
        // Step 5.
        assert_eq!(s.dv0(), s.v0 - s.v_d);
    }
}

#[test]
fn generation_is_deterministic_for_any_thread_count() {
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    let opts = PropagationOptions::default();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| generate_range(&body, &ranges, 11, 5, 24, &opts).unwrap())
    };
    assert_eq!(run(1), run(2));
    // A later chunk of the same run equals the same indices generated on their own.
    let whole = generate_range(&body, &ranges, 11, 0, 29, &opts).unwrap();
    assert_eq!(&whole[5..], &run(2)[..]);
    assert_ne!(samples(3, 1), samples(3, 2));
}

#[test]
fn sample_files_round_trip_in_both_formats_and_reject_damage() {
    let dir = temp_dir("samples");
    let s = samples(12, 5);
    let header = SampleHeader {
        body: jupiter(),
        ranges: SampleRanges::default_for("jupiter"),
        seed: 5,
        count: s.len(),
        rel_tol: 1e-12,
        columns: vec![],
        code_version: "test".into(),
    };
    for name in ["s.bin", "s.csv"] {
        let path = dir.join(name);
        let mut w = SampleWriter::create(&path, &header).unwrap();
        w.write(&s[..5]).unwrap();
        w.write(&s[5..]).unwrap();
        assert_eq!(w.finish().unwrap(), 12);
        let (h, back) = read_samples(&path).unwrap();
        assert_eq!(h, header);
        assert_eq!(back, s, "{name}");
    }
    let bin = std::fs::read(dir.join("s.bin")).unwrap();
    std::fs::write(dir.join("cut.bin"), &bin[..bin.len() - 3]).unwrap();
    let e = read_samples(&dir.join("cut.bin")).unwrap_err().to_string();
    assert!(e.contains("cut.bin") && e.contains("truncated"), "{e}");
    std::fs::write(dir.join("junk.bin"), b"hello world, not samples").unwrap();
    let e = read_samples(&dir.join("junk.bin")).unwrap_err().to_string();
    assert!(e.contains("junk.bin") && e.contains("magic"), "{e}");
    let e = read_samples(&dir.join("missing.bin"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.bin"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_form_encodes_every_sample_and_a_tiny_model_round_trips_through_the_library() {
    let body = jupiter();
    let s = samples(300, 9);
    for form in SampleForm::ALL {
        let d = build_dataset(form, &body, &s, 10.0, false);
        assert_eq!(d.inputs, form.inputs());
        assert_eq!(d.rows + d.dropped_nonfinite + d.dropped_outliers, s.len());
        assert!(d.rows >= 290, "{form}: {} rows", d.rows);
        assert!(d.x.iter().chain(&d.y).all(|v| v.is_finite()));
    }
    let recipe = Recipe {
        body: body.clone(),
        ranges: SampleRanges::default_for("jupiter"),
        form: SampleForm::Dv2Lin,
        config: MlpConfig {
            inputs: 14,
            outputs: 3,
            hidden_layers: 2,
            width: 16,
            activation: Activation::Tanh,
        },
        options: TrainOptions {
            epochs: 30,
            batch_size: 64,
            seed: 1,
            threads: Some(1),
            ..TrainOptions::default()
        },
        max_dv_km_s: 0.5,
        matched_only: false,
        sample_seed: 9,
        sample_seconds: None,
    };
    let (guess, result) = train_guess_model(&recipe, &s).unwrap();
    let first = result.history.first().unwrap().validation_mse;
    assert!(result.best_validation_mse < first, "loss must fall");
    let dir = temp_dir("library");
    guess.model.save(&dir, "jupiter").unwrap();
    std::fs::write(dir.join("broken.safetensors"), b"nope").unwrap();
    std::fs::write(dir.join("broken.json"), b"{}").unwrap();
    let lib = ModelLibrary::load(std::slice::from_ref(&dir));
    let e = lib.get("Jupiter").expect("loaded from the directory");
    assert!(e.source.to_string().contains("jupiter.safetensors"));
    assert!(e.guess.matches_body(&body));
    assert_eq!(e.guess.form, SampleForm::Dv2Lin);
    assert!(
        lib.problems.iter().any(|p| p.contains("broken")),
        "{:?}",
        lib.problems
    );
    let ctx = j2lambert::learn::dataset::context(&s[0]);
    let a = guess.correction(&ctx).unwrap();
    let b = e.guess.correction(&ctx).unwrap();
    assert_eq!(a, b, "a reloaded model predicts bit for bit the same");
    assert!(e.guess.in_training_range(&s[0].r0, &s[0].v0, s[0].tof_s));
    let far = s[0].r0 * 10.0;
    assert!(!e.guess.in_training_range(&far, &s[0].v0, s[0].tof_s));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_j2_every_sample_is_of_its_drawn_orbits_family() {
    let body = jupiter().without_j2();
    let ranges = SampleRanges::default_for("jupiter");
    let s = generate_range(&body, &ranges, 11, 0, 60, &PropagationOptions::default()).unwrap();
    for s in &s {
        assert_eq!(drawn_family(&body, s), Some((s.revs, s.branch)));
        assert!(family_matched(&body, s));
        assert!(s.dv0().norm() < 1e-6, "{}", s.dv0().norm());
    }
}

/// Draw 434 of seed 101: a 2-revolution orbit whose tof lies 0.04 % below the Keplerian
/// minimum for 2 revolutions to its J2 arrival point, so v_d comes from the 1-revolution family
/// and continues under J2 to a different solution of the same leg than the drawn orbit.
#[test]
fn a_family_mismatched_sample_labels_v_d_with_another_j2_solution() {
    use j2lambert::solve::{Leg, Method, SolveOptions, solve};
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    let opts = PropagationOptions::default();
    let s = generate_range(&body, &ranges, 101, 434, 1, &opts)
        .unwrap()
        .remove(0);
    assert_eq!(drawn_family(&body, &s), Some((2, Branch::Right)));
    assert_eq!((s.revs, s.branch), (1, Branch::Left));
    assert!(!family_matched(&body, &s));
    let keplerian = j2lambert::kepler::solve_lambert(
        body.mu_km3_s2,
        &s.r0,
        &s.rf,
        s.tof_s,
        2,
        j2lambert::kepler::Direction::Prograde,
        None,
    )
    .unwrap();
    assert!(keplerian.get(2, Branch::Right).is_none() && keplerian.infeasible[0].revs == 2);
    assert!(keplerian.infeasible[0].min_tof_s > s.tof_s);
    assert!(s.dv0().norm() > 4.0, "{}", s.dv0().norm());
    let leg = Leg::new(body.clone(), s.r0, s.rf, s.tof_s, s.revs, s.branch);
    let sol = solve(&leg, Method::Fast, &SolveOptions::default()).unwrap();
    assert!(sol.converged, "{:?}", sol.message);
    assert!(
        (sol.v0 - s.v_d).norm() < 0.05,
        "{}",
        (sol.v0 - s.v_d).norm()
    );
    assert!((sol.v0 - s.v0).norm() > 4.0, "{}", (sol.v0 - s.v0).norm());
}

/// Two validation draws near 180 degrees whose Keplerian plane is 30 and 45 degrees off the
/// drawn orbit's: the first-order J2 plane lies within 3 degrees of it, and the Keplerian
/// solution moved into it is within 0.5 km/s of v0 where v_d is 6 and 11 km/s away.
#[test]
fn the_first_order_j2_plane_finds_the_drawn_plane_near_180_degrees() {
    use j2lambert::learn::igg::prior_velocity;
    use j2lambert::learn::samples::direction_of;
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    let opts = PropagationOptions::default();
    let angle = |a: &j2lambert::Vector3<f64>, b: &j2lambert::Vector3<f64>| {
        a.normalize()
            .dot(&b.normalize())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    for (seed, index, kepler_off_deg) in [(107, 97, 29.0), (102, 699, 44.0)] {
        let s = generate_range(&body, &ranges, seed, index, 1, &opts)
            .unwrap()
            .remove(0);
        assert!(family_matched(&body, &s));
        let n_true = s.r0.cross(&s.v0);
        let sin = s.r0.normalize().cross(&s.rf.normalize()).norm();
        assert!(sin < 0.01, "{sin}");
        assert!(angle(&s.r0.cross(&s.v_d), &n_true) > kepler_off_deg);
        assert!(s.dv0().norm() > 5.0, "{}", s.dv0().norm());
        let direction = direction_of(&State::new(s.r0, s.v0));
        let prior = prior_velocity(
            &body,
            &Transfer::new(s.r0, s.rf, s.tof_s, s.revs, s.branch, direction),
            &s.v_d,
        );
        assert!(angle(&s.r0.cross(&prior), &n_true) < 3.0);
        assert!((prior - s.v0).norm() < 0.5, "{}", (prior - s.v0).norm());
        // Without J2 the leg is not near its line in J2's sense: v_d is kept.
        let flat = body.without_j2();
        let kept = prior_velocity(
            &flat,
            &Transfer::new(s.r0, s.rf, s.tof_s, s.revs, s.branch, direction),
            &s.v_d,
        );
        assert_eq!(kept, s.v_d);
    }
    // Far from the line the Keplerian solution is kept.
    for s in samples(20, 5)
        .iter()
        .filter(|s| s.r0.normalize().dot(&s.rf.normalize()).abs() < 0.9)
    {
        let direction = direction_of(&State::new(s.r0, s.v0));
        let kept = prior_velocity(
            &body,
            &Transfer::new(s.r0, s.rf, s.tof_s, s.revs, s.branch, direction),
            &s.v_d,
        );
        assert_eq!(kept, s.v_d);
    }
}
