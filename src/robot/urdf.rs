//! The URDF loader: [`SerialArm::from_urdf`] and [`moving_joint_count`]
//! (feature `urdf`; parsing by `roxmltree`, needs `alloc` only).
//!
//! # What is read
//! The chain from `base_link` to `tip_link`: `revolute` and `continuous`
//! joints (any axis, normalised; a missing `<axis>` is `(1, 0, 0)` as the
//! URDF specification says), `fixed` joints folded into the adjacent
//! constant placement, and every `<origin xyz rpy>` with
//! `R = Rz(yaw) Ry(pitch) Rx(roll)` (a missing origin, `xyz` or `rpy` is
//! zero). Each link's `<inertial>`: `<mass value>`, `<inertia ixx … izz>`
//! about the centre of mass in the axes of `<inertial><origin>`, whose
//! `xyz` is the centre of mass in the link frame. `<limit lower upper
//! velocity effort>` gives [`JointLimit`]s (a continuous joint has no
//! position limit; a missing velocity or effort is `+∞`). Visual, collision,
//! transmission and other elements are ignored.
//!
//! # Frames
//! A joint with axis `a` turns its child by `Rot(a, q)`. The model wants
//! every joint to turn about `ẑ`, so a constant rotation `R_a` with
//! `R_a ẑ = a` is chosen (an exact signed permutation for `±x, ±y, ±z`) and
//! the joint frame is `J = P · O · R_a · Rz(q)` (`P` the parent link frame,
//! `O` the joint origin); the child link frame is `J · R_aᵀ`, since
//! `R_a Rz(q) R_aᵀ = Rot(a, q)`. `R_a` and `R_aᵀ` are folded into the
//! constant placements on either side, so the URDF link frames are
//! recovered exactly (to rounding) and `q` is the URDF joint angle.
//! [`SerialArm::forward_kinematics`] returns the pose of the tip link's
//! URDF frame in the base link's URDF frame; [`SerialArm::body_jacobian`]
//! has rows `[v; ω]` of the tip frame, in the tip frame. Gravity is
//! `(0, 0, −9.81)` m/s² in the base link's frame.
//!
//! # Lumping
//! Links off the base→tip path, and every link below the tip, are rigidly
//! lumped into the chain link they hang from, at zero position of every
//! joint between (whatever its type): their spatial inertias are added by
//! the rigid-body composition rule. Links rigidly attached to the base
//! (before the first moving joint) are part of the fixed base and carry no
//! dynamics. So the Franka Panda's hand and fingers are part of link 7,
//! with the fingers closed (`q = 0`), whether the tip is `panda_link8` or
//! `panda_hand`.

extern crate alloc;

use alloc::vec::Vec;

use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};

use super::error::{RobotError, UrdfError, UrdfErrorKind, UrdfName, UrdfSubject};
use super::general::{FrozenJoints, JointLimit};
use super::spatial::{Inertia, Placement};
use super::{satisfies_triangle_inequality, SerialArm};

/// A joint's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Revolute,
    Continuous,
    Fixed,
    Unsupported(&'static str),
}

struct Joint<'a, 'i> {
    node: Node<'a, 'i>,
    name: &'a str,
    kind: Kind,
    parent: usize,
    child: usize,
}

struct Link<'a, 'i> {
    node: Node<'a, 'i>,
    name: &'a str,
}

/// The parsed tree and the base → tip path.
struct Model<'a, 'i> {
    links: Vec<Link<'a, 'i>>,
    joints: Vec<Joint<'a, 'i>>,
    /// Joint indices from the base to the tip.
    path: Vec<usize>,
    tip: usize,
}

type Res<T> = Result<T, UrdfError>;

fn err(
    kind: UrdfErrorKind,
    node: Option<Node<'_, '_>>,
    subject: UrdfSubject,
    name: &str,
) -> UrdfError {
    let line = node
        .map(|n| n.document().text_pos_at(n.range().start).row)
        .unwrap_or(0);
    UrdfError {
        kind,
        line,
        subject,
        name: UrdfName::new(name),
    }
}

/// Levenshtein distance between `a` and `b` (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (up + 1).min(row[j] + 1).min(diag + usize::from(ca != *cb));
            diag = up;
        }
    }
    row[b.len()]
}

