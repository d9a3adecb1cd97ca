"""The IPOPT iteration callback that stops a solve once Ctrl-C or SIGTERM is pending
(:mod:`ghv_casadi.core.interrupt`): every nlpsol of the package runs with one, so a signal during a
solve stops it at the next iteration instead of being raised inside CasADi's C++."""
import casadi as ca

from .interrupt import pending


class StopCallback(ca.Callback):
    """Returns 1 (stop) once a signal is pending; subclasses report progress in :meth:`report`."""

    def __init__(self, nx, ng, name="stop_on_signal"):
        ca.Callback.__init__(self)
        self.nx, self.ng = nx, ng
        self.construct(name, {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n == "f":
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        # an exception raised in here would cross CasADi's C++ and be printed with its traceback: stop
        # instead, and let interrupt.check() raise once IPOPT has returned
        try:
            return [1] if pending() else self.report(arg)
        except (KeyboardInterrupt, SystemExit, SystemError):
            if pending():
                return [1]
            raise

    def report(self, arg):
        """Called every iteration while no signal is pending; returns [0] (go on)."""
        return [0]
