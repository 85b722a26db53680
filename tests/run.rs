//! Skills, the simulated robot and execution: whole programs run on the simulator over many
//! seeds, with faults, and refused or stopped cleanly when they cannot run; and the summary a
//! recorded trace gives.

use rayon::prelude::*;
use skillasm::assembly::{PartId, TreeNode};
use skillasm::backend::Robot as _;
use skillasm::backend::sim::{Faults, SimOptions, SimRobot};
use skillasm::exec::{ExecOptions, RunReport};
use skillasm::pipeline::{On, Program};
use skillasm::skills::Coordination;
use std::path::Path;
use std::sync::atomic::AtomicBool;

mod golden;

fn load(path: &str) -> Program {
    match skillasm::pipeline::check_file(Path::new(path)).into_program() {
        Ok((program, _)) => program,
        Err(checked) => {
            panic!("{path} checks:\n{}", skillasm::diag::render_text(&checked.diagnostics, &checked.sources))
        }
    }
}

/// Runs `program` on the simulator with `options`, `sink` hearing the trace.
fn run_on_sim(
    program: &Program,
    options: SimOptions,
    exec: &ExecOptions,
    sink: &mut dyn FnMut(&skillasm::report::trace::Event),
) -> (RunReport, SimRobot) {
    let sim = program.setup(On::Simulator(options)).expect("sim");
    let run = skillasm::pipeline::run(program, sim, exec, &AtomicBool::new(false), sink).expect("the program runs");
    (run.report, run.robot)
}

/// Runs `program` on the simulator; returns the report and the simulator (for its truth).
fn simulate(program: &Program, seed: u64, faults: &str) -> (RunReport, SimRobot) {
    simulate_traced(program, seed, faults, &mut |_| {})
}

/// [`simulate`], with `sink` hearing the trace.
fn simulate_traced(
    program: &Program,
    seed: u64,
    faults: &str,
    sink: &mut dyn FnMut(&skillasm::report::trace::Event),
) -> (RunReport, SimRobot) {
    let options = SimOptions { seed, faults: Faults::parse(faults).expect("faults parse"), ..SimOptions::default() };
    let exec = ExecOptions::new(Coordination::Coordinated, seed, "coordinated", faults);
    run_on_sim(program, options, &exec, sink)
}

/// [`simulate`], with the states of the step's machine that succeeded, in order.
fn simulate_states(program: &Program, seed: u64) -> (RunReport, Vec<String>, SimRobot) {
    use skillasm::report::trace::{Event, Outcome};
    let mut succeeded = Vec::new();
    let (report, sim) = simulate_traced(program, seed, "", &mut |e| {
        if let Event::Leave { path, outcome: Outcome::Succeeded, .. } = e
            && path.len() == 2
        {
            succeeded.push(path[1].clone());
        }
    });
    (report, succeeded, sim)
}

/// Whether `states` passes through `order`, in order (other states between them allowed).
/// [`simulate_states`] on seeds 1 to `seeds` in parallel: per seed, its failure, the states
/// that succeeded and the simulator.
fn simulate_seeds(program: &Program, seeds: u64) -> Vec<(u64, Option<String>, Vec<String>, SimRobot)> {
    (1..=seeds)
        .into_par_iter()
        .map(|seed| {
            let (report, succeeded, sim) = simulate_states(program, seed);
            (seed, report.failure().map(|f| f.to_string()), succeeded, sim)
        })
        .collect()
}

fn passes_through(states: &[String], order: &[&str]) -> bool {
    let mut at = 0;
    for state in states {
        if at < order.len() && *state == order[at] {
            at += 1;
        }
    }
    at == order.len()
}