/// The tie-break between names at the same edit distance: the summed
/// code-point gaps of aligned characters plus 128 per extra character, so
/// `panda_link9` is nearer `panda_link8` than `panda_link0`.
fn char_gap(a: &str, b: &str) -> u32 {
    let gaps: u32 = a
        .chars()
        .zip(b.chars())
        .map(|(x, y)| (x as u32).abs_diff(y as u32))
        .sum();
    gaps + 128 * (a.chars().count().abs_diff(b.chars().count()) as u32)
}

/// [`UrdfErrorKind::MissingLink`] for `name`, with the (up to three)
/// nearest link names in [`UrdfError::detail`]; for a requested base or
/// tip (`at_nearest`) the line is the nearest link's.
///
/// `roots` (link indices) are listed first, marked "(root)": for a
/// requested base, the chains' roots are the likelier meant names than the
/// nearest by spelling.
fn missing_link(
    links: &[Link<'_, '_>],
    name: &str,
    node: Node<'_, '_>,
    at_nearest: bool,
    roots: &[usize],
) -> UrdfError {
    let mut order: Vec<(usize, u32, usize)> = links
        .iter()
        .enumerate()
        .filter(|(i, _)| !roots.contains(i))
        .map(|(i, l)| (edit_distance(name, l.name), char_gap(name, l.name), i))
        .collect();
    order.sort();
    let nearest: Vec<(&Link<'_, '_>, bool)> = roots
        .iter()
        .map(|&i| (&links[i], true))
        .chain(order.iter().map(|&(_, _, i)| (&links[i], false)))
        .take(3)
        .collect();
    let line_node = match (at_nearest, nearest.first()) {
        (true, Some((l, _))) => l.node,
        _ => node,
    };
    let mut e = err(
        UrdfErrorKind::MissingLink,
        Some(line_node),
        UrdfSubject::Link,
        name,
    );
    let mut w = Cut {
        out: [0; 64],
        len: 0,
    };
    for (k, &(l, root)) in nearest.iter().enumerate() {
        let sep = if k == 0 { "" } else { ", " };
        let here = match (k == 0 && at_nearest, root) {
            (true, true) => " (root, this line)",
            (true, false) => " (this line)",
            (false, true) => " (root)",
            (false, false) => "",
        };
        // Whole names only, as many as fit beside the missing name (64
        // bytes in all, UrdfName); the first always, cut if it must be.
        let room = 64usize.saturating_sub(name.len().min(64) + 1);
        if k > 0 && w.len + sep.len() + l.name.len() + 2 + here.len() > room {
            break;
        }
        let _ = core::fmt::write(&mut w, format_args!("{sep}`{}`{here}", l.name));
    }
    e.name = UrdfName::with_detail(name, core::str::from_utf8(&w.out[..w.len]).unwrap_or(""));
    e
}

/// Links that are no joint's child (the trees' roots).
fn roots(links: &[Link<'_, '_>], joints: &[Joint<'_, '_>]) -> Vec<usize> {
    (0..links.len())
        .filter(|&l| !joints.iter().any(|j| j.child == l))
        .collect()
}

/// The candidate ends of a chain in a URDF file ([`chain_ends`]), in file
/// order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainEnds {
    /// Links that are no joint's child: where a chain can start (the
    /// `base_link` of [`SerialArm::from_urdf`]).
    pub roots: Vec<alloc::string::String>,
    /// Links that are no joint's parent: where a chain can end (a tip;
    /// an arm's flange is often an inner link with a gripper below it).
    pub leaves: Vec<alloc::string::String>,
}

/// The root and leaf links of a URDF file, to find the `base_link` and
/// `tip_link` to pass to [`SerialArm::from_urdf`].
///
/// ```
/// let xml = include_str!("../../tests/data/panda.urdf");
/// let ends = gic::robot::urdf::chain_ends(xml).unwrap();
/// assert_eq!(ends.roots, ["panda_link0"]);
/// assert!(ends.leaves.iter().any(|l| l == "panda_leftfinger"));
/// ```
///
/// # Errors
/// [`RobotError::Urdf`] for a file that is not XML or not a tree of links
/// and joints (as [`SerialArm::from_urdf`]).
pub fn chain_ends(xml: &str) -> Result<ChainEnds, RobotError> {
    let doc = parse(xml)?;
    let (links, joints) = Model::tree(&doc).map_err(RobotError::Urdf)?;
    let name = |i: usize| alloc::string::String::from(links[i].name);
    Ok(ChainEnds {
        roots: roots(&links, &joints).into_iter().map(name).collect(),
        leaves: (0..links.len())
            .filter(|&l| !joints.iter().any(|j| j.parent == l))
            .map(name)
            .collect(),
    })
}

