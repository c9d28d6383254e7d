//! Full-club impacts (04-impact.md, 03-club.md): convergence as Ritz coordinates are added
//! for the impact outputs, the Ritz beam against the segment chain on launch conditions, the
//! full club against the free body (reported).

use std::time::Instant;

use golfsim::ball::BallParams;
use golfsim::club::assembly::{ClubAssembly, ShaftModel};
use golfsim::club::{ClubParams, Clubhead};
use golfsim::impact::full_club::{FullClubImpact, FullClubOutcome, GripCondition};
use golfsim::impact::{
    Delivery, FreeBodyImpact, ImpactParams, ImpactRecording, ImpactSolverParams,
};
use golfsim::shaft::ritz::ShapeBasis;
use golfsim::shaft::RitzCounts;

#[path = "common/impact_cases.rs"]
mod impact_cases;
use impact_cases::oblique;

fn model(shaft: ShaftModel, solver: ImpactSolverParams) -> FullClubImpact {
    let club = ClubParams::default();
    let head = Clubhead::new(&club.head, "club.head").unwrap();
    let s = club.shaft.compile().unwrap();
    let a = ClubAssembly::new(&head, &s, 0.05, shaft).unwrap();
    let impact = ImpactParams {
        solver,
        ..ImpactParams::default()
    };
    FullClubImpact::from_assembly(a, &BallParams::default(), &impact, 9.81).unwrap()
}

fn legendre(n: usize) -> ShaftModel {
    ShaftModel::Ritz {
        counts: RitzCounts::new(0, n, n, n),
        basis: ShapeBasis::ScaledLegendre,
    }
}

fn run(m: &FullClubImpact, d: &Delivery) -> (FullClubOutcome, f64) {
    let t = Instant::now();
    let o = m
        .simulate(d, "delivery", ImpactRecording::OutcomesOnly)
        .unwrap();
    (o, t.elapsed().as_secs_f64())
}

fn line(name: &str, o: &FullClubOutcome, secs: f64) {
    let x = &o.attached.outcome;
    let l = x.launch;
    eprintln!(
        "{name:>14}: {:.4} km/h  launch {:.4}  azimuth {:+.4} deg  back {:.2}  side {:+.2} rpm  contact {:.2} us  steps {}  {:.3} s",
        l.ball_speed_mps * 3.6,
        l.launch_angle_deg,
        l.azimuth_deg,
        l.backspin_rpm,
        l.sidespin_rpm,
        x.contact_time_s * 1e6,
        x.stats.accepted_steps,
        secs
    );
}

/// The whole study (long: chains to 80 spans): run with `--ignored --nocapture`; results in
/// docs/impact.md.
#[test]
#[ignore]
fn full_club_convergence_table() {
    for d in [Delivery::default(), oblique()] {
        eprintln!("delivery {d:?}");
        for (name, shaft) in [
            (
                "taylor u0111",
                ShaftModel::ritz(RitzCounts::REFERENCE_U0111),
            ),
            ("taylor u0222", ShaftModel::ritz(RitzCounts::uniform(2))),
            ("taylor u0333", ShaftModel::ritz(RitzCounts::DEFAULT)),
            ("legendre u0444", legendre(4)),
            ("legendre u0555", legendre(5)),
            ("legendre u0666", legendre(6)),
            ("legendre u0888", legendre(8)),
            ("chain 10", ShaftModel::chain(10)),
            ("chain 20", ShaftModel::chain(20)),
            ("chain 40", ShaftModel::chain(40)),
            ("rigid", ShaftModel::Rigid),
        ] {
            let m = model(shaft, ImpactSolverParams::default());
            let (o, s) = run(&m, &d);
            line(name, &o, s);
            let (o, s) = run(&m.with_grip(GripCondition::Free, 0.0), &d);
            line(&format!("{name} free"), &o, s);
        }
        let fb = FreeBodyImpact::new(
            &ClubParams::default().head,
            &BallParams::default(),
            &ImpactParams::default(),
            9.81,
        )
        .unwrap()
        .simulate(&d, "delivery", ImpactRecording::OutcomesOnly)
        .unwrap();
        let l = fb.launch;
        eprintln!(
            "     free body: {:.4} km/h  launch {:.4}  azimuth {:+.4} deg  back {:.2}  side {:+.2} rpm  contact {:.2} us",
            l.ball_speed_mps * 3.6, l.launch_angle_deg, l.azimuth_deg, l.backspin_rpm, l.sidespin_rpm,
            fb.contact_time_s * 1e6
        );
    }
}

/// 04-impact.md's convergence criterion, for the launch conditions of two models.
fn agree(a: &FullClubOutcome, b: &FullClubOutcome) -> (f64, f64, f64) {
    let (x, y) = (a.attached.outcome.launch, b.attached.outcome.launch);
    (
        (x.ball_speed_mps - y.ball_speed_mps).abs() * 3.6,
        (x.backspin_rpm - y.backspin_rpm).abs(),
        (x.sidespin_rpm - y.sidespin_rpm).abs(),
    )
}

