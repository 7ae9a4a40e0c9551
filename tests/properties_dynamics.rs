//! Issue 15, property tests (proptest) of the dynamics and of IK.
//!
//! Random kinematic trees (2–12 links, branching, revolute / prismatic / continuous /
//! fixed joints with random unit axes, random origins, masses and inertias built from
//! principal moments that satisfy the triangle inequality and a random rotation) are
//! written as URDF text, loaded with `io::urdf::from_str`, and must satisfy the dynamics
//! identities: `M(q)` symmetric positive definite; `RNEA(q, 0, q̈) − RNEA(q, 0, 0) = M q̈`
//! and `RNEA(q, q̇, q̈) = M q̈ + RNEA(q, q̇, 0)`; `½ q̇ᵀ M q̇` equals the kinetic energy
//! summed over every URDF link from the link velocities (finite differences of forward
//! kinematics along `q̇`, with the inertias as this file generated them, not as the model
//! merged them); every frame's Jacobian is the derivative of its forward kinematics.
//!
//! IK round trips on the bundled Panda: random `q` within the limits → FK → IK from a
//! seed near `q` and from the default seed → the solution's FK meets the tolerances.
//!
//! Every property runs with a fixed RNG seed (`RngSeed::Fixed`), so a failure reproduces
//! on every run and machine; proptest shrinks it and prints the minimal case.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use nalgebra::{DVector, Matrix3, Rotation3, Vector3};
use pgsel_core::algorithm::{
    compute_joint_jacobians, crba, forward_kinematics, frame_jacobian, rnea,
    update_frame_placements,
};
use pgsel_core::ik::{IkSettings, IkSolver, Tcp};
use pgsel_core::io::urdf::{from_str, ModelOptions};
use pgsel_core::io::PANDA_SEED;
use pgsel_core::math::Jacobian;
use pgsel_core::spatial::Se3;
use pgsel_core::{Data, Model};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// A deterministic configuration: `cases` cases from a fixed seed.
fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    }
}

/// One generated link with the joint that attaches it to its parent.
#[derive(Clone, Debug)]
struct LinkGen {
    /// Parent as a fraction of the links before this one.
    parent: f64,
    /// 0–5 revolute, 6–7 prismatic, 8 continuous, 9 fixed.
    kind: u8,
    axis: [f64; 3],
    xyz: [f64; 3],
    rpy: [f64; 3],
    limits: (f64, f64),
    inertial: InertialGen,
}

/// A link's inertial: mass, CoM placement, principal second moments and their rotation.
#[derive(Clone, Debug)]
struct InertialGen {
    mass: f64,
    com: [f64; 3],
    com_rpy: [f64; 3],
    /// Second moments of the mass distribution along the principal axes (each > 0); the
    /// principal moments `(b + c, a + c, a + b)` then satisfy the triangle inequality.
    second: [f64; 3],
    rot: [f64; 3],
}

impl InertialGen {
    /// The rotational inertia about the CoM in the inertial frame.
    fn tensor(&self) -> Matrix3<f64> {
        let [a, b, c] = self.second;
        let r = rpy(self.rot);
        r * Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * r.transpose()
    }
}

/// URDF's roll-pitch-yaw, `Rz(y) Ry(p) Rx(r)` (nalgebra's definition, not the crate's).
fn rpy(a: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(a[0], a[1], a[2]).into_inner()
}

fn arr3(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(lo..hi)
}

fn inertial() -> impl Strategy<Value = InertialGen> {
    (
        0.1..5.0f64,
        arr3(-0.2, 0.2),
        arr3(-3.2, 3.2),
        arr3(1e-3, 0.3),
        arr3(-3.2, 3.2),
    )
        .prop_map(|(mass, com, com_rpy, second, rot)| InertialGen {
            mass,
            com,
            com_rpy,
            second: second.map(|s| s * mass),
            rot,
        })
}

fn link() -> impl Strategy<Value = LinkGen> {
    (
        0.0..1.0f64,
        0u8..10,
        arr3(-1.0, 1.0).prop_filter("an axis needs a direction", |a| {
            Vector3::from(*a).norm() > 0.1
        }),
        arr3(-0.4, 0.4),
        arr3(-3.2, 3.2),
        (0.05..3.0f64, 0.05..3.0f64),
        inertial(),
    )
        .prop_map(
            |(parent, kind, axis, xyz, rpy, (lo, hi), inertial)| LinkGen {
                parent,
                kind,
                axis,
                xyz,
                rpy,
                limits: (-lo, hi),
                inertial,
            },
        )
}