/// The names along a chain ([`chain_names`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainNames {
    /// The moving joints from the base to the tip: entry `i` is joint `i`
    /// of the loaded arm (`q[i]`).
    pub joints: Vec<alloc::string::String>,
    /// The links from the base link to the tip link, fixed-joint links
    /// included.
    pub links: Vec<alloc::string::String>,
}

/// The joint and link names of the chain from `base_link` to `tip_link`,
/// in the order of [`SerialArm::from_urdf`]'s joints (to map `q` to
/// another program's joint order, a simulator's say).
///
/// ```
/// let xml = include_str!("../../tests/data/panda.urdf");
/// let names = gic::robot::urdf::chain_names(xml, "panda_link0", "panda_link8").unwrap();
/// assert_eq!(names.joints[0], "panda_joint1");
/// assert_eq!(names.joints.len(), 7);
/// assert_eq!(names.links.first().map(|s| s.as_str()), Some("panda_link0"));
/// assert_eq!(names.links.last().map(|s| s.as_str()), Some("panda_link8"));
/// ```
///
/// # Errors
/// As [`moving_joint_count`].
pub fn chain_names(xml: &str, base_link: &str, tip_link: &str) -> Result<ChainNames, RobotError> {
    let doc = parse(xml)?;
    let model = Model::new(&doc, base_link, tip_link)?;
    let name = |s: &str| alloc::string::String::from(s);
    let mut links = Vec::new();
    match model.path.first() {
        Some(&j) => links.push(name(model.links[model.joints[j].parent].name)),
        None => links.push(name(model.links[model.tip].name)),
    }
    links.extend(
        model
            .path
            .iter()
            .map(|&j| name(model.links[model.joints[j].child].name)),
    );
    Ok(ChainNames {
        joints: model
            .path
            .iter()
            .filter(|&&j| matches!(model.joints[j].kind, Kind::Revolute | Kind::Continuous))
            .map(|&j| name(model.joints[j].name))
            .collect(),
        links,
    })
}

/// The number of moving (revolute and continuous) joints on the chain from
/// `base_link` to `tip_link`: the `N` for which
/// [`SerialArm::<N>::from_urdf`](SerialArm::from_urdf) succeeds (a program
/// that handles several arm sizes dispatches on it).
///
/// # Errors
/// [`RobotError::Urdf`] for a file that is not XML, not a tree of links and
/// joints, misses either link, has the tip not below the base, or has an
/// unsupported joint on the chain.
pub fn moving_joint_count(xml: &str, base_link: &str, tip_link: &str) -> Result<usize, RobotError> {
    let doc = parse(xml)?;
    let model = Model::new(&doc, base_link, tip_link)?;
    Ok(model.moving())
}

/// Whether `text` is a file path rather than XML: one line, no `<`, and a
/// path separator or a `.urdf`/`.xml` ending.
fn looks_like_path(text: &str) -> bool {
    let t = text.trim();
    let lower = |suffix: &str| {
        t.len() >= suffix.len()
            && t.is_char_boundary(t.len() - suffix.len())
            && t[t.len() - suffix.len()..].eq_ignore_ascii_case(suffix)
    };
    !t.is_empty()
        && !t.contains('<')
        && !t.contains('\n')
        && (t.contains('/') || t.contains('\\') || lower(".urdf") || lower(".xml"))
}

fn parse(xml: &str) -> Result<Document<'_>, RobotError> {
    if looks_like_path(xml) {
        return Err(RobotError::Urdf(UrdfError {
            kind: UrdfErrorKind::LooksLikePath,
            line: 1,
            subject: UrdfSubject::File,
            name: UrdfName::new(xml.trim()),
        }));
    }
    Document::parse(xml).map_err(|e| {
        // The parser's message, cut to the inline buffer.
        let mut w = Cut {
            out: [0; 64],
            len: 0,
        };
        let _ = core::fmt::write(&mut w, format_args!("{e}"));
        let msg = UrdfName::new(core::str::from_utf8(&w.out[..w.len]).unwrap_or(""));
        RobotError::Urdf(UrdfError {
            kind: UrdfErrorKind::Xml,
            line: e.pos().row,
            subject: UrdfSubject::Parser,
            name: msg,
        })
    })
}

