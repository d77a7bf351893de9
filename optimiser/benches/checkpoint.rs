//! Speed of a study's checkpoint, written after every generation: the state of an NSGA-II
//! study of the seat after 100 generations of 100 (9 240 evaluations of two objectives, an
//! archive of 2 680 designs), saved by the study's own writer, which serialised its
//! evaluations when they were new, and by a new writer, which serialises every evaluation
//! (what each save did before `checkpoint::Writer` kept them). A generation's 92 new
//! evaluations add about 1 % to the first.

use criterion::{criterion_group, criterion_main, Criterion};
use optimiser::checkpoint::{Cache, Fingerprint, Search, State, Writer};
use optimiser::evaluate::Evaluation;
use optimiser::ga::nsga2::{Member, Nsga2State};
use optimiser::ga::rng::RngState;
use optimiser::ga::Progress;

/// Distinct, irregular values (a xorshift), so that the numbers' text is as long as a real
/// study's.
fn values() -> impl FnMut() -> f64 {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn state(evaluations: usize) -> State {
    let mut v = values();
    let mut member = || Member {
        x: vec![5e3 + 3e5 * v(), 50.0 + 950.0 * v()],
        objectives: vec![v(), v()],
        violation: 0.0,
    };
    let members: Vec<Member> = (0..100).map(|_| member()).collect();
    let archive: Vec<Member> = (0..2680).map(|_| member()).collect();
    let mut cache = Cache::new();
    while cache.len() < evaluations {
        let (x, o) = (vec![v(), v()], vec![v(), v()]);
        cache.insert(
            x.iter().map(|x| x.to_bits()).collect(),
            Ok(Evaluation {
                objective: o[0],
                terms: vec![o[0]],
                metrics: o.clone(),
                objectives: o,
                constraints: vec![],
            }),
        );
    }
    State {
        search: Search::Nsga2(
            Nsga2State {
                front: vec![0; members.len()],
                crowding: vec![1.0; members.len()],
                members,
                rng: RngState {
                    seed: [3; 32],
                    stream: 0,
                    word_pos: 146_448,
                },
                told: 101,
                archive,
                reference: Some(vec![8.5, 0.025]),
            },
            Progress::default(),
        ),
        cache,
        simulations: evaluations,
        failures: 0,
        failure_examples: vec![],
        finished: false,
    }
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seat.checkpoint.json");
    let fp = Fingerprint {
        settings: "{\"name\":\"seat\"}".into(),
        fmu_sha256: "0".repeat(64),
        floor_sha256: None,
    };
    let full = state(9240);
    let mut group = c.benchmark_group("checkpoint after generation 100 of 100 x 100");
    group.sample_size(20);
    let mut writer = Writer::default();
    writer.save(&path, &fp, &full.snapshot(), false).unwrap();
    group.bench_function("the study's writer", |b| {
        b.iter(|| writer.save(&path, &fp, &full.snapshot(), false).unwrap())
    });
    group.bench_function("a new writer (all 9 240 evaluations serialised)", |b| {
        b.iter(|| {
            Writer::default()
                .save(&path, &fp, &full.snapshot(), false)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
