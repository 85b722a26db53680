# The built-in robot with an SDH-like three-finger hand instead of the parallel gripper.
# Use it with `robot "../robots/default/robot_sdh.yaml"` or `--robot robots/default/robot_sdh.yaml`.
urdf: "robot_sdh.urdf"
base:
  type: omni
  virtual_joints: [x, y, theta]
  limits: { v: 0.5, w: 1.0, a: 0.5 }
  clearance: 0.03                    # m kept between the base and the table, obstacles, walls
arm:
  root: arm_base_link
  tip: tcp
  acceleration: 2.0
gripper:
  joints: [sdh_knuckle_joint, sdh_finger1_proximal_joint, sdh_finger1_distal_joint,
           sdh_finger2_proximal_joint, sdh_finger2_distal_joint,
           sdh_thumb_proximal_joint, sdh_thumb_distal_joint]
  groups: [[sdh_knuckle_joint],
           [sdh_finger1_proximal_joint, sdh_finger1_distal_joint],
           [sdh_finger2_proximal_joint, sdh_finger2_distal_joint],
           [sdh_thumb_proximal_joint, sdh_thumb_distal_joint]]
  types:
    pinch:       { open: [1.5708, -0.6, 0.6, -0.6, 0.6, -0.6, 0.6], close: [1.5708, 0.3, 0.4, 0.3, 0.4, 0.3, 0.4] }
    cylindrical: { open: [1.0472, -0.8, 0.5, -0.8, 0.5, -0.8, 0.5], close: [1.0472, 0.2, 0.6, 0.2, 0.6, 0.2, 0.6] }
  max_width: 0.14
  max_force: 20N                     # the force each finger squeezes with (N)
  finger_mass: 60g                   # each finger; a physics solver needs a realistic mass
cameras:
  head: { link: head_camera, fx: 525, fy: 525, width: 640, height: 480, range: [0.3, 4.0], noise: 0.01 }
  hand: { link: hand_camera, fx: 300, fy: 300, width: 320, height: 240, range: [0.1, 1.0], noise: 0.005 }
lidars:                              # SICK S300-like: 270 degrees in 0.5 degree steps
  front_left: { link: lidar_front_left_link, angles: [-135deg, 135deg], beams: 541, range: [0.05, 10.0], noise: 0.01 }
  rear_right: { link: lidar_rear_right_link, angles: [-135deg, 135deg], beams: 541, range: [0.05, 10.0], noise: 0.01 }