/// A `fmt::Write` into 64 bytes, dropping the rest at a character boundary.
struct Cut {
    out: [u8; 64],
    len: usize,
}

impl core::fmt::Write for Cut {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for ch in s.chars() {
            let mut b = [0; 4];
            let e = ch.encode_utf8(&mut b).as_bytes();
            if self.len + e.len() > self.out.len() {
                return Ok(());
            }
            self.out[self.len..self.len + e.len()].copy_from_slice(e);
            self.len += e.len();
        }
        Ok(())
    }
}

fn required<'a>(
    node: Node<'a, '_>,
    attr: &'static str,
    subject: UrdfSubject,
    name: &str,
) -> Res<&'a str> {
    node.attribute(attr).ok_or_else(|| {
        err(
            UrdfErrorKind::MissingAttribute {
                element: static_tag(node.tag_name().name()),
                attribute: attr,
            },
            Some(node),
            subject,
            name,
        )
    })
}

/// The URDF element names the loader reads, as `'static` strings.
fn static_tag(tag: &str) -> &'static str {
    match tag {
        "link" => "link",
        "joint" => "joint",
        "parent" => "parent",
        "child" => "child",
        "mass" => "mass",
        "inertia" => "inertia",
        _ => "element",
    }
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.has_tag_name(tag))
}

impl<'a, 'i> Model<'a, 'i> {
    fn new(doc: &'a Document<'i>, base: &str, tip: &str) -> Result<Self, RobotError> {
        Self::build(doc, base, tip).map_err(RobotError::Urdf)
    }

