//! Many programs planned on the dry-run robot at once, the steps they begin with alike run
//! once: `skillasm sequence` plans its candidates so. The candidates of a k-best search share
//! long beginnings (the twelve-part product's first five share their first two steps, and
//! pairs of them their first five), and a dry run is deterministic, so the run of a shared
//! beginning is the same in each. The run forks where the programs part: the robot (a
//! [`SimRobot`], world and physics) and the skills' state ([`exec::Carry`]) are cloned, and
//! each branch goes on in parallel, a step at a time, the branch with the most steps left
//! first. Every verdict is bit for bit what [`plan_source`] gives for its program alone (a
//! test holds it to that).
//!
//! [`SharedPlans`] knows every program from the start and plans them a batch at a time: where
//! a program of a later batch parts from the ones planned, the run is kept there (or the
//! verdict, when the shared steps failed), so that the later batch begins from it.
//!
//! Programs share a beginning only when everything but their steps is the same: the same
//! text around the steps (parts, world, robot lines) and the same number of nodes in the
//! assembly tree (parts are its first nodes and each `P.I` adds the next, so equal steps make
//! equal nodes).

use super::run::{On, Program, Verdict, plan_source};
use crate::backend::sim::SimRobot;
use crate::exec::{self, Carry, ExecOptions, StepToRun};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

/// Plans every text of `texts` as if it were the file `path` (its library and world resolve
/// from there) on the dry-run robot, as [`plan_source`] plans one; `done` is called as each
/// verdict is known. Verdicts in the order of `texts`.
pub fn plan_sources(path: &Path, texts: &[&str], options: &ExecOptions, done: &(dyn Fn() + Sync)) -> Vec<Verdict> {
    let plans = SharedPlans::new(path, texts, options);
    let all: Vec<usize> = (0..texts.len()).collect();
    plans.plan(&all, done)
}

/// Programs of one path, planned on the dry-run robot a batch at a time (see the module).
pub struct SharedPlans<'a> {
    path: &'a Path,
    texts: Vec<&'a str>,
    options: &'a ExecOptions,
    /// Each text checked, built and compiled: the program, its frame and its steps' machines;
    /// `None` when it did not check, build or compile (such a program is planned alone, for
    /// plan_source's verdict).
    programs: Vec<Option<Built>>,
    /// The programs with a verdict.
    settled: Mutex<Vec<bool>>,
    /// Runs kept where a program not planned yet parts from those planned, by where: the
    /// steps run and the first program that begins with them.
    kept: Mutex<HashMap<(usize, usize), Kept>>,
}

struct Built {
    program: Program,
    frame: String,
    steps: Vec<StepToRun>,
}

#[derive(Clone)]
enum Kept {
    Going(Box<(Carry, SimRobot)>),
    /// The last of the steps run failed: every program that begins so fails there.
    Failed(Verdict),
}

