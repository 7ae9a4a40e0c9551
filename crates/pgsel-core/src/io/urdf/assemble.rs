//! The checked URDF assembled into a [`Model`] and its [`GeometryModel`]: names, the
//! tree, the chain to the TCP, locked and mimic joints, bodies (fixed and locked joints
//! merged), inertias and frames.

use std::collections::HashMap;
use std::path::PathBuf;

use super::elements::{
    classify_axis, geometry, inertial, joint_motion, limits, parse, Ctx, Limits,
};
use super::options::ModelOptions;
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::model::{
    Frame, GeometryModel, Joint, JointKind, Link, LockedJoint, Model, PackageResolver, RotKind,
};
use crate::spatial::{Inertia, Se3};

/// Parse, check and assemble `text` (`origin` names it in errors; `dir` is its
/// directory, for relative mesh paths).
pub(super) fn build(
    text: &str,
    origin: &str,
    dir: Option<PathBuf>,
    options: &ModelOptions,
) -> Result<(Model, GeometryModel)> {
    let ctx = Ctx { origin };
    let robot = parse(text, origin)?;
    if robot.links.is_empty() {
        return Err(ctx.err("robot", "has no <link>"));
    }
    if !options.base.is_finite() {
        return Err(Error::NonFinite {
            what: "base pose".into(),
        });
    }
    if !options.gravity.iter().all(|g| g.is_finite()) {
        return Err(Error::NonFinite {
            what: "gravity".into(),
        });
    }

    // Names.
    let mut link_ix: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_ix.insert(l.name.as_str(), i).is_some() {
            return Err(ctx.err(format!("link '{}'", l.name), "duplicate link name"));
        }
    }
    let mut joint_ix: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_ix.insert(j.name.as_str(), i).is_some() {
            return Err(ctx.err(format!("joint '{}'", j.name), "duplicate joint name"));
        }
    }

    // Tree structure: each link has at most one parent joint; one root; no cycle.
    let nl = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint '{}'", j.name);
        match j.joint_type {
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => {
                return Err(ctx.err(
                    &el,
                    format!("joint type {:?} is not supported (revolute, continuous, prismatic and fixed are)", j.joint_type)
                        .to_lowercase(),
                ));
            }
            _ => {}
        }
        let p = *link_ix.get(j.parent.link.as_str()).ok_or_else(|| {
            ctx.err(
                &el,
                format!("parent link '{}' does not exist", j.parent.link),
            )
        })?;
        let c = *link_ix
            .get(j.child.link.as_str())
            .ok_or_else(|| ctx.err(&el, format!("child link '{}' does not exist", j.child.link)))?;
        if p == c {
            return Err(ctx.err(&el, "a joint cannot connect a link to itself (cycle)"));
        }
        if let Some(other) = parent_joint[c] {
            return Err(ctx.err(
                &el,
                format!(
                    "link '{}' already has parent joint '{}' (a URDF is a tree: cycle or second parent)",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        parent_joint[c] = Some(ji);
        children[p].push(c);
    }
    let roots: Vec<usize> = (0..nl).filter(|&i| parent_joint[i].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => return Err(ctx.err("robot", "no root link: the joints form a cycle")),
        many => {
            return Err(ctx.err(
                "robot",
                format!(
                    "several root links ({}): the links are not connected into one tree",
                    many.iter()
                        .map(|&i| robot.links[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ))
        }
    };
    // Breadth-first order from the root; an unreached link sits on a cycle.
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let l = order[k];
        order.extend(children[l].iter().copied());
        k += 1;
    }
    if order.len() != nl {
        let lost = (0..nl).find(|i| !order.contains(i)).unwrap_or(0);
        return Err(ctx.err(
            format!("link '{}'", robot.links[lost].name),
            "is on a cycle of joints",
        ));
    }

    // Per-joint checks: numbers, axes, limits.
    let mut axes: Vec<Vec3> = Vec::with_capacity(robot.joints.len());
    let mut origins: Vec<Se3> = Vec::with_capacity(robot.joints.len());
    let mut lims: Vec<Option<Limits>> = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let el = format!("joint '{}'", j.name);
        origins.push(ctx.pose(&el, &j.origin)?);
        let movable = !matches!(j.joint_type, urdf_rs::JointType::Fixed);
        if movable {
            ctx.finite(&format!("{el} <axis>"), "xyz", &j.axis.xyz.0)?;
            let a = Vec3::from(j.axis.xyz.0);
            let n = a.norm();
            if n < 1e-9 {
                return Err(ctx.err(format!("{el} <axis>"), "axis has zero length"));
            }
            axes.push(a / n);
            lims.push(Some(limits(&ctx, j)?));
        } else {
            axes.push(Vec3::z());
            lims.push(None);
        }
    }

    // The chain.
    let tcp = match &options.tcp {
        Some(name) => *link_ix
            .get(name.as_str())
            .ok_or_else(|| ctx.err(format!("tcp '{name}'"), "no link of that name in the URDF"))?,
        None => {
            let leaves: Vec<usize> = (0..nl).filter(|&i| children[i].is_empty()).collect();
            if leaves.len() != 1 {
                return Err(ctx.err(
                    "tcp",
                    format!(
                        "no TCP link given and the tree has {} leaves ({}): name one",
                        leaves.len(),
                        leaves
                            .iter()
                            .map(|&i| robot.links[i].name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            leaves[0]
        }
    };
    let mut chain_joints: Vec<usize> = Vec::new();
    let mut l = tcp;
    while let Some(ji) = parent_joint[l] {
        chain_joints.push(ji);
        l = link_ix[robot.joints[ji].parent.link.as_str()];
    }
    chain_joints.reverse();
    let mut is_active = vec![false; robot.joints.len()];
    for &ji in &chain_joints {
        let j = &robot.joints[ji];
        if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            continue;
        }
        if j.mimic.is_some() {
            return Err(ctx.err(
                format!("joint '{}' <mimic>", j.name),
                "a mimic joint on the chain to the TCP is not supported in this version",
            ));
        }
        is_active[ji] = true;
    }
    for name in options.locked.keys() {
        match joint_ix.get(name.as_str()) {
            None => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "no joint of that name in the URDF",
                ))
            }
            Some(&ji) if is_active[ji] => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "is on the chain to the TCP, so it is active and cannot be locked",
                ))
            }
            Some(&ji) if matches!(robot.joints[ji].joint_type, urdf_rs::JointType::Fixed) => {
                return Err(ctx.err(format!("locked joint '{name}'"), "is a fixed joint"))
            }
            Some(&ji) if robot.joints[ji].mimic.is_some() => {
                return Err(ctx.err(
                    format!("locked joint '{name}'"),
                    "is a mimic joint: it follows its leader",
                ))
            }
            _ => {}
        }
    }

    // Values of locked joints; mimics follow their (locked) leaders.
    let mut value: Vec<Real> = vec![0.0; robot.joints.len()];
    let mut locked_out: Vec<LockedJoint> = Vec::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        if is_active[ji] || j.mimic.is_some() {
            continue;
        }
        let Some(lim) = &lims[ji] else { continue };
        let v = match options.locked.get(&j.name) {
            Some(&v) => {
                if !v.is_finite() || v < lim.lower || v > lim.upper {
                    return Err(ctx.err(
                        format!("locked joint '{}'", j.name),
                        format!(
                            "value {v} is outside its limits [{}, {}]",
                            lim.lower, lim.upper
                        ),
                    ));
                }
                v
            }
            None => 0.0_f64.clamp(lim.lower, lim.upper),
        };
        value[ji] = v;
        locked_out.push(LockedJoint {
            name: j.name.clone(),
            value: v,
            mimic_of: None,
            mimic: (1.0, 0.0),
            child: link_ix[j.child.link.as_str()],
            axis: axes[ji],
            prismatic: matches!(j.joint_type, urdf_rs::JointType::Prismatic),
            limits: (lim.lower, lim.upper),
        });
    }
    for (ji, j) in robot.joints.iter().enumerate() {
        let Some(m) = &j.mimic else { continue };
        if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            continue;
        }
        let el = format!("joint '{}' <mimic>", j.name);
        let leader = *joint_ix
            .get(m.joint.as_str())
            .ok_or_else(|| ctx.err(&el, format!("leader joint '{}' does not exist", m.joint)))?;
        if is_active[leader] {
            return Err(ctx.err(
                &el,
                format!(
                    "mimics active joint '{}': not supported in this version",
                    m.joint
                ),
            ));
        }
        if robot.joints[leader].mimic.is_some() {
            return Err(ctx.err(&el, format!("mimics '{}', itself a mimic joint", m.joint)));
        }
        let mult = m.multiplier.unwrap_or(1.0);
        let off = m.offset.unwrap_or(0.0);
        ctx.finite(&el, "multiplier/offset", &[mult, off])?;
        value[ji] = mult * value[leader] + off;
        let lim = lims[ji]
            .as_ref()
            .map_or((Real::NEG_INFINITY, Real::INFINITY), |l| (l.lower, l.upper));
        locked_out.push(LockedJoint {
            name: j.name.clone(),
            value: value[ji],
            mimic_of: Some(m.joint.clone()),
            mimic: (mult, off),
            child: link_ix[j.child.link.as_str()],
            axis: axes[ji],
            prismatic: matches!(j.joint_type, urdf_rs::JointType::Prismatic),
            limits: lim,
        });
    }

    // Bodies: walk the tree; a link joins its parent's body unless its joint is active.
    let mut body_of: Vec<Option<usize>> = vec![None; nl];
    let mut place_in_body: Vec<Se3> = vec![Se3::identity(); nl];
    let mut joints: Vec<Joint> = Vec::with_capacity(chain_joints.len());
    for &l in order.iter().skip(1) {
        let ji = parent_joint[l].unwrap_or(0);
        let j = &robot.joints[ji];
        let p = link_ix[j.parent.link.as_str()];
        let before = place_in_body[p].mul(&origins[ji]);
        if is_active[ji] {
            let lim = lims[ji].as_ref().ok_or_else(|| {
                ctx.err(format!("joint '{}'", j.name), "active joint without limits")
            })?;
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                _ => JointKind::Prismatic,
            };
            let (axis_kind, axis_sign) = classify_axis(&axes[ji]);
            let (rot, placement_rot) = RotKind::classify(&before.rot);
            let before = Se3::new(rot, before.trans);
            let joint = Joint {
                name: j.name.clone(),
                kind,
                axis: axes[ji],
                axis_kind,
                axis_sign,
                placement: before,
                placement_rot,
                placement_trans_nonzero: [
                    before.trans.x != 0.0,
                    before.trans.y != 0.0,
                    before.trans.z != 0.0,
                ],
                lower: lim.lower,
                upper: lim.upper,
                velocity_limit: lim.velocity,
                effort_limit: lim.effort,
                child_link: l,
            };
            joints.push(joint);
            body_of[l] = Some(joints.len() - 1);
            place_in_body[l] = Se3::identity();
        } else {
            body_of[l] = body_of[p];
            place_in_body[l] = before.mul(&joint_motion(&j.joint_type, &axes[ji], value[ji]));
        }
    }
    // BFS visits chain joints in chain order (each is deeper than the one before),
    // so body indices follow the chain. Check it anyway.
    for (i, &ji) in chain_joints.iter().filter(|&&ji| is_active[ji]).enumerate() {
        if joints[i].name != robot.joints[ji].name {
            return Err(ctx.err("robot", "internal: chain order mismatch"));
        }
    }

    let n = joints.len();
    let mut inertias = vec![Inertia::zero(); n];
    let mut root_inertia = Inertia::zero();
    let mut links = Vec::with_capacity(nl);
    let mut frames = Vec::with_capacity(nl);
    let mut link_collisions = Vec::with_capacity(nl);
    let mut link_visuals = Vec::with_capacity(nl);
    for (li, l) in robot.links.iter().enumerate() {
        let inertia = inertial(&ctx, l)?;
        let in_body = inertia.transformed(&place_in_body[li]);
        match body_of[li] {
            Some(b) => inertias[b] = inertias[b].add(&in_body),
            None => root_inertia = root_inertia.add(&in_body),
        }
        let mut collisions = Vec::with_capacity(l.collision.len());
        for (ci, c) in l.collision.iter().enumerate() {
            collisions.push(geometry(
                &ctx,
                &format!("link '{}' <collision> #{ci}", l.name),
                &c.origin,
                &c.geometry,
                &c.name,
            )?);
        }
        let mut visuals = Vec::with_capacity(l.visual.len());
        for (vi, v) in l.visual.iter().enumerate() {
            visuals.push(geometry(
                &ctx,
                &format!("link '{}' <visual> #{vi}", l.name),
                &v.origin,
                &v.geometry,
                &v.name,
            )?);
        }
        frames.push(Frame {
            name: l.name.clone(),
            body: body_of[li],
            placement: place_in_body[li],
        });
        links.push(Link {
            name: l.name.clone(),
            frame: li,
            body: body_of[li],
            parent: parent_joint[li].map(|ji| link_ix[robot.joints[ji].parent.link.as_str()]),
            parent_joint: parent_joint[li].map(|ji| robot.joints[ji].name.clone()),
            inertia,
        });
        link_collisions.push(collisions);
        link_visuals.push(visuals);
    }

    let inertias_origin = inertias.iter().map(Inertia::to_origin_form).collect();
    let steps = crate::model::steps_of(&joints);
    let inertias_aligned = crate::model::aligned_inertias(&inertias, &steps);
    let plain_chain = crate::model::plain_chain(&steps);
    let model = Model {
        name: robot.name.clone(),
        joints,
        inertias,
        inertias_origin,
        steps,
        inertias_aligned,
        plain_chain,
        root_inertia,
        frames,
        links,
        tcp_frame: tcp,
        base: options.base,
        gravity: options.gravity,
        locked: locked_out,
    };
    let geometry = GeometryModel {
        collisions: link_collisions,
        visuals: link_visuals,
        resolver: PackageResolver::new(options, dir),
    };
    Ok((model, geometry))
}