    /// The links and joints of the file, checked as a tree.
    #[allow(clippy::type_complexity)]
    fn tree(doc: &'a Document<'i>) -> Res<(Vec<Link<'a, 'i>>, Vec<Joint<'a, 'i>>)> {
        let robot = doc.root_element();
        if !robot.has_tag_name("robot") {
            return Err(err(
                UrdfErrorKind::NotRobot,
                Some(robot),
                UrdfSubject::None,
                "",
            ));
        }
        let mut links: Vec<Link<'a, 'i>> = Vec::new();
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.has_tag_name("link"))
        {
            let name = required(node, "name", UrdfSubject::None, "")?;
            if links.iter().any(|l| l.name == name) {
                return Err(err(
                    UrdfErrorKind::DuplicateName,
                    Some(node),
                    UrdfSubject::Link,
                    name,
                ));
            }
            links.push(Link { node, name });
        }
        let find = |name: &str, node: Node<'_, '_>| {
            links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| missing_link(&links, name, node, false, &[]))
        };
        let mut joints: Vec<Joint<'a, 'i>> = Vec::new();
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.has_tag_name("joint"))
        {
            let name = required(node, "name", UrdfSubject::None, "")?;
            let j = UrdfSubject::Joint;
            if joints.iter().any(|x| x.name == name) {
                return Err(err(UrdfErrorKind::DuplicateName, Some(node), j, name));
            }
            let kind = match required(node, "type", j, name)? {
                "revolute" => Kind::Revolute,
                "continuous" => Kind::Continuous,
                "fixed" => Kind::Fixed,
                "prismatic" => Kind::Unsupported("prismatic"),
                "planar" => Kind::Unsupported("planar"),
                "floating" => Kind::Unsupported("floating"),
                other => {
                    let mut e = err(UrdfErrorKind::UnknownJointType, Some(node), j, name);
                    e.name = UrdfName::with_detail(name, other);
                    return Err(e);
                }
            };
            let link_of = |tag: &'static str| -> Res<usize> {
                let missing = || {
                    err(
                        UrdfErrorKind::MissingAttribute {
                            element: tag,
                            attribute: "link",
                        },
                        Some(node),
                        j,
                        name,
                    )
                };
                let el = child(node, tag).ok_or_else(missing)?;
                let l = el.attribute("link").ok_or_else(missing)?;
                find(l, el)
            };
            let parent = link_of("parent")?;
            let ch = link_of("child")?;
            if joints.iter().any(|x| x.child == ch) {
                return Err(err(
                    UrdfErrorKind::MultipleParents,
                    Some(node),
                    UrdfSubject::Link,
                    links[ch].name,
                ));
            }
            joints.push(Joint {
                node,
                name,
                kind,
                parent,
                child: ch,
            });
        }
        Ok((links, joints))
    }

    fn build(doc: &'a Document<'i>, base: &str, tip: &str) -> Res<Self> {
        let robot = doc.root_element();
        let (links, joints) = Self::tree(doc)?;
        let roots = roots(&links, &joints);
        let find = |name: &str, roots: &[usize]| {
            links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| missing_link(&links, name, robot, true, roots))
        };
        let base_i = find(base, &roots)?;
        let tip_i = find(tip, &[])?;
        // Walk up from the tip; each link has at most one parent joint, and
        // more steps than joints would mean a cycle.
        let mut path = Vec::new();
        let mut at = tip_i;
        while at != base_i {
            let broken = || {
                err(
                    UrdfErrorKind::BrokenChain,
                    Some(links[tip_i].node),
                    UrdfSubject::Link,
                    links[tip_i].name,
                )
            };
            let j = joints
                .iter()
                .position(|x| x.child == at)
                .ok_or_else(broken)?;
            if path.len() >= joints.len() {
                return Err(broken());
            }
            path.push(j);
            at = joints[j].parent;
        }
        path.reverse();
        for &j in &path {
            if let Kind::Unsupported(t) = joints[j].kind {
                return Err(err(
                    UrdfErrorKind::UnsupportedJoint { joint_type: t },
                    Some(joints[j].node),
                    UrdfSubject::Joint,
                    joints[j].name,
                ));
            }
            // A coupled joint loaded as an independent one gives the wrong FK.
            let moving = matches!(joints[j].kind, Kind::Revolute | Kind::Continuous);
            if let (true, Some(m)) = (moving, child(joints[j].node, "mimic")) {
                let mut e = err(
                    UrdfErrorKind::MimicJoint,
                    Some(m),
                    UrdfSubject::Joint,
                    joints[j].name,
                );
                e.name = UrdfName::with_detail(joints[j].name, m.attribute("joint").unwrap_or("?"));
                return Err(e);
            }
        }
        Ok(Self {
            links,
            joints,
            path,
            tip: tip_i,
        })
    }

    fn moving(&self) -> usize {
        self.path
            .iter()
            .filter(|&&j| matches!(self.joints[j].kind, Kind::Revolute | Kind::Continuous))
            .count()
    }

    /// The inertia of `link` and everything hanging from it at zero joint
    /// positions, except the chain's next joint `skip`, in the frame `to`
    /// (`to` maps the link frame into the target frame).
    fn lumped(
        &self,
        link: usize,
        to: &Placement,
        skip: Option<usize>,
        frozen: &mut FrozenJoints,
    ) -> Res<Inertia> {
        let mut total = Inertia::ZERO;
        let mut stack = Vec::new();
        stack.push((link, *to));
        let mut visits = 0;
        while let Some((l, frame)) = stack.pop() {
            visits += 1;
            if visits > self.links.len() {
                break;
            }
            total = total.add(&self.body(l, &frame)?);
            for (k, j) in self.joints.iter().enumerate() {
                if j.parent == l && Some(k) != skip {
                    if j.kind != Kind::Fixed {
                        frozen.push(j.name);
                    }
                    let o = origin(j.node, j.name)?;
                    stack.push((j.child, frame.then(&o)));
                }
            }
        }
        Ok(total)
    }

    /// Link `l`'s own inertial in the frame `to` maps its link frame into.
    fn body(&self, l: usize, to: &Placement) -> Res<Inertia> {
        let link = &self.links[l];
        let Some(inertial) = child(link.node, "inertial") else {
            return Ok(Inertia::ZERO);
        };
        let s = UrdfSubject::Link;
        let o = origin(inertial, link.name).map_err(|mut e| {
            e.subject = s;
            e
        })?;
        let mass_el = child(inertial, "mass").ok_or_else(|| {
            err(
                UrdfErrorKind::MissingAttribute {
                    element: "mass",
                    attribute: "value",
                },
                Some(inertial),
                s,
                link.name,
            )
        })?;
        let m = number(mass_el, "value", link.name, s)?;
        let in_el = child(inertial, "inertia").ok_or_else(|| {
            err(
                UrdfErrorKind::MissingAttribute {
                    element: "inertia",
                    attribute: "ixx",
                },
                Some(inertial),
                s,
                link.name,
            )
        })?;
        let e = |a| number(in_el, a, link.name, s);
        let (xx, xy, xz, yy, yz, zz) = (
            e("ixx")?,
            e("ixy")?,
            e("ixz")?,
            e("iyy")?,
            e("iyz")?,
            e("izz")?,
        );
        let ic = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        if m < 0.0 {
            return Err(err(
                UrdfErrorKind::NegativeMass { mass: m },
                Some(mass_el),
                s,
                link.name,
            ));
        }
        check_inertia(&ic, m > 0.0).map_err(|kind| err(kind, Some(in_el), s, link.name))?;
        // COM and axes of the inertial frame, then into the target frame.
        let place = to.then(&o);
        let rirt = place.r * ic * place.r.transpose();
        Ok(Inertia::from_com(
            m,
            &place.p,
            &((rirt + rirt.transpose()) * 0.5),
        ))
    }
}

