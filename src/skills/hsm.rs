//! Hierarchical state machines: a machine is a list of states, each a skill or a machine of
//! its own, with transitions on outcomes. By default a success goes to the next state (the
//! last one's succeeds the machine) and a failure fails the machine; recovery transitions
//! send given failures elsewhere, each at most a given number of times per run of the
//! machine. Every state entered and left is traced with its outcome.
//!
//! The runtime is generic over what states do ([`Execute`]) and the typed context they share,
//! so the same machines can be drawn ([`to_dot`]) without running anything; drawings see
//! only names and transitions ([`Drawable`]), so machines of different skill types are drawn
//! side by side.

/// Why a state failed, as a kind that transitions can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FailureKind {
    /// No solution exists for what was asked (no IK, no grasp, no viewing pose).
    Infeasible,
    /// A motion could not be planned in its budget.
    NoPath,
    /// Every alternative a state had was tried (all ranked grasps, say).
    Exhausted,
    /// The camera saw nothing.
    NotDetected,
    /// The gripper closed on nothing.
    Slipped,
    /// An insert jammed.
    Jammed,
    /// The robot (its base, a link or what it holds) ran into something and stopped.
    Collision,
    /// The base cannot tell where it is: no scan, or a scan that does not match the map.
    Lost,
    /// The robot model, the world or the program does not allow it at all.
    Unsupported,
    /// The user stopped the run.
    Interrupted,
}

/// A failure with a reason a person can act on, and where it happened (filled in by the
/// runtime: the path of states from the step down).
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub kind: FailureKind,
    pub reason: String,
    pub path: Vec<String>,
}

impl Failure {
    pub fn new(kind: FailureKind, reason: impl Into<String>) -> Failure {
        Failure { kind, reason: reason.into(), path: Vec::new() }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.join(" > "), self.reason)
    }
}

pub type Outcome = Result<(), Failure>;

/// Which outcomes a transition takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum On {
    Failure(FailureKind),
    /// Any failure but a lost base (`FailureKind::Lost`): no retry finds it again.
    AnyFailure,
}

/// Where a transition goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// The state with this index in the same machine.
    State(usize),
    Succeed,
    Fail,
}

/// A recovery transition: on `on`, go to `to`, at most `limit` times per run of the machine.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovery {
    pub on: On,
    pub to: Next,
    pub limit: u32,
}

/// A state: a skill, or a machine of its own.
#[derive(Clone, Debug, PartialEq)]
pub enum State<S> {
    Skill(S),
    Machine(Machine<S>),
}

/// One state of a machine, under the name the trace shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Node<S> {
    pub name: String,
    pub state: State<S>,
    pub recoveries: Vec<Recovery>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Machine<S> {
    pub name: String,
    pub nodes: Vec<Node<S>>,
}

impl<S> Machine<S> {
    /// States run one after the other.
    pub fn sequence(name: impl Into<String>, nodes: Vec<(String, State<S>)>) -> Machine<S> {
        Machine {
            name: name.into(),
            nodes: nodes.into_iter().map(|(name, state)| Node { name, state, recoveries: Vec::new() }).collect(),
        }
    }

    /// Adds a recovery transition from the state named `from` to the state named `to`.
    /// Panics on a name that is not a state of this machine: machines are built by the
    /// compiler, and a wrong name is a bug there.
    pub fn recover(mut self, from: &str, on: On, to: &str, limit: u32) -> Machine<S> {
        let target = self.index(to);
        let source = self.index(from);
        self.nodes[source].recoveries.push(Recovery { on, to: Next::State(target), limit });
        self
    }

    fn index(&self, name: &str) -> usize {
        self.nodes.iter().position(|n| n.name == name).unwrap_or_else(|| panic!("no state `{name}` in `{}`", self.name))
    }
}

/// What drawings need of a machine: its outline.
pub trait Drawable {
    /// The same states and transitions, without what the states run.
    fn outline(&self) -> Machine<()>;
}

impl<S> Drawable for Machine<S> {
    fn outline(&self) -> Machine<()> {
        Machine {
            name: self.name.clone(),
            nodes: self
                .nodes
                .iter()
                .map(|n| Node {
                    name: n.name.clone(),
                    state: match &n.state {
                        State::Skill(_) => State::Skill(()),
                        State::Machine(sub) => State::Machine(sub.outline()),
                    },
                    recoveries: n.recoveries.clone(),
                })
                .collect(),
        }
    }
}

/// What running states needs from the caller: doing a skill, and hearing about states
/// entered and left.
pub trait Execute<S> {
    fn execute(&mut self, skill: &S) -> Outcome;
    fn entered(&mut self, path: &[String]);
    fn left(&mut self, path: &[String], outcome: &Outcome);
    /// Checked before every state: `true` stops the run.
    fn interrupted(&self) -> bool {
        false
    }
}

