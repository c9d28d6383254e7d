//! Export of rigid models to URDF and MJCF, so that other tools (Pinocchio, MuJoCo, viewers)
//! can load and check them.
//!
//! Both formats place each body's frame at its joint, as this engine does, so coordinates
//! map one to one for revolute, prismatic and universal joints (a universal joint becomes two
//! hinges in one MJCF body, or two URDF joints with a massless link between them). Free
//! joints export as `floating` / `freejoint` (their velocity conventions differ: see
//! docs/multibody.md). Prescribed joints export as fixed at `t = 0`. Loop constraints become
//! MJCF `connect` equalities (soft in MuJoCo) and comments in URDF, which has no loops.

use std::fmt::Write;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::model::{Body, JointModel, Multibody};
use super::MultibodyError;

fn v3(v: &Vector3<f64>) -> String {
    format!("{:.17e} {:.17e} {:.17e}", v.x, v.y, v.z)
}

fn placement(b: &Body) -> (Vector3<f64>, Matrix3<f64>) {
    (b.placement.translation, b.placement.pose_rotation())
}

fn check_names(model: &Multibody) -> Result<(), MultibodyError> {
    if let Some(b) = model.bodies().iter().find(|b| b.flexible.is_some()) {
        return Err(MultibodyError::Unsupported(format!(
            "export: body {:?} is flexible; URDF and MJCF describe rigid bodies only",
            b.name
        )));
    }
    for b in model.bodies() {
        for (what, n) in [("body", &b.name), ("joint", &b.joint_name)] {
            if n.chars().any(|c| matches!(c, '<' | '>' | '&' | '"' | '\'')) {
                return Err(MultibodyError::invalid(
                    &format!("{what} name"),
                    n,
                    "must not contain XML special characters to be exported",
                ));
            }
        }
    }
    Ok(())
}