/// Positive definite (massive link) or semidefinite (massless) by the
/// principal minors, and the triangle inequality.
fn check_inertia(i: &Matrix3<f64>, massive: bool) -> Result<(), UrdfErrorKind> {
    let minor2 = |a: usize, b: usize| i[(a, a)] * i[(b, b)] - i[(a, b)] * i[(b, a)];
    let minors = [i[(0, 0)], minor2(0, 1), i.determinant()];
    let t = libm::fabs(i.trace());
    for (k, &minor) in minors.iter().enumerate() {
        let bad = if massive {
            minor <= 0.0
        } else {
            minor < -1e-12 * libm::pow(t, (k + 1) as f64)
        };
        if bad {
            return Err(UrdfErrorKind::NotPositiveDefinite { minor });
        }
    }
    if !massive {
        // Every principal minor, for semidefiniteness.
        for (a, b) in [(0, 2), (1, 2)] {
            if minor2(a, b) < -1e-12 * t * t {
                return Err(UrdfErrorKind::NotPositiveDefinite {
                    minor: minor2(a, b),
                });
            }
        }
        for a in 1..3 {
            if i[(a, a)] < -1e-12 * t {
                return Err(UrdfErrorKind::NotPositiveDefinite { minor: i[(a, a)] });
            }
        }
    }
    if !satisfies_triangle_inequality(i) {
        return Err(UrdfErrorKind::TriangleInequality);
    }
    Ok(())
}

fn number(node: Node<'_, '_>, attr: &'static str, name: &str, s: UrdfSubject) -> Res<f64> {
    let text = required(node, attr, s, name)?;
    let x: f64 = text.trim().parse().map_err(|_| {
        err(
            UrdfErrorKind::Malformed { attribute: attr },
            Some(node),
            s,
            name,
        )
    })?;
    if !x.is_finite() {
        return Err(err(
            UrdfErrorKind::NonFinite { attribute: attr },
            Some(node),
            s,
            name,
        ));
    }
    Ok(x)
}

/// Three numbers from `attr` (zero when absent).
fn triple(node: Node<'_, '_>, attr: &'static str, name: &str) -> Res<Vector3<f64>> {
    let s = UrdfSubject::Joint;
    let Some(text) = node.attribute(attr) else {
        return Ok(Vector3::zeros());
    };
    let bad = || {
        err(
            UrdfErrorKind::Malformed { attribute: attr },
            Some(node),
            s,
            name,
        )
    };
    let mut out = [0.0f64; 3];
    let mut n = 0;
    for word in text.split_whitespace() {
        if n == 3 {
            return Err(bad());
        }
        out[n] = word.parse().map_err(|_| bad())?;
        n += 1;
    }
    if n != 3 {
        return Err(bad());
    }
    if !out.iter().all(|x| x.is_finite()) {
        return Err(err(
            UrdfErrorKind::NonFinite { attribute: attr },
            Some(node),
            s,
            name,
        ));
    }
    Ok(Vector3::from(out))
}