#[test]
fn ritz_coordinates_converge_and_the_chain_extrapolates_to_the_converged_ritz_launch_0p01_kmh_1_rpm(
) {
    // Default centred delivery, loaded grip, default solver. Measured (docs/impact.md):
    // u0444/u0555/u0666 ball speed 261.9000/261.8173/261.8092 km/h; chain 10/20
    // 261.9066/261.8342, whose 1/n^2 (Richardson) extrapolation is 261.8101 (the same at
    // rtol 1e-7 with the gimbal cover and at rtol 1e-6 with the spherical one).
    let d = Delivery::default();
    let solver = ImpactSolverParams::default();
    let runs: Vec<_> = [
        legendre(4),
        legendre(5),
        legendre(6),
        ShaftModel::chain(10),
        ShaftModel::chain(20),
    ]
    .into_iter()
    .map(|s| run(&model(s, solver.clone()), &d).0)
    .collect();
    for (name, o) in ["u0444", "u0555", "u0666", "chain 10", "chain 20"]
        .iter()
        .zip(&runs)
    {
        line(name, o, 0.0);
    }
    let (u4, u5, u6) = (&runs[0], &runs[1], &runs[2]);
    let d45 = agree(u4, u6);
    let d56 = agree(u5, u6);
    assert!(
        d56.0 < 0.01 && d56.1 < 1.0 && d56.2 < 1.0,
        "u0555 vs u0666: {d56:?} (km/h, backspin rpm, sidespin rpm; 0.01 km/h, 1 rpm)"
    );
    assert!(
        d56.0 < d45.0,
        "convergence: u0444 {d45:?} then u0555 {d56:?}"
    );
    // The chain converges as 1/n^2: extrapolate 10 and 20 spans.
    let l10 = runs[3].attached.outcome.launch;
    let l20 = runs[4].attached.outcome.launch;
    let rich = |a: f64, b: f64| b + (b - a) / 3.0;
    let l6 = u6.attached.outcome.launch;
    let dv = (rich(l10.ball_speed_mps, l20.ball_speed_mps) - l6.ball_speed_mps).abs() * 3.6;
    let db = (rich(l10.backspin_rpm, l20.backspin_rpm) - l6.backspin_rpm).abs();
    let ds = (rich(l10.sidespin_rpm, l20.sidespin_rpm) - l6.sidespin_rpm).abs();
    let dl = (rich(l10.launch_angle_deg, l20.launch_angle_deg) - l6.launch_angle_deg).abs();
    assert!(
        dv < 0.01 && db < 1.0 && ds < 1.0 && dl < 0.01,
        "chain (10, 20 extrapolated) vs Ritz u0666: {dv} km/h, {db} / {ds} rpm, {dl} deg \
         (0.01 km/h, 1 rpm, 0.01 deg)"
    );
}

/// The long cross-check: the 40-span chain against the converged Ritz beam, without
/// extrapolation (about 6 minutes on a loaded 2-core machine).
#[test]
#[ignore]
fn ritz_u0666_and_chain_40_agree_on_launch_to_0p01_kmh_and_1_rpm() {
    for d in [Delivery::default(), oblique()] {
        let solver = ImpactSolverParams::default();
        let r = run(&model(legendre(6), solver.clone()), &d).0;
        let c = run(&model(ShaftModel::chain(40), solver), &d).0;
        let e = agree(&r, &c);
        line("u0666", &r, 0.0);
        line("chain 40", &c, 0.0);
        assert!(e.0 < 0.01 && e.1 < 1.0 && e.2 < 1.0, "{e:?}");
    }
}

/// The full club's energy balance closes when the shaft's strain energy is counted: free grip
/// (nothing else does work), shaft damping off, u0333 and the rigid shaft. Residual relative to
/// the kinetic energy before contact.
#[test]
fn full_club_energy_balance_with_strain_energy_free_grip_damping_off_closes_to_1e_6() {
    for shaft in [legendre(3), ShaftModel::Rigid] {
        let mut club = ClubParams::default();
        club.shaft.damping_beta_s = 0.0;
        let head = Clubhead::new(&club.head, "club.head").unwrap();
        let s = club.shaft.compile().unwrap();
        let a = ClubAssembly::new(&head, &s, 0.05, shaft).unwrap();
        let mut impact = ImpactParams::default();
        impact.full_club.grip = GripCondition::Free;
        impact.solver.rtol = 1e-9;
        impact.solver.atol = 1e-11;
        impact.solver.flexible_method = golfsim::ode::Method::DormandPrince45;
        impact.solver.flexible_rtol = 1e-9;
        impact.solver.flexible_atol = 1e-11;
        let m = FullClubImpact::from_assembly(a, &BallParams::default(), &impact, 9.81).unwrap();
        let (o, _) = run(&m, &Delivery::default());
        let e = &o.attached.outcome.energy;
        let rel = e.residual_j().abs() / e.kinetic_before_j;
        eprintln!(
            "{shaft:?}: residual {:.3e} J of {:.3} J, strain change {:.4e} J",
            e.residual_j(),
            e.kinetic_before_j,
            e.host_elastic_change_j
        );
        assert!(
            rel < 1e-6,
            "{shaft:?}: energy residual {:.3e} J = {rel:.2e} of the kinetic energy (limit 1e-6)",
            e.residual_j()
        );
    }
}
