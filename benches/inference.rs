//! Single-inference cost of the guess network (10-50x4-3 tanh): the hand-written f64 pass,
//! the full model prediction (with standardisation), candle on one row for comparison, and the
//! whole guess a solver asks for (features of the shipped Jupiter `dv2-lin` model, including
//! its two-body linearised correction, network, decoding), and the same guess by the universal
//! `dv2-any` model.

use criterion::{Criterion, criterion_group, criterion_main};
use j2lambert::learn::{
    Activation, CandleMlp, MlpConfig, MlpWeights, Model, Precision, Standardizer,
};
use j2lambert::rng::Rng;
use std::hint::black_box;

fn weights(activation: Activation) -> MlpWeights {
    let mut rng = Rng::new(7);
    let config = MlpConfig {
        activation,
        ..MlpConfig::paper()
    };
    let mut w = MlpWeights::init(&config, &mut rng).expect("valid config");
    for layer in &mut w.layers {
        layer.b.iter_mut().for_each(|b| *b = rng.range(-0.3, 0.3));
    }
    w
}

fn bench(c: &mut Criterion) {
    let w = weights(Activation::Tanh);
    let x: Vec<f64> = (0..10).map(|i| 0.3 * i as f64 - 1.35).collect();
    let mut out = [0.0; 3];

    let relu = weights(Activation::Relu);
    c.bench_function("forward_f64_10x50x4x3_relu", |b| {
        b.iter(|| {
            relu.forward(black_box(&x), &mut out);
            black_box(out)
        })
    });

    c.bench_function("forward_f64_10x50x4x3", |b| {
        b.iter(|| {
            w.forward(black_box(&x), &mut out);
            black_box(out)
        })
    });

    let model = Model::new(
        w.clone(),
        Standardizer {
            mean: vec![0.5; 10],
            std: vec![2.0; 10],
        },
        Standardizer {
            mean: vec![0.1; 3],
            std: vec![3.0; 3],
        },
    )
    .expect("valid model");
    c.bench_function("model_predict_10x50x4x3", |b| {
        b.iter(|| {
            model.predict(black_box(&x), &mut out);
            black_box(out)
        })
    });

    for (name, p) in [
        ("candle_f64_single_row", Precision::F64),
        ("candle_f32_single_row", Precision::F32),
    ] {
        let m = CandleMlp::new(&w, p).expect("valid weights");
        c.bench_function(name, |b| {
            b.iter(|| m.forward(black_box(&x)).expect("forward"))
        });
    }

    let batch: Vec<f64> = (0..1024 * 10)
        .map(|i| ((i % 17) as f64 - 8.0) / 8.0)
        .collect();
    let m = CandleMlp::new(&w, Precision::F32).expect("valid weights");
    c.bench_function("candle_f32_batch_1024_rows", |b| {
        b.iter(|| m.forward(black_box(&batch)).expect("forward"))
    });
}

fn guess(c: &mut Criterion) {
    use j2lambert::learn::features::GuessContext;
    use j2lambert::learn::library::ModelLibrary;
    let lib = ModelLibrary::builtin();
    let Some(entry) = lib.get("jupiter") else {
        return;
    };
    let ctx = GuessContext {
        r0: j2lambert::Vector3::new(6.0e5, -2.5e5, 4.0e4),
        rf: j2lambert::Vector3::new(-4.0e5, 5.5e5, -3.0e4),
        v_d: j2lambert::Vector3::new(4.0, 11.0, 1.5),
        drf: j2lambert::Vector3::new(800.0, -1500.0, 120.0),
        tof_s: 2.0e6,
    };
    // The two-body sensitivity behind both forms' linearised correction: the closed form a
    // guess uses (one Kepler solve), and central differences (six) for comparison.
    let mu = j2lambert::Body::builtin("jupiter")
        .expect("built in")
        .mu_km3_s2;
    c.bench_function("two_body_sensitivity_closed_form", |b| {
        b.iter(|| {
            j2lambert::kepler::position_velocity_sensitivity(
                mu,
                black_box(&ctx.r0),
                black_box(&ctx.v_d),
                ctx.tof_s,
            )
        })
    });
    c.bench_function("two_body_sensitivity_central_differences", |b| {
        b.iter(|| {
            j2lambert::kepler::sensitivity::central_differences(
                mu,
                black_box(&ctx.r0),
                black_box(&ctx.v_d),
                ctx.tof_s,
            )
        })
    });
    c.bench_function("igg_guess_jupiter_dv2_lin", |b| {
        b.iter(|| entry.guess.correction(black_box(&ctx)))
    });
    // The universal model on the same leg (Jupiter's units, J2 as an input), and on a custom
    // body, which it encodes in that body's units.
    let Some(any) = lib.universal() else {
        return;
    };
    let jupiter = j2lambert::Body::builtin("jupiter").expect("built in");
    c.bench_function("igg_guess_universal_dv2_any", |b| {
        b.iter(|| {
            any.guess
                .correction_for(black_box(&jupiter), black_box(&ctx))
        })
    });
}

criterion_group!(benches, bench, guess);
criterion_main!(benches);