/// Runs `machine`; `path` holds the names of the enclosing states and comes back as it was.
pub fn run<S>(machine: &Machine<S>, path: &mut Vec<String>, exec: &mut impl Execute<S>) -> Outcome {
    let mut uses: Vec<Vec<u32>> = machine.nodes.iter().map(|n| vec![0; n.recoveries.len()]).collect();
    let mut i = 0;
    loop {
        let node = &machine.nodes[i];
        path.push(node.name.clone());
        exec.entered(path);
        let outcome = if exec.interrupted() {
            Err(Failure::new(FailureKind::Interrupted, "stopped by the user"))
        } else {
            match &node.state {
                State::Skill(skill) => exec.execute(skill),
                State::Machine(sub) => run(sub, path, exec),
            }
        };
        let outcome = outcome.map_err(|mut f| {
            if f.path.is_empty() {
                f.path = path.clone();
            }
            f
        });
        exec.left(path, &outcome);
        path.pop();
        let next = match &outcome {
            Ok(()) => {
                if i + 1 < machine.nodes.len() {
                    Next::State(i + 1)
                } else {
                    Next::Succeed
                }
            }
            Err(f) if f.kind == FailureKind::Interrupted => Next::Fail,
            Err(f) => {
                let taken = node.recoveries.iter().enumerate().find(|(k, r)| {
                    let matches = match r.on {
                        // A base that cannot tell where it is stays lost whatever is retried.
                        On::AnyFailure => f.kind != FailureKind::Lost,
                        On::Failure(kind) => kind == f.kind,
                    };
                    matches && uses[i][*k] < r.limit
                });
                match taken {
                    Some((k, r)) => {
                        uses[i][k] += 1;
                        r.to
                    }
                    None => Next::Fail,
                }
            }
        };
        match next {
            Next::State(j) => i = j,
            Next::Succeed => return Ok(()),
            Next::Fail => return outcome,
        }
    }
}

/// An indented outline of machines: a line per state, nested states indented under their
/// machine, each recovery under the state it leaves (`on Jammed -> LocateObjectB, at most 3`).
pub fn to_text(machines: &[impl Drawable]) -> String {
    let mut out = String::new();
    for m in machines.iter().map(Drawable::outline) {
        out.push_str(&m.name);
        out.push('\n');
        outline(&m, 1, &mut out);
    }
    return out;

    fn outline(m: &Machine<()>, depth: usize, out: &mut String) {
        let pad = "  ".repeat(depth);
        for node in &m.nodes {
            out.push_str(&format!("{pad}{}\n", node.name));
            for r in &node.recoveries {
                let to = match r.to {
                    Next::State(j) => m.nodes[j].name.as_str(),
                    Next::Succeed => "success",
                    Next::Fail => "failure",
                };
                let on = match r.on {
                    On::AnyFailure => "any failure".to_string(),
                    On::Failure(kind) => format!("{kind:?}"),
                };
                out.push_str(&format!("{pad}  on {on} -> {to}, at most {}\n", r.limit));
            }
            if let State::Machine(sub) = &node.state {
                outline(sub, depth + 1, out);
            }
        }
    }
}