/// How far every part is from where the assembly tree mates it relative to `base`: the worst
/// distance in metres and tilt in radians, and the part that is farthest. A part's tilt is
/// how far the normal of the feature it was inserted by turned from where the mate puts it: a
/// feature has no roll about its normal (LANGUAGE.md leaves a mate's roll open), so a knob
/// turned on its round spindle is where it belongs. A part inserted by nothing counts its
/// whole rotation.
fn worst_mate_error(program: &Program, sim: &SimRobot, base: &str) -> (f64, f64, String) {
    let asm = &program.asm;
    let truth = sim.truth().expect("the simulator knows the truth");
    let id = |name: &str| PartId(asm.parts.iter().position(|p| p.name == name).expect("part") as u32);
    let world_from = |p: PartId| truth.parts.iter().find(|(q, _, _)| *q == p).expect("every part is somewhere").1;
    let inserted_by = |part: PartId| {
        asm.tree.node_weights().find_map(|node| match node {
            TreeNode::Subproduct { mate, .. } if mate.inserted.part == part => {
                asm.part_type(part).map(|ty| ty.feature(mate.inserted.feature).normal)
            }
            _ => None,
        })
    };
    let base = id(base);
    let mut worst = (0.0f64, 0.0f64, String::new());
    for (i, p) in asm.parts.iter().enumerate() {
        let part = PartId(i as u32);
        let actual = world_from(base).inverse() * world_from(part);
        let mated = asm.owner_from_part(base, part);
        let error = mated.inverse() * actual;
        let tilt = match inserted_by(part) {
            Some(normal) => (error.rotation * normal).angle(&normal),
            None => error.rotation.angle(),
        };
        if error.translation.vector.norm() > worst.0 {
            worst.2 = p.name.clone();
        }
        worst.0 = worst.0.max(error.translation.vector.norm());
        worst.1 = worst.1.max(tilt);
    }
    worst
}

