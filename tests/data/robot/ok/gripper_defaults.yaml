# The built-in robot's arm with a gripper that says nothing of its force or its fingers' mass.
urdf: "../../../../robots/default/robot.urdf"
arm: { root: arm_base_link, tip: tcp, acceleration: 2.0 }
gripper:
  joints: [finger_joint]
  max_width: 0.10
