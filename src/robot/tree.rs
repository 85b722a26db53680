//! The kinematic tree of a URDF: one root, every other link below exactly one joint, no
//! cycles. Checked once when a robot is loaded; everything after relies on it.

use super::{Joint, JointId, Link, LinkId};

/// Why links and joints do not form a tree. Names are the URDF's.
#[derive(Clone, Debug, PartialEq)]
pub enum TreeError {
    /// A link that is the child of two joints.
    TwoParents { link: String, first: String, second: String },
    /// Joints that form a cycle (their links are not reachable from any root).
    Cycle { joints: Vec<String> },
    /// Links without a parent joint, when exactly one was expected.
    Roots { links: Vec<String> },
}

impl std::fmt::Display for TreeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TreeError::TwoParents { link, first, second } => {
                write!(f, "link `{link}` is the child of two joints, `{first}` and `{second}`")
            }
            TreeError::Cycle { joints } => write!(
                f,
                "joints {} form a cycle",
                joints.iter().map(|j| format!("`{j}`")).collect::<Vec<_>>().join(", ")
            ),
            TreeError::Roots { links } if links.is_empty() => {
                write!(f, "every link has a parent joint, so there is no root")
            }
            TreeError::Roots { links } => write!(
                f,
                "the URDF has {} root links ({}), not one",
                links.len(),
                links.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// Sets every link's parent joint and returns the root and the joints in topological order.
pub(crate) fn build(links: &mut [Link], joints: &[Joint]) -> Result<(LinkId, Vec<JointId>), Vec<TreeError>> {
    let mut errors = Vec::new();
    for link in links.iter_mut() {
        link.parent_joint = None;
    }
    let mut children: Vec<Vec<JointId>> = vec![Vec::new(); links.len()];
    for (i, joint) in joints.iter().enumerate() {
        let id = JointId(i as u32);
        let child = &mut links[joint.child.0 as usize];
        match child.parent_joint {
            Some(first) => errors.push(TreeError::TwoParents {
                link: child.name.clone(),
                first: joints[first.0 as usize].name.clone(),
                second: joint.name.clone(),
            }),
            None => child.parent_joint = Some(id),
        }
        children[joint.parent.0 as usize].push(id);
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&i| links[i].parent_joint.is_none()).collect();
    if roots.len() != 1 {
        errors.push(TreeError::Roots { links: roots.iter().map(|&i| links[i].name.clone()).collect() });
    }
    if !errors.is_empty() && roots.len() != 1 {
        // Without a single root the reachability below says nothing more.
        return Err(errors);
    }
    let root = LinkId(roots[0] as u32);
    let mut order = Vec::with_capacity(joints.len());
    let mut reached = vec![false; links.len()];
    reached[root.0 as usize] = true;
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        for &j in &children[link.0 as usize] {
            let child = joints[j.0 as usize].child;
            // A child with two parents is reported above; follow only its first parent.
            if links[child.0 as usize].parent_joint == Some(j) && !reached[child.0 as usize] {
                reached[child.0 as usize] = true;
                order.push(j);
                stack.push(child);
            }
        }
    }
    let unreached: Vec<String> = joints
        .iter()
        .enumerate()
        .filter(|(i, j)| {
            !reached[j.child.0 as usize] && links[j.child.0 as usize].parent_joint == Some(JointId(*i as u32))
        })
        .map(|(_, j)| j.name.clone())
        .collect();
    if !unreached.is_empty() {
        errors.push(TreeError::Cycle { joints: unreached });
    }
    if errors.is_empty() { Ok((root, order)) } else { Err(errors) }
}
