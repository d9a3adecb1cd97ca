"""Attitude and frame utilities: scalar-first quaternions, direction cosines, Euler and wind angles.

Conventions (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., sec. 1.3 and
1.8): NED local frame (north, east, down), body frame x forward, y right, z down;
q = [q0, q1, q2, q3] with q0 the scalar part, rotating NED into body; Euler angles 3-2-1
(yaw psi, pitch theta, roll phi).  All functions take CasADi expressions or floats; angles in rad.
"""
import casadi as ca


def dcm_body_to_ned(q):
    """C_nb: vector in body axes -> NED axes, from the scalar-first unit quaternion q."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)),
        ca.horzcat(2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)),
        ca.horzcat(2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3))


def quaternion_rates(q, omega_b, gain=1.0):
    """dq/dt = 1/2 Omega(omega) q + gain (1 - |q|^2) q.

    ``omega_b`` is the body rate relative to the frame q refers to (rad/s, body axes).  The second
    term (a standard norm-keeping correction, zero on the unit sphere) pulls integration drift back
    to |q| = 1 with time constant 1/(2 gain) s.
    """
    p, qr, r = omega_b[0], omega_b[1], omega_b[2]
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    qdot = 0.5 * ca.vertcat(-p * q1 - qr * q2 - r * q3,
                            p * q0 + r * q2 - qr * q3,
                            qr * q0 - r * q1 + p * q3,
                            r * q0 + qr * q1 - p * q2)
    return qdot + gain * (1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)) * ca.vertcat(q0, q1, q2, q3)


def euler_from_quaternion(q):
    """(phi, theta, psi) [rad], 3-2-1, from a scalar-first unit quaternion."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    phi = ca.atan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2))
    sin_theta = ca.fmin(ca.fmax(2 * (q0 * q2 - q3 * q1), -1.0), 1.0)
    theta = ca.asin(sin_theta)
    psi = ca.atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3))
    return phi, theta, psi


def quaternion_from_euler(phi, theta, psi):
    """Scalar-first quaternion (CasADi column) of the 3-2-1 Euler angles [rad]."""
    cf, sf = ca.cos(phi / 2), ca.sin(phi / 2)
    ct, st = ca.cos(theta / 2), ca.sin(theta / 2)
    cp, sp = ca.cos(psi / 2), ca.sin(psi / 2)
    return ca.vertcat(cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
                      cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp)


def euler_rates(phi, theta, omega_bn):
    """(dphi/dt, dtheta/dt, dpsi/dt) [rad/s] from the body rate relative to NED (3-2-1 angles)."""
    p, q, r = omega_bn[0], omega_bn[1], omega_bn[2]
    s, c = ca.sin(phi), ca.cos(phi)
    return (p + (q * s + r * c) * ca.tan(theta), q * c - r * s, (q * s + r * c) / ca.cos(theta))


def wind_angles(v_b):
    """(airspeed [ft/s], alpha [rad], beta [rad]) from the body-axis air-relative velocity."""
    u, v, w = v_b[0], v_b[1], v_b[2]
    speed = ca.sqrt(u * u + v * v + w * w)
    alpha = ca.atan2(w, u)
    beta = ca.asin(ca.fmin(ca.fmax(v / ca.fmax(speed, 1e-6), -1.0), 1.0))
    return speed, alpha, beta


def body_velocity(speed, alpha, beta):
    """Body-axis velocity [u, v, w] from airspeed and wind angles."""
    return ca.vertcat(speed * ca.cos(alpha) * ca.cos(beta), speed * ca.sin(beta),
                      speed * ca.sin(alpha) * ca.cos(beta))


def cross(a, b):
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
