use golfsim::drive::DriveModel;
use golfsim::golfer::SwingTimings;
use golfsim::params::Scenario;
const FIXTURE: [f64; 13] = [
    0.48030305973631443,
    0.508256931631957,
    0.5266987366703559,
    0.73902008605343,
    0.29433908580503576,
    0.17744391365460332,
    0.4880165461143388,
    0.8638281207911389,
    0.925990116171284,
    0.9376606877508069,
    0.9034752821844261,
    0.7606832340981015,
    0.9775447110020967,
];
fn main() {
    let model = DriveModel::new(&Scenario::default()).expect("model");
    let t = SwingTimings::from_vector(&FIXTURE);
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    let mut c = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        let o = model.evaluate(&t).unwrap();
        c = o.flight.carry_m;
    }
    println!(
        "carry {c:.16} m; {:.3} ms per drive",
        t0.elapsed().as_secs_f64() * 1e3 / n as f64
    );
}