#[test]
fn the_radio_is_assembled_within_2_mm_and_2_degrees_on_seeds_1_to_20() {
    let program = load("programs/radio.asm");
    let failures: Vec<String> = (1..=20u64)
        .into_par_iter()
        .filter_map(|seed| {
            let (report, sim) = simulate(&program, seed, "");
            if let Some(f) = report.failure() {
                return Some(format!("seed {seed}: {f}"));
            }
            let truth = sim.truth().expect("truth");
            if truth.bodies.len() != 1 {
                return Some(format!("seed {seed}: {} products remain, not one", truth.bodies.len()));
            }
            if truth.parts.iter().any(|(_, _, held)| *held) {
                return Some(format!("seed {seed}: a part is still in the gripper"));
            }
            let (distance, angle, part) = worst_mate_error(&program, &sim, "case");
            (distance > 0.002 || angle > 2f64.to_radians()).then(|| {
                format!(
                    "seed {seed}: a part ({part} the farthest) is {:.2} mm and {:.2} deg off its mate",
                    distance * 1e3,
                    angle.to_degrees()
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn with_slips_and_missed_detections_recovery_completes_at_least_18_of_20_runs_and_no_part_is_lost() {
    use skillasm::report::trace::Event;
    let program = load("programs/radio.asm");
    let faults = "grasp_slip=0.2,detect_fail=0.2";
    let runs: Vec<(u64, bool, Vec<String>, usize)> = (1..=20u64)
        .into_par_iter()
        .map(|seed| {
            let options =
                SimOptions { seed, faults: Faults::parse(faults).expect("faults parse"), ..SimOptions::default() };
            let exec = ExecOptions::new(Coordination::Coordinated, seed, "coordinated", faults);
            let mut last_parts = None;
            let mut recovered = 0;
            let mut sink = |e: &Event| match e {
                Event::Parts { parts, .. } => last_parts = Some(parts.clone()),
                Event::Leave { outcome: skillasm::report::trace::Outcome::Failed { .. }, .. } => recovered += 1,
                _ => {}
            };
            let (report, sim) = run_on_sim(&program, options, &exec, &mut sink);
            let mut problems = Vec::new();
            let truth = sim.truth().expect("truth");
            let parts = last_parts.unwrap_or_default();
            for (i, part) in program.asm.parts.iter().enumerate() {
                let Some(recorded) = parts.iter().find(|p| p.name == part.name) else {
                    problems.push(format!("seed {seed}: `{}` is missing from the last parts record", part.name));
                    continue;
                };
                let (_, pose, held) = truth.parts.iter().find(|(p, _, _)| p.0 as usize == i).expect("every part");
                let where_now = pose.translation.vector;
                let recorded_at = nalgebra::Vector3::new(recorded.pose[0], recorded.pose[1], recorded.pose[2]);
                if !recorded.pose.iter().all(|v| v.is_finite()) || (where_now - recorded_at).norm() > 1e-9 {
                    problems.push(format!("seed {seed}: `{}` is not where the record says", part.name));
                }
                if *held != recorded.held {
                    problems
                        .push(format!("seed {seed}: `{}` held {held} but recorded held {}", part.name, recorded.held));
                }
            }
            if report.failure().is_none() && truth.parts.iter().any(|(_, _, held)| *held) {
                problems.push(format!("seed {seed}: completed with a part in the gripper"));
            }
            if let Some(f) = report.failure() {
                // A failed run names the state it stopped in.
                if !f.to_string().contains('>') {
                    problems.push(format!("seed {seed}: the failure names no state path: {f}"));
                }
            }
            (seed, report.failure().is_none(), problems, recovered)
        })
        .collect();
    let problems: Vec<&String> = runs.iter().flat_map(|r| &r.2).collect();
    assert!(problems.is_empty(), "{problems:#?}");
    let failed_states: usize = runs.iter().map(|r| r.3).sum();
    assert!(failed_states >= 20, "only {failed_states} failed states over 20 runs: are the faults injected?");
    let completed = runs.iter().filter(|r| r.1).count();
    assert!(
        completed >= 18,
        "only {completed} of 20 runs completed: {:?}",
        runs.iter().filter(|r| !r.1).map(|r| r.0).collect::<Vec<_>>()
    );
}

#[test]
fn an_object_nobody_modelled_is_picked_lifted_and_put_back_where_it_stood() {
    let program = load("programs/duck.asm");
    let fresh = program.setup(On::Simulator(SimOptions::default())).expect("sim");
    let (_, stood, _) = fresh.truth().expect("truth").objects[0];
    let runs = simulate_seeds(&program, 8);
    let completed = runs.iter().filter(|(_, failure, _, _)| failure.is_none()).count();
    let failures: Vec<String> =
        runs.iter().filter_map(|(seed, f, _, _)| f.as_ref().map(|f| format!("seed {seed}: {f}"))).collect();
    // Seed 1 finds no place to view the duck from. Of the pinches that close, the duck's
    // marginal ones (it turns in the fingers about the pinch's axis) go one way or the other on
    // sub-millimetre differences: 27 of seeds 1 to 36 complete, and 6 or 7 of these eight.
    assert!(completed >= 6, "{completed} of 8 runs completed:\n{}", failures.join("\n"));
    // On physics the pinch pushes the duck as the fingers close, and it turns and slides
    // between them; P.U lets it go 2 cm above where it stood. So it lands near where it stood,
    // not on it: upright within 15 degrees and within 4 cm (the thesis's success, not its
    // success with precision, which asks 1 cm and 30 degrees), resting on the table; but for
    // at most one of the runs that completed (seed 5 today, let go turned in the fingers,
    // falls over).
    let mut ends = Vec::new();
    for (seed, _, _, sim) in runs.iter().filter(|(_, failure, _, _)| failure.is_none()) {
        let (_, now, held) = sim.truth().expect("truth").objects[0];
        assert!(!held, "seed {seed}: the duck is still in the gripper");
        let moved = now.translation.vector - stood.translation.vector;
        let tilt = (now.rotation * skillasm::geom::Vec3::z()).angle(&skillasm::geom::Vec3::z());
        ends.push((*seed, moved.xy().norm() * 1e3, moved.z * 1e3, tilt.to_degrees()));
    }
    let far: Vec<_> = ends.iter().filter(|(_, xy, z, tilt)| *xy >= 40.0 || z.abs() >= 2.0 || *tilt >= 15.0).collect();
    assert!(far.len() <= 1, "(seed, mm away, mm up, deg tilted): {far:.1?} of {ends:.1?}");
    for (seed, failure, succeeded, _) in &runs {
        if failure.is_none() {
            let order =
                ["ObserveObject", "SynthesizeGrasp", "CloseGripper", "LiftObject", "PlaceBack", "ReleaseObject"];
            assert!(
                passes_through(succeeded, &order),
                "seed {seed}: the trace misses a state of the pick: {succeeded:?}"
            );
        }
    }
}

#[test]
fn a_light_roll_is_tracked_grasped_lifted_and_put_back_standing() {
    let program = load("programs/roll.asm");
    let runs = simulate_seeds(&program, 4);
    for (seed, failure, succeeded, sim) in &runs {
        assert!(failure.is_none(), "seed {seed}: {failure:?}");
        let (_, pose, held) = sim.truth().expect("truth").objects[0];
        assert!(!held, "seed {seed}: the roll is still in the gripper");
        let tilt = (pose.rotation * skillasm::geom::Vec3::z()).angle(&skillasm::geom::Vec3::z());
        assert!(tilt < 2f64.to_radians(), "seed {seed}: the roll ended tilted {:.0} deg", tilt.to_degrees());
        let moved = (pose.translation.vector.xy() - skillasm::geom::Vec3::new(0.85, 0.1, 0.0).xy()).norm();
        assert!(moved < 0.01, "seed {seed}: the roll ended {:.1} mm from where it stood", moved * 1e3);
        let order =
            ["EstimateObject", "PreGraspPhase", "GraspMotionPhase", "ForceClosurePhase", "LiftObject", "PlaceBack"];
        assert!(passes_through(succeeded, &order), "seed {seed}: the trace misses a phase: {succeeded:?}");
    }
}

#[test]
fn the_closed_loop_experiment_runs_every_method_and_size_and_writes_its_table() {
    let mut sources = skillasm::diag::SourceMap::new();
    let (model, _) = skillasm::robot::load_builtin(&mut sources);
    let model = model.expect("the built-in robot");
    let done = std::sync::atomic::AtomicUsize::new(0);
    let trials = skillasm::experiment::closed_loop(&model, 1, 7, Default::default(), &|| {
        done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .expect("the experiment runs");
    assert_eq!(trials.len(), 9);
    assert_eq!(done.load(std::sync::atomic::Ordering::Relaxed), 9);
    let rates = skillasm::experiment::rates(&trials);
    assert_eq!(rates.len(), 9);
    assert!(rates.iter().all(|(_, _, ok, n)| *n == 1 && *ok <= 1));
    let closed: usize =
        rates.iter().filter(|r| r.0 == skillasm::skills::tracked::Tracking::ClosedLoop).map(|r| r.2).sum();
    assert!(closed >= 2, "the closed loop grasped {closed} of 3 rolls: {trials:?}");
    for t in trials.iter().filter(|t| !t.success) {
        assert!(t.failure.as_deref().is_some_and(|f| !f.is_empty()), "a failed trial says why: {t:?}");
    }
    let csv = skillasm::experiment::csv(&trials);
    assert_eq!(csv.lines().count(), 10);
    let svg = skillasm::experiment::svg(&rates);
    assert!(svg.starts_with("<svg") && svg.matches("<title>").count() == 9);
}

/// The summary of a recorded trace, as `run` prints it, against its golden file.
#[test]
fn the_sample_trace_summary_matches_its_golden_file() {
    use skillasm::report::{StepOutcome, Summary, trace};
    let text = std::fs::read_to_string("tests/data/report/sample.trace.jsonl").expect("the sample trace");
    let events = trace::parse(&text).expect("the sample trace parses");
    let s = Summary::from_events(&events).expect("summary");
    golden::check("tests/data/report/sample.summary.txt", &s.render_text());
    // The sample fails in step 3 after recovered failures in steps 1 and 2.
    assert_eq!(
        s.steps.iter().map(|st| (st.failures, st.outcome == StepOutcome::Succeeded)).collect::<Vec<_>>(),
        [(1, true), (1, true), (2, false), (0, false), (0, false), (0, false)]
    );
    let f = s.failure.expect("failure");
    assert_eq!(f.path, ["step 3 P.R body", "MoveToPrePlace", "MoveJointGoal"]);
}

#[test]
fn with_the_scanners_switched_off_the_radio_fails_cleanly_at_its_first_motion_instead_of_bumping() {
    use skillasm::report::trace::Event;
    let program = load("programs/radio.asm");
    let mut bumps = 0;
    let mut localized = 0;
    let (report, sim) = simulate_traced(&program, 2, "lidar_off", &mut |e| match e {
        Event::Bump { .. } => bumps += 1,
        Event::Localized { estimate: Some(_), .. } => localized += 1,
        _ => {}
    });
    let failure = report.failure().expect("a blind base cannot go on");
    assert_eq!(failure.kind, skillasm::skills::hsm::FailureKind::Lost, "{failure}");
    assert!(failure.reason.contains("cannot localize") && failure.reason.contains("switched off"), "{failure}");
    assert_eq!((bumps, localized), (0, 0));
    assert!(sim.truth().expect("truth").base_bumps.is_empty());
    // It stopped at its first pick (the first thing that needs to know where the base is).
    assert_eq!(report.steps.len(), 1);
    assert!(failure.path.iter().any(|s| s == "GraspStrategy" || s == "MoveJointGoal"), "{:?}", failure.path);
}

#[test]
fn a_robot_without_scanners_runs_on_odometry_and_its_summary_says_so_once() {
    use skillasm::report::summary::Summary;
    let mut program = load("programs/radio.asm");
    program.robot.lidars.clear();
    let mut events = Vec::new();
    let options = SimOptions { seed: 1, noise: skillasm::backend::sim::Noise::NONE, ..SimOptions::default() };
    let exec = ExecOptions::new(Coordination::Coordinated, 1, "coordinated", "");
    let (report, _) = run_on_sim(&program, options, &exec, &mut |e| events.push(e.clone()));
    assert!(report.failure().is_none(), "{:?}", report.failure());
    assert_eq!(report.localizations, 0);
    let text = Summary::from_events(&events).expect("summary").render_text();
    assert_eq!(text.matches("no laser scanner: the base ran on odometry alone").count(), 1, "{text}");
}

#[test]
fn localized_runs_of_the_radio_keep_the_belief_within_a_centimetre_of_the_truth_and_never_bump() {
    use skillasm::report::trace::Event;
    let program = load("programs/radio.asm");
    let experiment = skillasm::backend::sim::Noise { base_scale: 0.03, base_heading_per_m: 0.02, ..Default::default() };
    let results: Vec<(u64, Option<String>, Vec<f64>, usize)> = (1..=4u64)
        .into_par_iter()
        .map(|seed| {
            let mut errors = Vec::new();
            let mut bumps = 0;
            let options = SimOptions { seed, noise: experiment, ..SimOptions::default() };
            let exec = ExecOptions::new(Coordination::Coordinated, seed, "coordinated", "");
            let (report, _) = run_on_sim(&program, options, &exec, &mut |e| match e {
                Event::Localized { estimate: Some(b), truth: Some(t), .. } => {
                    errors.push((b[0] - t[0]).hypot(b[1] - t[1]));
                }
                Event::Bump { .. } => bumps += 1,
                _ => {}
            });
            (seed, report.failure().map(|f| f.to_string()), errors, bumps)
        })
        .collect();
    for (seed, failure, errors, bumps) in results {
        assert_eq!(bumps, 0, "seed {seed} bumped");
        assert!(failure.is_none(), "seed {seed}: {failure:?}");
        assert!(errors.len() > 20, "seed {seed} localized {} times", errors.len());
        let worst = errors.iter().copied().fold(0.0, f64::max);
        assert!(worst < 0.01, "seed {seed}: belief {:.1} mm off", worst * 1e3);
    }
}

#[test]
fn a_base_driven_into_the_table_stops_there_with_a_collision_naming_it_how_deep_and_when() {
    use skillasm::backend::Fault;
    use skillasm::planning::Trajectory;
    let program = load("programs/radio.asm");
    let options = SimOptions { noise: skillasm::backend::sim::Noise::NONE, ..SimOptions::default() };
    let mut sim = program.setup(On::Simulator(options)).expect("sim");
    let start = sim.configuration();
    let mut end = start.clone();
    end[0] += 1.0;
    // 1 m along x in 4 s: the base (0.3 m ahead of its centre) meets the table's edge (x = 0.6)
    // after 1.2 s, and the 1 mm it must go deeper takes one 20 ms step at 0.25 m/s.
    let fault = sim.follow(&Trajectory::sampled(vec![start, end], 4.0)).expect_err("the table is in the way");
    let Fault::Collision { link, into, depth_mm, t_s, .. } = fault else { panic!("{fault:?}") };
    assert_eq!((link.as_str(), into.as_str()), ("the base", "the table"));
    assert!(depth_mm > 1.0 && depth_mm < 6.0, "{depth_mm} mm");
    assert!((t_s - 1.2).abs() < 0.05, "{t_s} s");
    let truth = sim.truth().expect("truth");
    assert!(truth.base[0] < 0.306, "the base went on to x = {}", truth.base[0]);
    assert_eq!(truth.base_bumps.len(), 1);
    assert_eq!(sim.now_s(), t_s, "the clock stops with the base");
}

#[test]
fn a_radio_whose_case_weighs_5_kg_fails_cleanly_at_its_first_pick() {
    // 2 mu F = 20 N at the built-in gripper's 20 N and mu 0.5 lifts 2 kg; the 120 g case of
    // the radio rises with the fingers, a 5 kg one (49 N) slips out of them as the arm lifts,
    // and the fingers close on nothing.
    let heavy = load("tests/data/plan/heavy_case.asm");
    for seed in [1, 2] {
        let (report, _, sim) = simulate_states(&heavy, seed);
        let failure = report.failure().map(|f| f.to_string()).unwrap_or_default();
        assert!(
            failure.starts_with("step 1 P.R case > GraspObject > LiftObject: the part slipped out lifting it"),
            "seed {seed}: {failure}"
        );
        let truth = sim.truth().expect("truth");
        let why = truth.last_miss.unwrap_or_default();
        assert!(why.starts_with("`case` (5.00 kg) slipped out of the fingers at "), "seed {seed}: {why}");
        // The case stays on the table, not in the hand.
        let (_, pose, held) = truth.parts[0];
        assert!(!held && (pose.translation.z - 0.79).abs() < 1e-3, "seed {seed}: {pose:?} {held}");
    }
    // The trace carries the simulator's truth of the slip beside the skill's reading, and the
    // summary says it under the failure.
    let mut events = Vec::new();
    simulate_traced(&heavy, 1, "", &mut |e| events.push(e.clone()));
    let text = skillasm::report::Summary::from_events(&events).expect("summary").render_text();
    assert!(text.contains("\n  (the simulator saw the last closing miss: `case` (5.00 kg) slipped out"), "{text}");
}

#[test]
fn a_slot_that_swallows_the_fingers_with_the_part_is_refused_at_the_insert_pose() {
    // The speaker sinks all of its 3 cm into a case opening only 2 mm wider than it: closed on
    // it, either finger would go into the case's walls. The planner checks the hand as it
    // holds the part (closed to the grasp's width), so no grasp is valid at the insert pose,
    // and the step says which link hits what.
    let tight = load("tests/data/plan/tight_slot.asm");
    let (report, _) = simulate(&tight, 1, "");
    let failure = report.failure().map(|f| f.to_string()).unwrap_or_default();
    assert!(failure.starts_with("step 2 P.I speaker > PlanPlatformLocations: no grasp of `speaker`"), "{failure}");
    assert!(failure.contains("no valid configuration at the place pose"), "{failure}");
    assert!(
        failure.contains("link `finger_left` with `case`") || failure.contains("link `finger_right` with `case`"),
        "{failure}"
    );
}
