//! One `Sensor::sense` call through the R-tree against the same reading by a linear scan
//! (`Sensor::sense_linear`) over the same points, on maps of 100, 10,000 and 100,000 random
//! points at a constant density of 100 points per m² (so about 79 points lie within the
//! default 0.5 m range). Queries cycle through 1,024 random CoG positions inside the map.
//!
//! `rtree_walk_*` sense along a straight walk at 0.5 mm per call (a run at 0.05 m/s and
//! dt = 0.01 s), as the executor does, so consecutive queries touch the same tree nodes.
//!
//! `rtree_noisy_nearest` is `rtree_nearest` through the seeded noise (`world::noise`: every
//! point in range displaced and perhaps missed, a generator seeded per sensing), against
//! `rtree_nearest` in the same run: the noise's cost.
//!
//! `cargo bench --bench sensing`; the ratio is linear_scan / rtree at equal `n`.

use divan::Bencher;
use hexa::world::{NoiseSettings, ObstacleMap, Query, Sensor, SensorModel, SensorSpec};

fn main() {
    divan::main();
}

const SIZES: [usize; 3] = [100, 10_000, 100_000];

/// A deterministic stream of uniform numbers in [0, 1): the project's generator, PCG.
struct Rng(rand_pcg::Pcg64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(rand::SeedableRng::seed_from_u64(seed))
    }
    fn next(&mut self) -> f64 {
        rand::RngExt::random::<f64>(&mut self.0)
    }
}

struct Setup {
    points: Vec<[f64; 2]>,
    map: ObstacleMap,
    queries: Vec<[f64; 2]>,
}

fn setup(n: usize) -> Setup {
    let side = (n as f64 / 100.0).sqrt();
    let mut rng = Rng::new(n as u64);
    let points: Vec<[f64; 2]> = (0..n)
        .map(|_| [side * rng.next(), side * rng.next()])
        .collect();
    let queries = (0..1024)
        .map(|_| [side * rng.next(), side * rng.next()])
        .collect();
    Setup {
        map: ObstacleMap::new(points.clone()),
        points,
        queries,
    }
}

fn spec(model: SensorModel) -> SensorSpec {
    SensorSpec {
        model,
        ..SensorSpec::default()
    }
}

#[divan::bench(args = SIZES)]
fn rtree_nearest(bencher: Bencher, n: usize) {
    let s = setup(n);
    let mut sensor = Sensor::new(spec(SensorModel::Nearest));
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % s.queries.len();
        sensor.sense(&s.map, s.queries[i], 0.3)
    });
}

#[divan::bench(args = SIZES)]
fn rtree_noisy_nearest(bencher: Bencher, n: usize) {
    let s = setup(n);
    let mut sensor = Sensor::new(spec(SensorModel::Nearest));
    let noise = NoiseSettings {
        obstacle_sigma_m: 0.01,
        miss_probability: 0.1,
        reference_sigma_m: 0.005,
        seed: 1,
    };
    let mut i = 0;
    let mut tick = 0u64;
    bencher.bench_local(|| {
        i = (i + 1) % s.queries.len();
        tick += 1;
        let mut draws = noise.draws(tick).expect("noise is on");
        let _ = draws.reference_offset();
        sensor.sense_noisy(&s.map, &Query::at(s.queries[i], 0.3), |p| draws.point(p))
    });
}

#[divan::bench(args = SIZES)]
fn linear_scan_nearest(bencher: Bencher, n: usize) {
    let s = setup(n);
    let mut sensor = Sensor::new(spec(SensorModel::Nearest));
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % s.queries.len();
        sensor.sense_linear(&s.points, s.queries[i], 0.3)
    });
}

#[divan::bench(args = SIZES)]
fn rtree_weighted(bencher: Bencher, n: usize) {
    let s = setup(n);
    let mut sensor = Sensor::new(spec(SensorModel::Weighted));
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % s.queries.len();
        sensor.sense(&s.map, s.queries[i], 0.3)
    });
}

#[divan::bench(args = SIZES)]
fn linear_scan_weighted(bencher: Bencher, n: usize) {
    let s = setup(n);
    let mut sensor = Sensor::new(spec(SensorModel::Weighted));
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % s.queries.len();
        sensor.sense_linear(&s.points, s.queries[i], 0.3)
    });
}

#[divan::bench(args = SIZES)]
fn rtree_walk_nearest(bencher: Bencher, n: usize) {
    let s = setup(n);
    let side = (n as f64 / 100.0).sqrt();
    let mut sensor = Sensor::new(spec(SensorModel::Nearest));
    let mut step = 0u64;
    bencher.bench_local(|| {
        step += 1;
        let d = (step as f64 * 5e-4) % side;
        sensor.sense(&s.map, [d, 0.5 * side], 0.3)
    });
}