impl<'a> SharedPlans<'a> {
    pub fn new(path: &'a Path, texts: &[&'a str], options: &'a ExecOptions) -> Self {
        let programs = texts
            .iter()
            .map(|text| {
                let checked = super::check_source(path, text.as_bytes().to_vec());
                let frame = frame_of(&checked, text)?;
                let (program, _) = checked.into_program().ok()?;
                let steps = exec::steps_of(&program.asm).ok()?;
                Some(Built { program, frame, steps })
            })
            .collect();
        SharedPlans {
            path,
            texts: texts.to_vec(),
            options,
            programs,
            settled: Mutex::new(vec![false; texts.len()]),
            kept: Mutex::new(HashMap::new()),
        }
    }

    /// Plans the programs `batch` (indices into the texts), each from the deepest run kept
    /// that it begins with; `done` is called as each verdict is known. Verdicts in the order
    /// of `batch`.
    pub fn plan(&self, batch: &[usize], done: &(dyn Fn() + Sync)) -> Vec<Verdict> {
        let out: Mutex<HashMap<usize, Verdict>> = Mutex::new(HashMap::new());
        let settle = |k: usize, verdict: Verdict| {
            out.lock().expect("no planner panics holding it").insert(k, verdict);
            self.settled.lock().expect("no planner panics holding it")[k] = true;
            done();
        };
        // Each member from where it may resume: a kept run (or verdict), else its start.
        let mut starts: Vec<((usize, usize), Vec<usize>)> = Vec::new();
        for &k in batch {
            if self.programs[k].is_none() {
                settle(k, plan_source(self.path, self.texts[k], self.options));
                continue;
            }
            let kept = self.kept.lock().expect("no planner panics holding it");
            let at = (1..=self.len(k)).rev().map(|d| (d, self.first_alike(k, d))).find(|at| kept.contains_key(at));
            if let Some(Kept::Failed(verdict)) = at.and_then(|at| kept.get(&at)) {
                let verdict = verdict.clone();
                drop(kept);
                settle(k, verdict);
                continue;
            }
            let at = at.unwrap_or((0, self.first_alike(k, 0)));
            match starts.iter_mut().find(|(start, _)| *start == at) {
                Some((_, members)) => members.push(k),
                None => starts.push((at, vec![k])),
            }
        }
        let planner = Planner { plans: self, batch, settle: &settle, waiting: Mutex::new(Vec::new()) };
        rayon::scope(|s| {
            for ((depth, first), members) in starts {
                let planner = &planner;
                s.spawn(move |s| planner.resume(s, members, depth, first));
            }
        });
        let mut out = out.into_inner().expect("no planner panicked");
        batch.iter().map(|k| out.remove(k).expect("every program of the batch gets a verdict")).collect()
    }

    fn built(&self, k: usize) -> &Built {
        self.programs[k].as_ref().expect("only programs that built are planned together")
    }

    fn program(&self, k: usize) -> &Program {
        &self.built(k).program
    }

    fn len(&self, k: usize) -> usize {
        self.program(k).texts.len()
    }

    /// Whether programs `a` and `b` have the same frame and the same first `depth` steps.
    fn alike(&self, a: usize, b: usize, depth: usize) -> bool {
        match (&self.programs[a], &self.programs[b]) {
            (Some(a), Some(b)) => {
                let (ta, tb) = (&a.program.texts, &b.program.texts);
                a.frame == b.frame && ta.len() >= depth && tb.len() >= depth && ta[..depth] == tb[..depth]
            }
            _ => false,
        }
    }

    /// The first program that begins with program `k`'s first `depth` steps: the name of
    /// that beginning.
    fn first_alike(&self, k: usize, depth: usize) -> usize {
        (0..k).find(|&j| self.alike(j, k, depth)).unwrap_or(k)
    }

    /// Whether a program outside `batch` and without a verdict begins with `member`'s first
    /// `depth` steps and has no step `depth` alike: it will want the run kept here.
    fn wanted_later(&self, batch: &[usize], member: usize, depth: usize) -> bool {
        let settled = self.settled.lock().expect("no planner panics holding it");
        (0..self.texts.len()).any(|j| {
            !settled[j] && !batch.contains(&j) && self.alike(j, member, depth) && !self.alike(j, member, depth + 1)
        })
    }

    fn keep(&self, member: usize, depth: usize, kept: Kept) {
        let at = (depth, self.first_alike(member, depth));
        self.kept.lock().expect("no planner panics holding it").entry(at).or_insert(kept);
    }
}

