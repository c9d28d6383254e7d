//! Profiling driver for the free-body impact: `impact_profile [N] [RTOL] [ATOL]` runs N default
//! impacts (default 100, the default solver tolerances) and prints the time per impact, the
//! integrator's work, the launch and the energy balance (with the normal impulse and peak); with `HIST=1` also the history (every 1 us: time,
//! spacing, normal force, the slip speed recovered from the friction law). `METHOD=exprk4|
//! dormand_prince45|sdirk4|ros34pw2` picks the method, `CLUB=rigid|chain` the rigid or the
//! segment-chain full club, `CLUB=ritz [COUNTS=uABCD]` the flexible one (`FLEX_METHOD`,
//! `FLEX_RTOL`, `FLEX_ATOL` its integration), `MU` and `VTR` override the friction
//! coefficient and transition velocity (studies only). Instruction counts that hold under
//! load: `valgrind --tool=callgrind target/portable/release/examples/impact_profile 20`, on a
//! portable build (`RUSTFLAGS="-C target-cpu=x86-64" CARGO_TARGET_DIR=target/portable cargo
//! build --release --example impact_profile`): valgrind 3.19 does not decode every
//! instruction of the default x86-64-v3 build (`.cargo/config.toml`).

use golfsim::ball::BallParams;
use golfsim::club::HeadParams;
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let defaults = ImpactSolverParams::default();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let rtol: f64 = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(defaults.rtol);
    let atol: f64 = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(rtol * defaults.atol / defaults.rtol);
    let m = FreeBodyImpact::new(
        &HeadParams::default(),
        &BallParams::default(),
        &{
            let mut p = ImpactParams::default();
            if let Ok(mu) = std::env::var("MU") {
                p.contact.friction_coefficient = mu.parse().unwrap();
            }
            if let Ok(v) = std::env::var("VTR") {
                p.contact.transition_velocity_mps = v.parse().unwrap();
            }
            p
        },
        9.81,
    )
    .unwrap();
    // METHOD=dormand_prince45|sdirk4|ros34pw2|exprk4 overrides the default method.
    let method = match std::env::var("METHOD").as_deref() {
        Ok("dormand_prince45") => golfsim::ode::Method::DormandPrince45,
        Ok("sdirk4") => golfsim::ode::Method::Sdirk4,
        Ok("ros34pw2") => golfsim::ode::Method::Ros34pw2,
        Ok("exprk4") => golfsim::ode::Method::ExpRk4,
        _ => defaults.method,
    };
    // FLEX_METHOD=sdirk4|exprk4|ros34pw2|dormand_prince45 (with FLEX_RTOL, FLEX_ATOL) for the
    // flexible club.
    let flexible_method = match std::env::var("FLEX_METHOD").as_deref() {
        Ok("sdirk4") => golfsim::ode::Method::Sdirk4,
        Ok("exprk4") => golfsim::ode::Method::ExpRk4,
        Ok("ros34pw2") => golfsim::ode::Method::Ros34pw2,
        Ok("dormand_prince45") => golfsim::ode::Method::DormandPrince45,
        _ => defaults.flexible_method,
    };
    let env_f64 = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let m = m.with_solver(ImpactSolverParams {
        rtol,
        atol,
        method,
        flexible_method,
        flexible_rtol: env_f64("FLEX_RTOL", defaults.flexible_rtol),
        flexible_atol: env_f64("FLEX_ATOL", defaults.flexible_atol),
        ..defaults
    });
    let d = Delivery::default();
    let club_kind = std::env::var("CLUB").unwrap_or_default();
    if club_kind == "rigid" || club_kind == "ritz" || club_kind == "chain" {
        // The full club (loaded grip) instead of the free body: rigid, or the Ritz shaft with
        // COUNTS=uABCD (default: the full-club default).
        let mut impact = ImpactParams::default();
        if club_kind == "rigid" {
            impact.full_club.shaft = golfsim::impact::full_club::FullClubShaft::Rigid;
        } else if club_kind == "chain" {
            impact.full_club.shaft = golfsim::impact::full_club::FullClubShaft::Chain;
        } else if let Ok(c) = std::env::var("COUNTS") {
            impact.full_club.ritz_coordinates =
                golfsim::shaft::RitzCounts::parse(&c).expect("COUNTS=uABCD");
        }
        let club = golfsim::impact::full_club::FullClubImpact::new(
            &golfsim::club::ClubParams::default(),
            &BallParams::default(),
            &impact,
            9.81,
        )
        .unwrap()
        .with_solver(m.solver().clone());
        let t0 = std::time::Instant::now();
        let mut last = None;
        for _ in 0..n.max(1) {
            last = Some(
                club.simulate(&d, "d", ImpactRecording::OutcomesOnly)
                    .unwrap(),
            );
        }
        let dt = t0.elapsed().as_secs_f64() / n.max(1) as f64;
        let o = last.unwrap().attached.outcome;
        println!(
            "{club_kind} full club {:.1} us/impact {:?}",
            dt * 1e6,
            o.stats
        );
        println!(
            "speed {:.9} m/s back {:.6} side {:.6} rpm contact {:.6e} s",
            o.launch.ball_speed_mps, o.launch.backspin_rpm, o.launch.sidespin_rpm, o.contact_time_s
        );
        return;
    }
    let t0 = std::time::Instant::now();
    let mut last = None;
    for _ in 0..n.max(1) {
        last = Some(m.simulate(&d, "d", ImpactRecording::OutcomesOnly).unwrap());
    }
    let dt = t0.elapsed().as_secs_f64() / n.max(1) as f64;
    let o = last.unwrap();
    println!("{:.1} us/impact {:?}", dt * 1e6, o.stats);
    if std::env::var("HIST").is_ok() {
        let c = m.contact();
        let h = m.simulate(&d, "d", ImpactRecording::History).unwrap();
        for w in h.history.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let f = b.friction_n;
            let ff = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            // |F_f| = mu F_n tanh(4 s / v_tr): invert for the slip speed s (inf: saturated).
            let ratio = if b.normal_force_n > 0.0 {
                ff / (c.mu * b.normal_force_n)
            } else {
                0.0
            };
            let slip = if ratio < 1.0 {
                ratio.atanh() * c.v_tr / 4.0
            } else {
                f64::INFINITY
            };
            println!(
                "t {:9.3} us h {:7.3} us Fn {:9.1} N slip {:9.5} m/s",
                b.t_s * 1e6,
                (b.t_s - a.t_s) * 1e6,
                b.normal_force_n,
                slip
            );
        }
    }
    println!(
        "speed {:.9} m/s back {:.6} side {:.6} rifle {:.6} rpm contact {:.6e} s",
        o.launch.ball_speed_mps,
        o.launch.backspin_rpm,
        o.launch.sidespin_rpm,
        o.launch.rifle_spin_rpm,
        o.contact_time_s
    );
    let e = &o.energy;
    println!(
        "energy: lost {:.6} J, hysteresis {:.6} J, friction {:.6} J, cover damping {:.6} J, \
         residual {:.3e} J; normal impulse {:.9} N s, peak {:.3} N",
        e.kinetic_before_j - e.kinetic_after_j,
        e.hysteresis_j,
        e.friction_j,
        e.cover_damping_j,
        e.residual_j(),
        o.normal_impulse_ns,
        o.peak_normal_force_n
    );
}
