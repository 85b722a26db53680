# the sidecar names links and joints the URDF does not have
urdf: "chain.urdf"
arm: { root: bsae, tip: l3 }
gripper: { joints: [j4], max_width: 0.1 }
cameras:
  head: { link: head_cam, fx: 500, fy: 500, width: 640, height: 480, range: [4.0, 0.3], noise: 0.01 }