/// The model as URDF text.
pub fn to_urdf(model: &Multibody, robot_name: &str) -> Result<String, MultibodyError> {
    check_names(model)?;
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Exported by golfsim multibody. Gravity {} m/s^2. -->",
        v3(&model.gravity())
    );
    let _ = writeln!(s, "<robot name=\"{robot_name}\">");
    let _ = writeln!(s, "  <link name=\"world\"/>");
    for b in model.bodies() {
        let i = &b.inertia_com_kgm2;
        let _ = writeln!(s, "  <link name=\"{}\">", b.name);
        let _ = writeln!(s, "    <inertial>");
        let _ = writeln!(s, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", v3(&b.com_m));
        let _ = writeln!(s, "      <mass value=\"{:.17e}\"/>", b.mass_kg);
        let _ = writeln!(
            s,
            "      <inertia ixx=\"{:.17e}\" ixy=\"{:.17e}\" ixz=\"{:.17e}\" iyy=\"{:.17e}\" iyz=\"{:.17e}\" izz=\"{:.17e}\"/>",
            i[(0, 0)], i[(0, 1)], i[(0, 2)], i[(1, 1)], i[(1, 2)], i[(2, 2)]
        );
        let _ = writeln!(s, "    </inertial>");
        let _ = writeln!(s, "  </link>");
    }
    let mut link_extra = String::new();
    for b in model.bodies() {
        let parent = b
            .parent
            .map_or("world".to_string(), |p| model.bodies()[p].name.clone());
        let (p, r) = placement(b);
        let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(r).euler_angles();
        let origin = format!(
            "<origin xyz=\"{}\" rpy=\"{:.17e} {:.17e} {:.17e}\"/>",
            v3(&p),
            roll,
            pitch,
            yaw
        );
        let mut joint = |name: &str,
                         kind: &str,
                         parent: &str,
                         child: &str,
                         origin: &str,
                         axis: Option<&Vector3<f64>>| {
            urdf_joint(&mut s, name, kind, [parent, child, origin], axis);
        };
        match &b.joint {
            JointModel::Revolute { axis } => joint(
                &b.joint_name,
                "continuous",
                &parent,
                &b.name,
                &origin,
                Some(axis),
            ),
            JointModel::Prismatic { axis } => joint(
                &b.joint_name,
                "prismatic",
                &parent,
                &b.name,
                &origin,
                Some(axis),
            ),
            JointModel::Universal { first, second } => {
                let mid = format!("{}__universal", b.name);
                joint(
                    &format!("{}_1", b.joint_name),
                    "continuous",
                    &parent,
                    &mid,
                    &origin,
                    Some(first),
                );
                joint(
                    &format!("{}_2", b.joint_name),
                    "continuous",
                    &mid,
                    &b.name,
                    "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>",
                    Some(second),
                );
                let _ = writeln!(
                    link_extra,
                    "  <link name=\"{mid}\"><inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>"
                );
            }
            JointModel::Fixed => joint(&b.joint_name, "fixed", &parent, &b.name, &origin, None),
            JointModel::Prescribed(_) => {
                let _ = writeln!(
                    link_extra,
                    "  <!-- prescribed joint {} exported fixed at its t = 0 pose -->",
                    b.joint_name
                );
                let pose = b.joint.calc(&[], &[], 0.0).transform.compose(&b.placement);
                let (roll, pitch, yaw) =
                    Rotation3::from_matrix_unchecked(pose.pose_rotation()).euler_angles();
                let o = format!(
                    "<origin xyz=\"{}\" rpy=\"{:.17e} {:.17e} {:.17e}\"/>",
                    v3(&pose.translation),
                    roll,
                    pitch,
                    yaw
                );
                joint(&b.joint_name, "fixed", &parent, &b.name, &o, None)
            }
            JointModel::Free => joint(&b.joint_name, "floating", &parent, &b.name, &origin, None),
            JointModel::Spherical | JointModel::SphericalParentFrame => {
                // URDF has no ball joint: three continuous joints about x, y, z through two
                // massless links (the same freedoms; URDF's coordinates are the angles).
                let _ = writeln!(
                    link_extra,
                    "  <!-- spherical joint {} exported as three continuous joints x, y, z -->",
                    b.joint_name
                );
                let mids = [format!("{}__ball_1", b.name), format!("{}__ball_2", b.name)];
                let zero = "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>";
                let links = [parent.as_str(), &mids[0], &mids[1], &b.name];
                for k in 0..3 {
                    let axis = Vector3::ith(k, 1.0);
                    let o = if k == 0 { origin.as_str() } else { zero };
                    joint(
                        &format!("{}_{}", b.joint_name, k + 1),
                        "continuous",
                        links[k],
                        links[k + 1],
                        o,
                        Some(&axis),
                    );
                }
                for mid in &mids {
                    let _ = writeln!(
                        link_extra,
                        "  <link name=\"{mid}\"><inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>"
                    );
                }
            }
        }
    }
    s.push_str(&link_extra);
    for c in model.constraints() {
        let _ = writeln!(
            s,
            "  <!-- loop constraint {} (point coincidence) cannot be expressed in URDF -->",
            c.name
        );
    }
    let _ = writeln!(s, "</robot>");
    Ok(s)
}

fn urdf_joint(
    s: &mut String,
    name: &str,
    kind: &str,
    [parent, child, origin]: [&str; 3],
    axis: Option<&Vector3<f64>>,
) {
    let _ = writeln!(s, "  <joint name=\"{name}\" type=\"{kind}\">");
    let _ = writeln!(s, "    <parent link=\"{parent}\"/>");
    let _ = writeln!(s, "    <child link=\"{child}\"/>");
    let _ = writeln!(s, "    {origin}");
    if let Some(a) = axis {
        let _ = writeln!(s, "    <axis xyz=\"{}\"/>", v3(a));
    }
    if kind == "prismatic" {
        // URDF prismatic joints need limits; make them wide.
        let _ = writeln!(
            s,
            "    <limit lower=\"-1e6\" upper=\"1e6\" effort=\"1e9\" velocity=\"1e9\"/>"
        );
    }
    let _ = writeln!(s, "  </joint>");
}

