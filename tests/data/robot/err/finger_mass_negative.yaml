# fingers of negative mass
urdf: "../../../../robots/default/robot.urdf"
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
  finger_mass: -60g
