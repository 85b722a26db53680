# The built-in robot's arm with a strong gripper of heavy fingers.
urdf: "../../../../robots/default/robot.urdf"
arm: { root: arm_base_link, tip: tcp, acceleration: 2.0 }
gripper:
  joints: [finger_joint]
  max_width: 0.10
  max_force: 80 N
  finger_mass: 0.25