/// A random tree: the root's inertial, 1–11 more links, which leaf is the TCP, and
/// fractions / values for one configuration and its velocities and accelerations.
#[derive(Clone, Debug)]
struct TreeGen {
    root: InertialGen,
    links: Vec<LinkGen>,
    tcp: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

fn tree() -> impl Strategy<Value = TreeGen> {
    (
        inertial(),
        prop::collection::vec(link(), 1..12),
        0.0..1.0f64,
        prop::collection::vec(0.0..1.0f64, 12),
        prop::collection::vec(-2.0..2.0f64, 12),
        prop::collection::vec(-3.0..3.0f64, 12),
    )
        .prop_map(|(root, links, tcp, q, qd, qdd)| TreeGen {
            root,
            links,
            tcp,
            q,
            qd,
            qdd,
        })
}

/// A tree made concrete: parents resolved, the TCP leaf picked, the URDF text.
struct Tree {
    gen: TreeGen,
    /// Parent of link `i + 1`.
    parents: Vec<usize>,
    /// Joint kind of link `i + 1` after making the TCP chain movable.
    kinds: Vec<u8>,
    tcp: usize,
    urdf: String,
}

fn inertial_xml(i: &InertialGen) -> String {
    let t = i.tensor();
    format!(
        r#"<inertial><origin xyz="{} {} {}" rpy="{} {} {}"/><mass value="{}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        i.com[0],
        i.com[1],
        i.com[2],
        i.com_rpy[0],
        i.com_rpy[1],
        i.com_rpy[2],
        i.mass,
        t[(0, 0)],
        t[(0, 1)],
        t[(0, 2)],
        t[(1, 1)],
        t[(1, 2)],
        t[(2, 2)]
    )
}

impl Tree {
    fn new(gen: TreeGen) -> Tree {
        let n = gen.links.len() + 1;
        let parents: Vec<usize> = gen
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| ((l.parent * (i + 1) as f64) as usize).min(i))
            .collect();
        let leaves: Vec<usize> = (1..n).filter(|&k| !parents.contains(&k)).collect();
        let tcp = leaves[((gen.tcp * leaves.len() as f64) as usize).min(leaves.len() - 1)];
        let mut kinds: Vec<u8> = gen.links.iter().map(|l| l.kind).collect();
        // At least one active joint on the chain to the TCP: else the TCP's own joint
        // becomes revolute.
        let mut k = tcp;
        let mut movable = false;
        while k != 0 {
            movable |= kinds[k - 1] != 9;
            k = parents[k - 1];
        }
        if !movable {
            kinds[tcp - 1] = 0;
        }
        let mut urdf = String::from(r#"<?xml version="1.0"?><robot name="tree">"#);
        urdf += &format!(r#"<link name="l0">{}</link>"#, inertial_xml(&gen.root));
        for (i, l) in gen.links.iter().enumerate() {
            let c = i + 1;
            urdf += &format!(r#"<link name="l{c}">{}</link>"#, inertial_xml(&l.inertial));
            let kind = match kinds[i] {
                0..=5 => "revolute",
                6 | 7 => "prismatic",
                8 => "continuous",
                _ => "fixed",
            };
            let a = Vector3::from(l.axis).normalize();
            urdf += &format!(
                r#"<joint name="j{c}" type="{kind}"><parent link="l{}"/><child link="l{c}"/><origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/><limit lower="{}" upper="{}" effort="100" velocity="10"/></joint>"#,
                parents[i],
                l.xyz[0],
                l.xyz[1],
                l.xyz[2],
                l.rpy[0],
                l.rpy[1],
                l.rpy[2],
                a.x,
                a.y,
                a.z,
                l.limits.0,
                l.limits.1,
            );
        }
        urdf += "</robot>";
        Tree {
            gen,
            parents,
            kinds,
            tcp,
            urdf,
        }
    }

    fn model(&self) -> Model {
        let tcp = format!("l{}", self.tcp);
        from_str(&self.urdf, "random tree", &ModelOptions::with_tcp(&tcp))
            .unwrap_or_else(|e| panic!("the generated URDF loads: {e}\n{}", self.urdf))
    }

    /// The generated inertial of URDF link `k`.
    fn inertial(&self, k: usize) -> &InertialGen {
        if k == 0 {
            &self.gen.root
        } else {
            &self.gen.links[k - 1].inertial
        }
    }

    /// A configuration within the limits (continuous joints within ±π).
    fn q(&self, model: &Model) -> Vec<f64> {
        model
            .joints
            .iter()
            .zip(&self.gen.q)
            .map(|(j, f)| {
                let (lo, hi) = if j.lower.is_finite() && j.upper.is_finite() {
                    (j.lower, j.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                lo + f * (hi - lo)
            })
            .collect()
    }
}

fn frame_of(model: &Model, name: &str) -> usize {
    model
        .frames
        .iter()
        .position(|f| f.name == name)
        .unwrap_or_else(|| panic!("frame {name}"))
}

fn placements(model: &Model, data: &mut Data, q: &[f64]) -> Vec<Se3> {
    forward_kinematics(model, data, q).unwrap();
    update_frame_placements(model, data);
    data.omf.clone()
}

/// `ω` from central differences of a rotation: `(Ṙ) Rᵀ` is `[ω]×`.
fn angular(rp: &Matrix3<f64>, rm: &Matrix3<f64>, r0: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let w = ((rp - rm) / (2.0 * h)) * r0.transpose();
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

/// Σ over every URDF link of `½ m v·v + ½ ω·I ω`, with `v` the CoM velocity and `ω` the
/// link's angular velocity along `q̇`, from central differences of the frames' placements
/// (h = 1e-6: truncation ~1e-12, round-off ~1e-10 of the energy).
fn kinetic_energy_from_links(tree: &Tree, model: &Model, q: &[f64], qd: &[f64]) -> f64 {
    let mut data = Data::new(model);
    let h = 1e-6;
    let step = |s: f64| -> Vec<f64> { q.iter().zip(qd).map(|(a, b)| a + s * b).collect() };
    let p0 = placements(model, &mut data, q);
    let pp = placements(model, &mut data, &step(h));
    let pm = placements(model, &mut data, &step(-h));
    let mut e = 0.0;
    for k in 0..=tree.gen.links.len() {
        let f = frame_of(model, &format!("l{k}"));
        let i = tree.inertial(k);
        let com = Vector3::from(i.com);
        let c = |t: &Se3| t.trans + t.rot * com;
        let v = (c(&pp[f]) - c(&pm[f])) / (2.0 * h);
        let w = angular(&pp[f].rot, &pm[f].rot, &p0[f].rot, h);
        let r = p0[f].rot * rpy(i.com_rpy);
        let inertia_w = r * i.tensor() * r.transpose();
        e += 0.5 * i.mass * v.dot(&v) + 0.5 * w.dot(&(inertia_w * w));
    }
    e
}

proptest! {
    #![proptest_config(config(96, 0x15_0a))]

    /// CRBA is symmetric positive definite, and RNEA's accelerations are `M q̈`.
    #[test]
    fn random_trees_satisfy_the_dynamics_identities(gen in tree()) {
        let tree = Tree::new(gen);
        let model = tree.model();
        let n = model.nq();
        let mut data = Data::new(&model);
        let q = tree.q(&model);
        let qd = &tree.gen.qd[..n];
        let qdd = &tree.gen.qdd[..n];
        let zero = vec![0.0; n];
        let m = crba(&model, &mut data, &q, None).unwrap().clone();
        prop_assert_eq!(&m, &m.transpose(), "M is symmetric");
        prop_assert!(m.clone().cholesky().is_some(), "M is positive definite: {}", m);
        let g = rnea(&model, &mut data, &q, &zero, &zero, None).unwrap().clone();
        let a = rnea(&model, &mut data, &q, &zero, qdd, None).unwrap().clone();
        let c = rnea(&model, &mut data, &q, qd, &zero, None).unwrap().clone();
        let full = rnea(&model, &mut data, &q, qd, qdd, None).unwrap().clone();
        let mq = &m * DVector::from_column_slice(qdd);
        let scale = 1.0 + m.abs().max() * 3.0 + g.abs().max() + c.abs().max();
        for i in 0..n {
            prop_assert!(
                (a[i] - g[i] - mq[i]).abs() <= 1e-11 * scale,
                "RNEA(q,0,qdd) - RNEA(q,0,0) = M qdd at {}: {} vs {}\n{}",
                i, a[i] - g[i], mq[i], tree.urdf
            );
            prop_assert!(
                (full[i] - c[i] - mq[i]).abs() <= 1e-11 * scale,
                "RNEA(q,qd,qdd) = M qdd + RNEA(q,qd,0) at {}: {} vs {}",
                i, full[i] - c[i], mq[i]
            );
        }
    }

    /// `½ q̇ᵀ M q̇` is the kinetic energy of every link, the locked branches included.
    #[test]
    fn random_trees_kinetic_energy_is_the_sum_over_links(gen in tree()) {
        let tree = Tree::new(gen);
        let model = tree.model();
        let n = model.nq();
        let mut data = Data::new(&model);
        let q = tree.q(&model);
        let qd = &tree.gen.qd[..n];
        let m = crba(&model, &mut data, &q, None).unwrap().clone();
        let v = DVector::from_column_slice(qd);
        let from_m = 0.5 * v.dot(&(&m * &v));
        let from_links = kinetic_energy_from_links(&tree, &model, &q, qd);
        prop_assert!(
            common::close(from_m, from_links, 1e-7, 1e-10),
            "½ qdᵀ M qd = {} but the links' energy is {}\n{}",
            from_m, from_links, tree.urdf
        );
    }

    /// Every frame's Jacobian (world-aligned, at the frame origin) is the derivative of
    /// its placement (h = 1e-7: truncation ~1e-14, round-off ~1e-9 per metre of reach).
    #[test]
    fn random_trees_jacobians_are_derivatives_of_forward_kinematics(gen in tree()) {
        let tree = Tree::new(gen);
        let model = tree.model();
        let n = model.nq();
        let mut data = Data::new(&model);
        let q = tree.q(&model);
        let h = 1e-7;
        let mut jac = Jacobian::zeros(n);
        let p0 = placements(&model, &mut data, &q);
        let mut plus = Vec::new();
        let mut minus = Vec::new();
        for i in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += h;
            qm[i] -= h;
            plus.push(placements(&model, &mut data, &qp));
            minus.push(placements(&model, &mut data, &qm));
        }
        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        for f in 0..model.frames.len() {
            frame_jacobian(&model, &data, f, &mut jac).unwrap();
            for i in 0..n {
                let dp = (plus[i][f].trans - minus[i][f].trans) / (2.0 * h);
                let dw = angular(&plus[i][f].rot, &minus[i][f].rot, &p0[f].rot, h);
                for r in 0..3 {
                    prop_assert!(
                        (jac[(r, i)] - dp[r]).abs() < 1e-6,
                        "frame {} column {} linear row {}: {} vs FD {}\n{}",
                        model.frames[f].name, i, r, jac[(r, i)], dp[r], tree.urdf
                    );
                    prop_assert!(
                        (jac[(r + 3, i)] - dw[r]).abs() < 1e-6,
                        "frame {} column {} angular row {}: {} vs FD {}\n{}",
                        model.frames[f].name, i, r, jac[(r + 3, i)], dw[r], tree.urdf
                    );
                }
            }
        }
        // The kinds the chain was made of are the ones written (a fixed joint was merged).
        let active = (1..=tree.gen.links.len())
            .filter(|&k| {
                let mut c = tree.tcp;
                let mut on_chain = false;
                while c != 0 {
                    on_chain |= c == k;
                    c = tree.parents[c - 1];
                }
                on_chain && tree.kinds[k - 1] != 9
            })
            .count();
        prop_assert_eq!(active, n, "one active joint per movable joint on the TCP chain");
    }
}

/// Position and orientation error between two placements.
fn pose_error(a: &Se3, b: &Se3) -> (f64, f64) {
    let dp = (a.trans - b.trans).norm();
    let r = a.rot * b.rot.transpose();
    let cos = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    (dp, cos.acos())
}

fn tcp_pose(model: &Model, data: &mut Data, q: &[f64]) -> Se3 {
    placements(model, data, q)[model.tcp_frame]
}

proptest! {
    #![proptest_config(config(48, 0x15_0b))]

    /// FK(IK(FK(q))) = FK(q) on the bundled Panda, from a seed near `q` and from the
    /// default seed, with the solution within the limits.
    #[test]
    fn panda_ik_round_trips(
        fractions in prop::collection::vec(0.02..0.98f64, 7),
        nudge in prop::collection::vec(-0.05..0.05f64, 7),
        rng_seed in any::<u64>(),
    ) {
        let model = Model::panda();
        let mut data = Data::new(&model);
        let q: Vec<f64> = model
            .joints
            .iter()
            .zip(&fractions)
            .map(|(j, f)| j.lower + f * (j.upper - j.lower))
            .collect();
        let target = tcp_pose(&model, &mut data, &q);
        // As tests/ik.rs: about one random target in 500 needs more than 20 restarts.
        let settings = IkSettings { restarts: 100, ..IkSettings::default() };
        let mut solver = IkSolver::new(&model, &settings);
        let near: Vec<f64> = q.iter().zip(&nudge).map(|(a, b)| a + b).collect();
        for (what, seed) in [("near", near), ("default", PANDA_SEED.to_vec())] {
            let sol = solver
                .solve(&model, &mut data, &Tcp::of_model(&model), &target, &seed, rng_seed)
                .map_err(|f| TestCaseError::fail(format!("{what} seed: {f}")))?;
            for (j, v) in model.joints.iter().zip(&sol.q) {
                prop_assert!(*v >= j.lower && *v <= j.upper, "{} seed: {} = {} outside", what, j.name, v);
            }
            let (dp, dr) = pose_error(&tcp_pose(&model, &mut data, &sol.q), &target);
            prop_assert!(dp <= settings.position_tolerance, "{} seed: position error {}", what, dp);
            prop_assert!(dr <= settings.orientation_tolerance, "{} seed: orientation error {}", what, dr);
        }
    }
}