/// Graphviz DOT of machines: one cluster per machine, nested for sub-machines; solid edges
/// for success, dashed red ones for recoveries (labelled with the failure and the limit).
pub fn to_dot(machines: &[impl Drawable]) -> String {
    use std::fmt::Write;
    let mut out = String::from(
        "digraph hsm {\n  rankdir=LR;\n  compound=true;\n  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n",
    );
    let mut counter = 0usize;
    for m in machines.iter().map(Drawable::outline) {
        cluster(&m, &mut out, &mut counter, 1);
    }
    out.push_str("}\n");
    return out;

    /// Writes a machine's cluster; returns the ids of its first and last states.
    fn cluster(m: &Machine<()>, out: &mut String, counter: &mut usize, depth: usize) -> (String, String) {
        let pad = "  ".repeat(depth);
        *counter += 1;
        let _ = writeln!(out, "{pad}subgraph cluster_{} {{\n{pad}  label=\"{}\";", *counter, escape(&m.name));
        let mut ids = Vec::new();
        for node in &m.nodes {
            match &node.state {
                State::Skill(_) => {
                    *counter += 1;
                    let id = format!("s{}", *counter);
                    let _ = writeln!(out, "{pad}  {id} [label=\"{}\"];", escape(&node.name));
                    ids.push((id.clone(), id));
                }
                State::Machine(sub) => ids.push(cluster(sub, out, counter, depth + 1)),
            }
        }
        for w in ids.windows(2) {
            let _ = writeln!(out, "{pad}  {} -> {};", w[0].1, w[1].0);
        }
        for (k, node) in m.nodes.iter().enumerate() {
            for r in &node.recoveries {
                if let Next::State(j) = r.to {
                    let on = match r.on {
                        On::AnyFailure => "failed".to_string(),
                        On::Failure(kind) => format!("{kind:?}"),
                    };
                    let _ = writeln!(
                        out,
                        "{pad}  {} -> {} [style=dashed, color=\"#c0392b\", fontcolor=\"#c0392b\", label=\"{on} (max {})\"];",
                        ids[k].1, ids[j].0, r.limit
                    );
                }
            }
        }
        let _ = writeln!(out, "{pad}}}");
        let first = ids.first().map(|i| i.0.clone()).unwrap_or_default();
        let last = ids.last().map(|i| i.1.clone()).unwrap_or_default();
        (first, last)
    }

    fn escape(s: &str) -> String {
        s.replace('\\', "\\\\").replace('"', "\\\"")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Skills that fail a given number of times, then succeed.
    #[derive(Clone, Debug, PartialEq)]
    struct Flaky(&'static str, FailureKind);

    struct Recorder {
        failures_left: std::collections::HashMap<&'static str, u32>,
        log: Vec<String>,
    }

    impl Execute<Flaky> for Recorder {
        fn execute(&mut self, skill: &Flaky) -> Outcome {
            let left = self.failures_left.entry(skill.0).or_insert(0);
            if *left > 0 {
                *left -= 1;
                return Err(Failure::new(skill.1, format!("{} failed", skill.0)));
            }
            Ok(())
        }
        fn entered(&mut self, path: &[String]) {
            self.log.push(format!("> {}", path.join("/")));
        }
        fn left(&mut self, path: &[String], outcome: &Outcome) {
            self.log.push(format!("< {} {}", path.join("/"), if outcome.is_ok() { "ok" } else { "failed" }));
        }
    }

    fn skill(name: &'static str, kind: FailureKind) -> (String, State<Flaky>) {
        (name.to_string(), State::Skill(Flaky(name, kind)))
    }

    fn machine() -> Machine<Flaky> {
        let inner = Machine::sequence(
            "Grasp",
            vec![skill("Locate", FailureKind::NotDetected), skill("Close", FailureKind::Slipped)],
        )
        .recover("Close", On::Failure(FailureKind::Slipped), "Locate", 2);
        Machine::sequence(
            "step 1",
            vec![
                skill("Plan", FailureKind::Infeasible),
                ("Grasp".to_string(), State::Machine(inner)),
                skill("Place", FailureKind::Jammed),
            ],
        )
    }

    fn recorder(failures: &[(&'static str, u32)]) -> Recorder {
        Recorder { failures_left: failures.iter().copied().collect(), log: Vec::new() }
    }

    #[test]
    fn states_run_in_order_and_nest() {
        let mut r = recorder(&[]);
        assert!(run(&machine(), &mut vec!["run".into()], &mut r).is_ok());
        assert_eq!(
            r.log,
            [
                "> run/Plan",
                "< run/Plan ok",
                "> run/Grasp",
                "> run/Grasp/Locate",
                "< run/Grasp/Locate ok",
                "> run/Grasp/Close",
                "< run/Grasp/Close ok",
                "< run/Grasp ok",
                "> run/Place",
                "< run/Place ok",
            ]
        );
    }

    #[test]
    fn recoveries_are_bounded() {
        // Two slips are recovered by locating again; a third is not.
        let mut r = recorder(&[("Close", 2)]);
        assert!(run(&machine(), &mut Vec::new(), &mut r).is_ok());
        assert_eq!(r.log.iter().filter(|l| l.starts_with("> Grasp/Locate")).count(), 3);
        let mut r = recorder(&[("Close", 3)]);
        let failure = run(&machine(), &mut Vec::new(), &mut r).unwrap_err();
        assert_eq!(failure.kind, FailureKind::Slipped);
        assert_eq!(failure.path, ["Grasp", "Close"]);
        assert!(!r.log.iter().any(|l| l.contains("Place")));
        assert_eq!(failure.to_string(), "Grasp > Close: Close failed");
    }

    #[test]
    fn failures_without_a_recovery_fail_the_machine() {
        let mut r = recorder(&[("Plan", 1)]);
        let failure = run(&machine(), &mut Vec::new(), &mut r).unwrap_err();
        assert_eq!(failure.path, ["Plan"]);
        // A failure of another kind than the recovery names is not recovered.
        let mut m = machine();
        m.nodes[1] = Node {
            name: "Grasp".into(),
            state: State::Machine(
                Machine::sequence(
                    "Grasp",
                    vec![skill("Locate", FailureKind::NotDetected), skill("Close", FailureKind::Jammed)],
                )
                .recover("Close", On::Failure(FailureKind::Slipped), "Locate", 2),
            ),
            recoveries: Vec::new(),
        };
        let mut r = recorder(&[("Close", 1)]);
        assert_eq!(run(&m, &mut Vec::new(), &mut r).unwrap_err().kind, FailureKind::Jammed);
    }

    #[test]
    fn dot_draws_clusters_and_recoveries() {
        let dot = to_dot(&[machine()]);
        assert!(dot.starts_with("digraph hsm {"));
        assert_eq!(dot.matches("subgraph cluster_").count(), 2);
        assert!(dot.contains("label=\"Slipped (max 2)\""));
        assert!(dot.contains("[label=\"Locate\"]"));
    }
}
