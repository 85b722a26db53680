# The built-in robot (`robot default` in a program). Compiled into the skillasm binary; this
# file is also a model for describing your own robot: a URDF plus what a URDF cannot say.
urdf: "robot.urdf"
base:
  type: omni                                   # omnidirectional: x, y and yaw move independently
  virtual_joints: [x, y, theta]                # prepended to the arm chain, thesis eq. 3.11
  limits: { v: 0.5, w: 1.0, a: 0.5 }           # m/s, rad/s, m/s^2
  clearance: 0.03                              # m kept between the base and the table, obstacles, walls
arm:
  root: arm_base_link                          # the serial chain used for IK
  tip: tcp
  acceleration: 2.0                            # rad/s^2 (m/s^2 for prismatic), for every arm joint
gripper:
  joints: [finger_joint]                       # actuated; finger_right_joint mimics it
  groups: [[finger_joint]]                     # eigengrasp joint groups (thesis Alg. 3)
  types:
    pinch: { open: [0.05], close: [0.0] }      # P_b and P_e per grasp type
  max_width: 0.10
  max_force: 20N                               # the force each finger squeezes with (N)
  finger_mass: 60g                             # each finger; a physics solver needs a realistic mass
cameras:                                       # camera links are optical frames: z forward
  head: { link: head_camera, fx: 525, fy: 525, width: 640, height: 480, range: [0.3, 4.0], noise: 0.01 }
  hand: { link: hand_camera, fx: 300, fy: 300, width: 320, height: 240, range: [0.1, 1.0], noise: 0.005 }
lidars:                                        # planar scanners, beams in the link's x-y plane
  # SICK S300-like: 270 degrees in 0.5 degree steps, at opposite corners of the base
  front_left: { link: lidar_front_left_link, angles: [-135deg, 135deg], beams: 541, range: [0.05, 10.0], noise: 0.01 }
  rear_right: { link: lidar_rear_right_link, angles: [-135deg, 135deg], beams: 541, range: [0.05, 10.0], noise: 0.01 }