/// What program text is around a checked program's steps, and the size of its assembly tree:
/// what programs that share a beginning must have alike. `None` when it did not check.
fn frame_of(checked: &super::Checked, text: &str) -> Option<String> {
    if checked.has_errors() {
        return None;
    }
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

struct Planner<'p, 'a> {
    plans: &'p SharedPlans<'a>,
    batch: &'p [usize],
    settle: &'p (dyn Fn(usize, Verdict) + Sync),
    /// The branches waiting for their next step.
    waiting: Mutex<Vec<Branch>>,
}

/// Programs that begin alike for `depth` steps, run that far.
struct Branch {
    members: Vec<usize>,
    depth: usize,
    run: Box<(Carry, SimRobot)>,
}

impl Planner<'_, '_> {
    fn program(&self, k: usize) -> &Program {
        self.plans.program(k)
    }

    /// `members`, which begin like program `first` for `depth` steps, from the run kept there
    /// (or from their start, at depth 0).
    fn resume<'s>(&'s self, s: &rayon::Scope<'s>, members: Vec<usize>, depth: usize, first: usize) {
        let kept = self.plans.kept.lock().expect("no planner panics holding it").get(&(depth, first)).cloned();
        let run = match kept {
            Some(Kept::Going(run)) => Ok(run),
            Some(Kept::Failed(_)) => unreachable!("a failed beginning settles its programs at once"),
            None => self.begin(first).map(Box::new),
        };
        match run {
            Ok(run) => self.wait(s, Branch { members, depth, run }),
            Err(why) => {
                for k in members {
                    (self.settle)(k, Verdict::CannotRun(why.clone()));
                }
            }
        }
    }

    /// The dry run of program `first` set up, before its first step.
    fn begin(&self, first: usize) -> Result<(Carry, SimRobot), String> {
        let program = self.program(first);
        let options = self.plans.options;
        let set_up = program.setup(On::DryRun).and_then(|mut robot| {
            let carry = exec::begin(&program.robot, &program.asm, &program.texts, &mut robot, options, &mut |_| {})?;
            Ok((carry, robot))
        });
        set_up.map_err(|e| e.to_string())
    }

    /// Puts `branch` with those waiting for a step, and a job on the pool that runs the step
    /// most wanted then: one job for each branch waiting, so every branch gets its step.
    fn wait<'s>(&'s self, s: &rayon::Scope<'s>, branch: Branch) {
        self.waiting.lock().expect("no planner panics holding it").push(branch);
        s.spawn(move |s| {
            let next = self.most_wanted();
            self.advance(s, next);
        });
    }

    /// Takes the waiting branch with the most steps left (of its longest member; then of most
    /// members, then first in the batch). The steps of the branches are scheduled one at a
    /// time so, longest first: a branch left to run alone at the end keeps a core idle, and
    /// where the candidates fail is not known before they run. What runs when never changes a
    /// verdict, every branch's run being its own.
    fn most_wanted(&self) -> Branch {
        let mut waiting = self.waiting.lock().expect("no planner panics holding it");
        let left = |b: &Branch| {
            let most = b.members.iter().map(|&k| self.program(k).texts.len()).max().unwrap_or(0);
            (most - b.depth, b.members.len(), std::cmp::Reverse(b.members[0]))
        };
        let best = (0..waiting.len()).max_by_key(|&i| left(&waiting[i])).expect("a job for every branch waiting");
        waiting.swap_remove(best)
    }

    /// Settles the members of `branch` that end where it stands, and runs the next step of the
    /// others: one run while they go alike, a fork where they part; the run is kept where a
    /// program of a later batch parts from them.
    fn advance<'s>(&'s self, s: &rayon::Scope<'s>, branch: Branch) {
        let Branch { members, depth, run } = branch;
        if self.plans.wanted_later(self.batch, members[0], depth) {
            self.plans.keep(members[0], depth, Kept::Going(run.clone()));
        }
        let (ended, going): (Vec<usize>, Vec<usize>) =
            members.iter().partition(|&&k| self.program(k).texts.len() == depth);
        if !ended.is_empty() {
            // Programs that end here alike have one verdict.
            let verdict = verdict_of(&run.0, &run.1);
            for k in ended {
                (self.settle)(k, verdict.clone());
            }
        }
        let mut parts = parted(going, |k| &self.program(k).texts[depth]);
        let Some(last) = parts.pop() else { return };
        if !parts.is_empty() {
            for members in parts {
                self.wait(s, Branch { members, depth, run: run.clone() });
            }
            self.wait(s, Branch { members: last, depth, run });
            return;
        }
        let members = last;
        let (carry, mut robot) = *run;
        let carry = self.step(&members, depth, carry, &mut robot);
        let depth = depth + 1;
        if carry.failed() {
            let verdict = verdict_of(&carry, &robot);
            self.plans.keep(members[0], depth, Kept::Failed(verdict.clone()));
            for &k in &members {
                (self.settle)(k, verdict.clone());
            }
            return;
        }
        self.wait(s, Branch { members, depth, run: Box::new((carry, robot)) });
    }

    /// Step `depth` (0-based) of every one of `members`, which all have it alike.
    fn step(&self, members: &[usize], depth: usize, carry: Carry, robot: &mut SimRobot) -> Carry {
        let built = self.plans.built(members[0]);
        let step = built.steps[depth].clone();
        let interrupt = AtomicBool::new(false);
        let (model, asm, texts) = (&built.program.robot, &built.program.asm, &built.program.texts);
        exec::run_one(carry, model, asm, (depth, step), texts, robot, self.plans.options, &interrupt, &mut |_| {})
    }
}

/// The verdict of a run that ended at `carry` on `robot`.
fn verdict_of(carry: &Carry, robot: &SimRobot) -> Verdict {
    Verdict::Planned(exec::finish(carry.clone(), &mut robot.clone(), &mut |_| {}))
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
