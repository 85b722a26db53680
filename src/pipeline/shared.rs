//! Many programs planned on the dry-run robot at once, the steps they begin with alike run
//! once: `skillasm sequence` plans its candidates so. The candidates of a k-best search share
//! long beginnings (the twelve-part product's first five share their first two steps, and
//! pairs of them their first five), and a dry run is deterministic, so the run of a shared
//! beginning is the same in each. The run forks where the programs part: the robot (a
//! [`SimRobot`], world and physics) and the skills' state ([`exec::Carry`]) are cloned, and
//! each branch goes on in parallel. Every verdict is bit for bit what [`plan_source`] gives
//! for its program alone (a test holds it to that).
//!
//! Programs share a beginning only when everything but their steps is the same: the same
//! text around the steps (parts, world, robot lines) and the same number of nodes in the
//! assembly tree (parts are its first nodes and each `P.I` adds the next, so equal steps make
//! equal nodes).

use super::run::{On, Program, Verdict, plan_source};
use crate::backend::sim::SimRobot;
use crate::exec::{self, Carry, ExecOptions};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

/// Plans every text of `texts` as if it were the file `path` (its library and world resolve
/// from there) on the dry-run robot, as [`plan_source`] plans one; `done` is called as each
/// verdict is known. Verdicts in the order of `texts`.
pub fn plan_sources(path: &Path, texts: &[&str], options: &ExecOptions, done: &(dyn Fn() + Sync)) -> Vec<Verdict> {
    let out: Mutex<Vec<Option<Verdict>>> = Mutex::new(vec![None; texts.len()]);
    let settle = |k: usize, verdict: Verdict| {
        out.lock().expect("no planner panics while holding it")[k] = Some(verdict);
        done();
    };
    // Each text checked and built; those that do not get their verdict from plan_source.
    let mut programs: Vec<Option<(Program, String)>> = Vec::with_capacity(texts.len());
    for (k, text) in texts.iter().enumerate() {
        let checked = super::check_source(path, text.as_bytes().to_vec());
        let frame = frame_of(&checked, text);
        match (checked.has_errors(), frame, checked.into_program()) {
            (false, Some(frame), Ok((program, _))) if exec::steps_of(&program.asm).is_ok() => {
                programs.push(Some((program, frame)))
            }
            _ => {
                programs.push(None);
                settle(k, plan_source(path, text, options));
            }
        }
    }
    // Programs that may share their beginnings, by their frame.
    let mut families: Vec<Vec<usize>> = Vec::new();
    for k in 0..programs.len() {
        let Some((_, frame)) = &programs[k] else { continue };
        match families.iter_mut().find(|f| programs[f[0]].as_ref().is_some_and(|(_, other)| other == frame)) {
            Some(family) => family.push(k),
            None => families.push(vec![k]),
        }
    }
    let programs: Vec<Option<Program>> = programs.into_iter().map(|p| p.map(|(program, _)| program)).collect();
    let planner = Planner { programs: &programs, options, settle: &settle };
    rayon::scope(|s| {
        for family in families {
            let planner = &planner;
            s.spawn(move |_| planner.family(family));
        }
    });
    let verdicts = out.into_inner().expect("no planner panicked");
    verdicts.into_iter().map(|v| v.expect("every program gets a verdict")).collect()
}

/// The text of a checked program around its steps, and the size of its assembly tree: what
/// programs that share a beginning must have alike. `None` when it did not check.
fn frame_of(checked: &super::Checked, text: &str) -> Option<String> {
    let asm = checked.assembly.as_ref()?;
    let mut frame = String::with_capacity(text.len());
    let mut from = 0;
    for step in &asm.steps {
        let (start, end) = (step.span.start as usize, step.span.end as usize);
        frame.push_str(text.get(from..start)?);
        from = end;
    }
    frame.push_str(text.get(from..)?);
    Some(format!("{} nodes\n{frame}", asm.tree.node_count()))
}

struct Planner<'a> {
    programs: &'a [Option<Program>],
    options: &'a ExecOptions,
    settle: &'a (dyn Fn(usize, Verdict) + Sync),
}

impl Planner<'_> {
    fn program(&self, k: usize) -> &Program {
        self.programs[k].as_ref().expect("only programs that built are planned")
    }

    /// Programs of one frame, from their start.
    fn family(&self, members: Vec<usize>) {
        let first = self.program(members[0]);
        let set_up = first.setup(On::DryRun).and_then(|mut robot| {
            let carry = exec::begin(&first.robot, &first.asm, &first.texts, &mut robot, self.options, &mut |_| {})?;
            Ok((carry, robot))
        });
        match set_up {
            Ok((carry, robot)) => self.grow(members, 0, carry, robot),
            Err(e) => {
                for k in members {
                    (self.settle)(k, Verdict::CannotRun(e.to_string()));
                }
            }
        }
    }

    /// Runs `members`, which share their first `depth` steps (run into `carry` and `robot`),
    /// to their ends: one run while they go alike, a fork where they part.
    fn grow(&self, mut members: Vec<usize>, mut depth: usize, mut carry: Carry, mut robot: SimRobot) {
        loop {
            let (ended, going): (Vec<usize>, Vec<usize>) =
                members.iter().partition(|&&k| self.program(k).texts.len() == depth);
            for k in ended {
                self.settle_from(k, &carry, &robot);
            }
            let mut parts = parted(going, |k| &self.program(k).texts[depth]);
            match parts.len() {
                0 => return,
                1 => members = parts.pop().expect("one"),
                _ => {
                    let last = parts.pop().expect("more than one");
                    rayon::scope(|s| {
                        for part in parts {
                            let (carry, robot) = (carry.clone(), robot.clone());
                            s.spawn(move |_| self.grow(part, depth, carry, robot));
                        }
                        self.grow(last, depth, carry, robot);
                    });
                    return;
                }
            }
            carry = self.step(&members, depth, carry, &mut robot);
            depth += 1;
            if carry.failed() {
                for &k in &members {
                    self.settle_from(k, &carry, &robot);
                }
                return;
            }
        }
    }

    /// Step `depth` (0-based) of every one of `members`, which all have it alike.
    fn step(&self, members: &[usize], depth: usize, carry: Carry, robot: &mut SimRobot) -> Carry {
        let program = self.program(members[0]);
        let steps = exec::steps_of(&program.asm).expect("only programs whose steps compile are planned here");
        let step = steps.into_iter().nth(depth).expect("a program has a step for each of its texts");
        let interrupt = AtomicBool::new(false);
        let (model, asm, texts) = (&program.robot, &program.asm, &program.texts);
        exec::run_one(carry, model, asm, (depth, step), texts, robot, self.options, &interrupt, &mut |_| {})
    }

    /// The verdict of program `k`, whose run ended at `carry` on `robot`.
    fn settle_from(&self, k: usize, carry: &Carry, robot: &SimRobot) {
        let report = exec::finish(carry.clone(), &mut robot.clone(), &mut |_| {});
        (self.settle)(k, Verdict::Planned(report));
    }
}

/// `members` in groups of the same `key`, each in the order of its first member.
fn parted<'k>(members: Vec<usize>, key: impl Fn(usize) -> &'k String) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for k in members {
        match groups.iter_mut().find(|g| key(g[0]) == key(k)) {
            Some(group) => group.push(k),
            None => groups.push(vec![k]),
        }
    }
    groups
}