/// The model as MJCF (MuJoCo) text. Contacts are disabled; there is no geometry.
pub fn to_mjcf(model: &Multibody, name: &str) -> Result<String, MultibodyError> {
    check_names(model)?;
    let mut s = String::new();
    let _ = writeln!(s, "<mujoco model=\"{name}\">");
    let _ = writeln!(s, "  <compiler angle=\"radian\" autolimits=\"true\"/>");
    let _ = writeln!(
        s,
        "  <option gravity=\"{}\" timestep=\"0.0005\" integrator=\"RK4\">",
        v3(&model.gravity())
    );
    let _ = writeln!(s, "    <flag contact=\"disable\"/>");
    let _ = writeln!(s, "  </option>");
    let _ = writeln!(s, "  <worldbody>");
    let roots: Vec<usize> = (0..model.body_count())
        .filter(|&i| model.bodies()[i].parent.is_none())
        .collect();
    for r in roots {
        write_mjcf_body(model, r, 2, &mut s);
    }
    let _ = writeln!(s, "  </worldbody>");
    if !model.constraints().is_empty() {
        let _ = writeln!(s, "  <equality>");
        for c in model.constraints() {
            let b1 = c
                .body_a
                .map_or("world".to_string(), |b| model.bodies()[b].name.clone());
            let b2 = c
                .body_b
                .map_or("world".to_string(), |b| model.bodies()[b].name.clone());
            let _ = writeln!(
                s,
                "    <connect name=\"{}\" body1=\"{b1}\" body2=\"{b2}\" anchor=\"{}\"/>",
                c.name,
                v3(&c.point_a)
            );
        }
        let _ = writeln!(s, "  </equality>");
    }
    let _ = writeln!(s, "</mujoco>");
    Ok(s)
}

fn write_mjcf_body(model: &Multibody, i: usize, depth: usize, s: &mut String) {
    let b = &model.bodies()[i];
    let pad = "  ".repeat(depth);
    let (mut p, mut r) = placement(b);
    if let JointModel::Prescribed(_) = b.joint {
        let pose = b.joint.calc(&[], &[], 0.0).transform.compose(&b.placement);
        p = pose.translation;
        r = pose.pose_rotation();
        let _ = writeln!(
            s,
            "{pad}<!-- prescribed joint {} exported fixed at its t = 0 pose -->",
            b.joint_name
        );
    }
    let q = UnitQuaternion::from_matrix(&r);
    let _ = writeln!(
        s,
        "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{:.17e} {:.17e} {:.17e} {:.17e}\">",
        b.name,
        v3(&p),
        q.w,
        q.i,
        q.j,
        q.k
    );
    match &b.joint {
        JointModel::Revolute { axis } => {
            let _ = writeln!(
                s,
                "{pad}  <joint name=\"{}\" type=\"hinge\" axis=\"{}\"/>",
                b.joint_name,
                v3(axis)
            );
        }
        JointModel::Prismatic { axis } => {
            let _ = writeln!(
                s,
                "{pad}  <joint name=\"{}\" type=\"slide\" axis=\"{}\"/>",
                b.joint_name,
                v3(axis)
            );
        }
        JointModel::Universal { first, second } => {
            let _ = writeln!(
                s,
                "{pad}  <joint name=\"{}_1\" type=\"hinge\" axis=\"{}\"/>",
                b.joint_name,
                v3(first)
            );
            let _ = writeln!(
                s,
                "{pad}  <joint name=\"{}_2\" type=\"hinge\" axis=\"{}\"/>",
                b.joint_name,
                v3(second)
            );
        }
        JointModel::Free => {
            let _ = writeln!(s, "{pad}  <freejoint name=\"{}\"/>", b.joint_name);
        }
        JointModel::Spherical | JointModel::SphericalParentFrame => {
            let _ = writeln!(s, "{pad}  <joint name=\"{}\" type=\"ball\"/>", b.joint_name);
        }
        JointModel::Fixed | JointModel::Prescribed(_) => {}
    }
    let i3 = &b.inertia_com_kgm2;
    let _ = writeln!(
        s,
        "{pad}  <inertial pos=\"{}\" mass=\"{:.17e}\" fullinertia=\"{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}\"/>",
        v3(&b.com_m),
        b.mass_kg,
        i3[(0, 0)],
        i3[(1, 1)],
        i3[(2, 2)],
        i3[(0, 1)],
        i3[(0, 2)],
        i3[(1, 2)]
    );
    for (k, c) in model.bodies().iter().enumerate() {
        if c.parent == Some(i) {
            write_mjcf_body(model, k, depth + 1, s);
        }
    }
    let _ = writeln!(s, "{pad}</body>");
}