/// `Rz(y) Ry(p) Rx(r)`.
fn rpy(v: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = libm::sincos(v.x);
    let (sp, cp) = libm::sincos(v.y);
    let (sy, cy) = libm::sincos(v.z);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// The `<origin>` child of `node` as a placement (identity when absent).
fn origin(node: Node<'_, '_>, name: &str) -> Res<Placement> {
    match child(node, "origin") {
        None => Ok(Placement::IDENTITY),
        Some(o) => Ok(Placement {
            r: rpy(&triple(o, "rpy", name)?),
            p: triple(o, "xyz", name)?,
        }),
    }
}

/// A rotation `R_a` with `R_a ẑ = a` for the unit axis `a`: an exact signed
/// permutation for `±x, ±y, ±z`, else the frame `(x̂', ŷ', a)` with `x̂'`
/// orthogonal to `a`.
fn axis_rotation(a: &Vector3<f64>) -> Matrix3<f64> {
    let cols = |x: [f64; 3], y: [f64; 3], z: [f64; 3]| {
        Matrix3::from_columns(&[Vector3::from(x), Vector3::from(y), Vector3::from(z)])
    };
    match (a.x, a.y, a.z) {
        (0.0, 0.0, 1.0) => Matrix3::identity(),
        (0.0, 0.0, -1.0) => cols([1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]),
        (1.0, 0.0, 0.0) => cols([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        (-1.0, 0.0, 0.0) => cols([0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]),
        (0.0, 1.0, 0.0) => cols([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        (0.0, -1.0, 0.0) => cols([0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
        _ => {
            // The basis vector least aligned with a.
            let (x, y, z) = (libm::fabs(a.x), libm::fabs(a.y), libm::fabs(a.z));
            let e = if x <= y && x <= z {
                Vector3::x()
            } else if y <= z {
                Vector3::y()
            } else {
                Vector3::z()
            };
            let x = (e - a * e.dot(a)).normalize();
            let y = a.cross(&x);
            Matrix3::from_columns(&[x, y, *a])
        }
    }
}

/// The joint's unit axis (`(1, 0, 0)` when absent).
fn axis(j: &Joint<'_, '_>) -> Res<Vector3<f64>> {
    let a = match child(j.node, "axis") {
        None => return Ok(Vector3::x()),
        Some(el) => triple(el, "xyz", j.name)?,
    };
    let n = a.norm();
    if !(n > 0.0 && n.is_finite()) {
        return Err(err(
            UrdfErrorKind::ZeroAxis,
            Some(j.node),
            UrdfSubject::Joint,
            j.name,
        ));
    }
    // Exact unit axes stay exact.
    Ok(if n == 1.0 { a } else { a / n })
}

fn limit(j: &Joint<'_, '_>) -> Res<JointLimit> {
    let s = UrdfSubject::Joint;
    let Some(el) = child(j.node, "limit") else {
        return Ok(JointLimit {
            position: None,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        });
    };
    let opt = |a: &'static str, default: f64| -> Res<f64> {
        if el.attribute(a).is_some() {
            number(el, a, j.name, s)
        } else {
            Ok(default)
        }
    };
    let position = match j.kind {
        Kind::Revolute => Some((opt("lower", 0.0)?, opt("upper", 0.0)?)),
        _ => None,
    };
    // ±4π leaves room for multi-turn joints; ±180 is degrees.
    const WIDEST: f64 = 4.0 * core::f64::consts::PI;
    if let Some((lower, upper)) = position {
        if libm::fabs(lower) > WIDEST || libm::fabs(upper) > WIDEST {
            return Err(err(
                UrdfErrorKind::RangeTooWide { lower, upper },
                Some(el),
                s,
                j.name,
            ));
        }
    }
    Ok(JointLimit {
        position,
        velocity: opt("velocity", f64::INFINITY)?,
        effort: opt("effort", f64::INFINITY)?,
    })
}

impl<const N: usize> SerialArm<N> {
    /// Loads the chain from `base_link` to `tip_link` of a URDF file (see
    /// the [module docs](crate::robot::urdf) for what is read, the frames and the lumping
    /// of side branches). The arm uses the general joint model (never the
    /// UR5e closed forms); its kinematics and dynamics allocate nothing.
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::Vector6;
    /// let xml = include_str!("../../tests/data/ur5e_dh.urdf");
    /// let arm = SerialArm::<6>::from_urdf(xml, "base", "flange").unwrap();
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let dh = SerialArm::ur5e().forward_kinematics(&q);
    /// let urdf = arm.forward_kinematics(&q);
    /// assert!((dh.translation() - urdf.translation()).norm() < 1e-14);
    /// assert!(!arm.uses_closed_form() && arm.joint_limits().is_some());
    /// // Asking for the wrong number of joints says how many there are.
    /// let e = SerialArm::<7>::from_urdf(xml, "base", "flange").unwrap_err();
    /// assert!(e.to_string().contains("found 6 moving joints"));
    /// ```
    ///
    /// # Errors
    /// [`RobotError::Urdf`], naming the link or joint and the line: XML
    /// syntax, a root that is not `<robot>`, a missing attribute, duplicate
    /// names, a missing base or tip link, a link with two parents, the tip
    /// not below the base, a prismatic/planar/floating joint on the chain,
    /// the number of moving joints not `N` ("found K moving joints"), a
    /// zero axis, malformed or non-finite numbers, a negative mass, an
    /// inertia that is not positive definite (semidefinite for a massless
    /// link) or violates the triangle inequality.
    pub fn from_urdf(xml: &str, base_link: &str, tip_link: &str) -> Result<Self, RobotError> {
        let doc = parse(xml)?;
        let model = Model::new(&doc, base_link, tip_link)?;
        model.arm::<N>().map_err(RobotError::Urdf)
    }
}

#[cfg(feature = "std")]
impl<const N: usize> SerialArm<N> {
    /// [`SerialArm::from_urdf`] on the file at `path` (feature `std`).
    ///
    /// ```
    /// use gic::robot::SerialArm;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/panda.urdf");
    /// let arm = SerialArm::<7>::from_urdf_file(path, "panda_link0", "panda_link8").unwrap();
    /// assert_eq!(arm.frozen_joints().count(), 2);
    /// let e = SerialArm::<7>::from_urdf_file("no/such.urdf", "a", "b").unwrap_err();
    /// assert!(e.to_string().starts_with("URDF file `no/such.urdf`: cannot be read"));
    /// ```
    ///
    /// # Errors
    /// [`RobotError::Urdf`] with [`UrdfErrorKind::Unreadable`] (the path and
    /// the reason) for a file that cannot be read as UTF-8 text, and every
    /// error of [`SerialArm::from_urdf`].
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Self, RobotError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|e| {
            let why = std::format!("{}", e.kind());
            RobotError::Urdf(UrdfError {
                kind: UrdfErrorKind::Unreadable,
                line: 0,
                subject: UrdfSubject::File,
                name: UrdfName::with_detail(&path.to_string_lossy(), &why),
            })
        })?;
        Self::from_urdf(&xml, base_link, tip_link)
    }
}

impl Model<'_, '_> {
    fn arm<const N: usize>(&self) -> Res<SerialArm<N>> {
        let found = self.moving();
        if found != N {
            let tip = &self.links[self.tip];
            return Err(err(
                UrdfErrorKind::WrongJointCount { found, expected: N },
                Some(tip.node),
                UrdfSubject::Link,
                tip.name,
            ));
        }
        let mut base = Placement::IDENTITY;
        let mut steps = [Placement::IDENTITY; N];
        let mut body = [Inertia::ZERO; N];
        let mut limits = [JointLimit {
            position: None,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }; N];
        // `acc` maps the current link's frame into the reference frame: the
        // base link's before the first moving joint, then J_k's.
        let mut acc = Placement::IDENTITY;
        let mut frozen = FrozenJoints::NONE;
        let mut k = 0;
        for &ji in &self.path {
            let j = &self.joints[ji];
            let o = origin(j.node, j.name)?;
            if k > 0 {
                // The parent link (moving with J_k) and what hangs from it.
                let add = self.lumped(j.parent, &acc, Some(ji), &mut frozen)?;
                body[k - 1] = body[k - 1].add(&add);
            }
            match j.kind {
                Kind::Fixed => acc = acc.then(&o),
                _ => {
                    let ra = Placement {
                        r: axis_rotation(&axis(j)?),
                        p: Vector3::zeros(),
                    };
                    let pre = acc.then(&o).then(&ra);
                    if k == 0 {
                        base = pre;
                    } else {
                        steps[k - 1] = pre;
                    }
                    limits[k] = limit(j)?;
                    acc = Placement {
                        r: ra.r.transpose(),
                        p: Vector3::zeros(),
                    };
                    k += 1;
                }
            }
        }
        // The tip link and everything below it.
        if let Some(last) = N.checked_sub(1) {
            let add = self.lumped(self.tip, &acc, None, &mut frozen)?;
            body[last] = body[last].add(&add);
            steps[last] = acc;
        }
        Ok(SerialArm::from_general(
            base,
            steps,
            body,
            Some(limits),
            frozen,
        ))
    }
}
