//! The base velocity map of thesis eq. 3.12: virtual joint velocities (world frame) to the
//! velocity commands an omnidirectional base takes (its own frame), and back.

/// Eq. 3.12: v_c = [R_theta^T 0; 0 1] * qdot_m. `qdot_m` are the virtual joint velocities
/// (x_dot, y_dot, theta_dot) in the world frame; the result is (v_x, v_y, omega) in the base
/// frame at heading `theta_rad`.
pub fn base_command(theta_rad: f64, qdot_m: [f64; 3]) -> [f64; 3] {
    let (s, c) = theta_rad.sin_cos();
    [c * qdot_m[0] + s * qdot_m[1], -s * qdot_m[0] + c * qdot_m[1], qdot_m[2]]
}

/// The inverse of eq. 3.12: base-frame commands (v_x, v_y, omega) to virtual joint velocities.
pub fn virtual_velocity(theta_rad: f64, command: [f64; 3]) -> [f64; 3] {
    let (s, c) = theta_rad.sin_cos();
    [c * command[0] - s * command[1], s * command[0] + c * command[1], command[2]]
}
