//! Chains read from small URDF documents: frames through fixed joints, merged
//! bodies, limits, and the errors that name the element.

use ndo_core::Arm;
use ndo_core::nalgebra::{SVector, Vector3};
use ndo_urdf::{UrdfError, from_str};

const ARM: &str = r#"
<robot name="two">
  <link name="world"/>
  <link name="base"/>
  <link name="a">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="a_sensor">
    <inertial><mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <link name="b">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0.3"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/><origin xyz="0 0 0.5" rpy="0 0 1.0"/>
  </joint>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="a"/><axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" velocity="3" effort="40"/>
    <dynamics damping="0.2" friction="0.7"/>
  </joint>
  <joint name="sensor" type="fixed">
    <parent link="a"/><child link="a_sensor"/><origin xyz="0.2 0 0"/>
  </joint>
  <joint name="elbow" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" velocity="0.5" effort="100"/>
  </joint>
</robot>"#;

#[test]
fn frames_fold_through_fixed_joints_and_limits_follow_the_file() {
    let chain = from_str(ARM, None, Some("b")).unwrap();
    assert_eq!(chain.base, "world");
    assert_eq!(chain.joint_names(), ["shoulder", "elbow"]);
    let shoulder = &chain.joints[0];
    // The mount's frame is folded into the shoulder's origin.
    assert!((shoulder.joint.origin.translation() - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    // The axis is normalised.
    assert!((shoulder.joint.axis - Vector3::z()).norm() < 1e-15);
    // A continuous joint has no position limits whatever the file says.
    assert!(shoulder.limits.lower.is_infinite() && shoulder.limits.upper.is_infinite());
    assert_eq!(
        (shoulder.limits.velocity, shoulder.limits.effort),
        (3.0, 40.0)
    );
    assert_eq!((shoulder.damping, shoulder.friction), (0.2, 0.7));
    let elbow = &chain.joints[1];
    assert_eq!((elbow.limits.lower, elbow.limits.upper), (0.0, 0.3));
    assert_eq!((elbow.damping, elbow.friction), (0.0, 0.0));
}

#[test]
fn a_fixed_link_adds_its_mass_at_its_place() {
    let chain = from_str(ARM, None, Some("b")).unwrap();
    assert_eq!(chain.body_links[0], ["a", "a_sensor"]);
    let body = &chain.bodies[0];
    assert!((body.mass - 2.5).abs() < 1e-15);
    // (2 kg at x = 0.1, 0.5 kg at x = 0.2) → x = 0.12.
    assert!((body.com - Vector3::new(0.12, 0.0, 0.0)).norm() < 1e-15);
    // About z: 0.02 + 2·0.02² + 0.5·0.08².
    let izz = 0.02 + 2.0 * 0.02f64.powi(2) + 0.5 * 0.08f64.powi(2);
    assert!((body.inertia[(2, 2)] - izz).abs() < 1e-15);
    // The rotated inertial frame of b turns its tensor into the body frame.
    let b = &chain.bodies[1];
    let (s, c) = 0.3f64.sin_cos();
    let ixy = (0.001 - 0.004) * c * s; // (R diag(a, b, c) Rᵀ)_xy = (a − b) c s
    assert!((b.inertia[(0, 1)] - ixy).abs() < 1e-15);
}

#[test]
fn the_arm_of_a_chain_moves_its_mass() {
    let chain = from_str(ARM, None, Some("b")).unwrap();
    let arm = chain
        .to_arm::<2>(Vector3::new(0.0, 0.0, -9.81), SVector::from([0.01, 0.0]))
        .unwrap();
    let q = SVector::<f64, 2>::new(0.4, 0.1);
    let m = arm.inertia(&q);
    // The prismatic joint moves b's whole mass along its axis.
    assert!((m[(1, 1)] - 1.0).abs() < 1e-12);
    assert!(m.cholesky().is_some());
    // Gravity along the shoulder's axis does no work on either joint.
    assert!(Arm::gravity(&arm, &q).norm() < 1e-12);
    let wrong = chain.to_arm::<3>(Vector3::zeros(), SVector::zeros());
    assert!(matches!(
        wrong,
        Err(UrdfError::JointCount { found: 2, max: 3 })
    ));
}

#[test]
fn the_default_tip_follows_the_moving_joints() {
    // Below "a" only the elbow moves: the sensor is fixed, so the tip is b.
    let chain = from_str(ARM, None, None).unwrap();
    assert_eq!(chain.tip, "b");
    // From a as the base, only the elbow is left.
    let chain = from_str(ARM, Some("a"), None).unwrap();
    assert_eq!(chain.joint_names(), ["elbow"]);
}

#[test]
fn errors_name_the_element_and_line() {
    let zero_axis = ARM.replace(r#"<axis xyz="0 0 2"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let e = from_str(&zero_axis, None, None).unwrap_err().to_string();
    assert!(e.contains("joint \"shoulder\" (line 20)"), "{e}");
    assert!(e.contains("<axis> xyz"), "{e}");
    let reversed = ARM.replace(r#"lower="0" upper="0.3""#, r#"lower="0.3" upper="0""#);
    let e = from_str(&reversed, None, None).unwrap_err().to_string();
    assert!(
        e.contains("joint \"elbow\"") && e.contains("above upper"),
        "{e}"
    );
    let orphan = ARM.replace(
        r#"<parent link="a"/><child link="b"/>"#,
        r#"<parent link="x"/><child link="b"/>"#,
    );
    let e = from_str(&orphan, None, None).unwrap_err().to_string();
    assert!(e.contains("parent link \"x\""), "{e}");
    let two_roots = ARM.replace(r#"<parent link="world"/>"#, r#"<parent link="b"/>"#);
    assert!(matches!(
        from_str(&two_roots, None, None),
        Err(UrdfError::NotATree { .. })
    ));
    let e = from_str(ARM, Some("b"), None).unwrap_err().to_string();
    assert!(e.contains("no moving joint"), "{e}");
    assert!(matches!(
        ndo_urdf::from_file("/nonexistent.urdf", None, None),
        Err(UrdfError::Io { .. })
    ));
}
