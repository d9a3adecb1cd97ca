"""A vehicle rolling on a level runway: the ground roll of a take-off, the landing roll.

State: distance along the runway x [ft], speed V [ft/s] (no wind: the airspeed), weight W [lbf].
The body axis is pitched ``alpha`` above the runway (on a level runway with the velocity along it,
the pitch attitude is the angle of attack).  Forces: lift L up, drag D back, thrust T along the body
axis, the weight, and the wheels' reaction: the normal force N up and the friction mu N back,

    N = W - L - T sin(alpha)                     (the gear carries what the wings and engine do not)
    m dV/dt = T cos(alpha) - D - mu N
    dx/dt = V,   dW/dt = -(propellant weight flow)

(e.g. Anderson, *Aircraft Performance and Design*, 1999, sec. 6.7).  Valid while N >= 0: lift-off
is where N reaches 0, and the equations say nothing after it (the flight equations take over).
A flat, non-rotating Earth (a runway of a few miles) and no ground effect.
"""
import casadi as ca


def ground_roll(speed, thrust, lift, drag, alpha, weight, mass, mu):
    """(d/dt [x, V], N): the runway distance rate [ft/s], the acceleration [ft/s^2] and the normal
    force on the wheels [lbf] (see the module docstring); ``mu`` is the friction coefficient
    (rolling, or braking), ``mass`` [slug] is ``weight`` [lbf] / g0."""
    normal = weight - lift - thrust * ca.sin(alpha)
    accel = (thrust * ca.cos(alpha) - drag - mu * normal) / mass
    return [speed, accel], normal
