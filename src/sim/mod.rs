//! The simulated ERS-7: rapier physics, a Tekkotsu-like walk, the head and the sensors.

mod kinematics;

pub use kinematics::{
    CAMERA_IN_NOD_M, CHEST_IR_DOWN_RAD, CHEST_IR_IN_BODY_M, FAR_IR_IN_NOD_M, HeadJoints,
    NEAR_IR_IN_NOD_M, NECK_LENGTH_M, TILT_JOINT_IN_BODY_M, body_from_camera, body_from_head,
    head_from_optical, world_from_body,
};
