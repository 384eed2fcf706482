"""CasADi peer: Lagrange's equations on SX with jacobian/jtimes, Function, CVODES.

Run by the driver as ``python peer_casadi.py --n N --points FILE``; prints result lines
(see common.py). Derivation: L = T - V on SX symbols, M = ∂/∂q'(∂L/∂q'),
f = ∂L/∂q - (∂/∂q ∂L/∂q')·q' (jtimes), which is Lagrange's equation with q'' = 0 moved to
the right, so M·q'' = f as in Ergon. Code generation: creating the SX Function (what CasADi
evaluates by its virtual machine), and with --codegen-c also C code compiled by cc -O1 and
loaded back. Simulation: CVODES (Adams, functional iteration: the non-stiff setting) on
[q', M⁻¹f], the solve done by an MX linear-solver node.
"""

import os
import shutil
import subprocess
import sys
import tempfile

import casadi as ca
import numpy as np

from common import (PARAMS, emit, initial_state, paired_derivations, paired_repeat, read_points,
                    repeat, timed, worker_args)


def derive(n):
    q = ca.SX.sym("q", n)
    qd = ca.SX.sym("qd", n)
    p = ca.SX.sym("p", 3)
    m, l, g = p[0], p[1], p[2]
    x = y = T = V = 0
    for k in range(n):
        x = x + l * ca.sin(q[k])
        y = y - l * ca.cos(q[k])
        xd = ca.jtimes(x, q, qd)
        yd = ca.jtimes(y, q, qd)
        T = T + m / 2 * (xd ** 2 + yd ** 2)
        V = V + m * g * y
    L = T - V
    dl_dqd = ca.gradient(L, qd)
    mass = ca.jacobian(dl_dqd, qd)
    f = ca.gradient(L, q) - ca.jtimes(dl_dqd, q, qd)
    return q, qd, p, mass, f


def generate(derived):
    q, qd, p, mass, f = derived
    return ca.Function("eom", [q, qd, p], [mass, f])


def generate_c(fn, workdir):
    """C source by CasADi's code generator, compiled by cc, loaded as an external."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise RuntimeError("no C compiler")
    src = fn.generate("eom_gen.c")
    # generate() writes into the working directory.
    path = os.path.join(workdir, "eom_gen.c")
    shutil.move(src, path)
    lib = os.path.join(workdir, "eom_gen.so")
    subprocess.run([cc, "-O1", "-fPIC", "-shared", path, "-o", lib, "-lm"], check=True)
    return ca.external("eom", lib)


def integrator(fn, n, a):
    x = ca.MX.sym("x", 2 * n)
    p = ca.MX.sym("p", 3)
    mass, f = fn(x[:n], x[n:], p)
    try:
        qdd = ca.solve(mass, f, "lapacklu", {})
        solver = "lapacklu"
    except RuntimeError:
        qdd = ca.solve(mass, f, "qr", {})
        solver = "qr"
    ode = ca.vertcat(x[n:], qdd)
    opts = {"abstol": a.atol, "reltol": a.rtol, "linear_multistep_method": "adams",
            "nonlinear_solver_iteration": "functional", "max_num_steps": 10 ** 7}
    return ca.integrator("I", "cvodes", {"x": x, "p": p, "ode": ode}, 0.0, a.stop, opts), solver


def simulate(integ, a):
    r = integ(x0=initial_state(a.n, a.q0), p=np.array(PARAMS))
    return np.asarray(r["xf"]).ravel()


def main(argv):
    a = worker_args(argv)
    n = a.n
    derived, t_derive = timed(lambda: derive(n))
    emit(phase="derive", seconds=t_derive, runs=1)
    fn, t_gen = timed(lambda: generate(derived))
    emit(phase="codegen", seconds=t_gen, runs=1)
    (integ, linsol), t_setup = timed(lambda: integrator(fn, n, a))
    emit(phase="integrator_setup", seconds=t_setup, runs=1, linsol=linsol)
    final, t_sim = timed(lambda: simulate(integ, a))
    emit(event="first_run_done")
    if a.whole_only:
        return
    pts = read_points(a.points, n)
    evals = []
    for pt in pts:
        mass, f = fn(pt[:n], pt[n:], np.array(PARAMS))
        evals.append({"mass": np.asarray(mass).ravel().tolist(),
                      "f": np.asarray(f).ravel().tolist()})
    emit(phase="evaluations", values=evals)
    emit(phase="simulate", method="CVODES", seconds=t_sim, runs=1, final=final.tolist(),
         stats=str(integ.stats().get("nsteps", "")))
    med, runs, pairs = paired_derivations(lambda: derive(n), t_derive, a.repeats, a.budget,
                                          a.pair_derive_with)
    emit(phase="derive", seconds=med, runs=runs, pairs=pairs)
    med, runs = repeat(lambda: generate(derived), t_gen, a.repeats, a.budget)
    emit(phase="codegen", seconds=med, runs=runs)
    med, runs = repeat(lambda: integrator(fn, n, a), t_setup, a.repeats, a.budget)
    emit(phase="integrator_setup", seconds=med, runs=runs, linsol=linsol)
    stats = integ.stats()
    med, runs, pairs = paired_repeat(lambda: simulate(integ, a), t_sim, a.repeats, a.budget,
                                     a.pair_with)
    emit(phase="simulate", method="CVODES", seconds=med, runs=runs, pairs=pairs,
         final=final.tolist(),
         steps=int(stats.get("nsteps", -1)), rhs_evals=int(stats.get("nfevals", -1)))
    if a.codegen_c:
        with tempfile.TemporaryDirectory() as d:
            cwd = os.getcwd()
            os.chdir(d)
            try:
                ext, t_c = timed(lambda: generate_c(fn, d))
                pt = pts[0]
                got = np.asarray(ext(pt[:n], pt[n:], np.array(PARAMS))[1]).ravel()
                want = np.asarray(fn(pt[:n], pt[n:], np.array(PARAMS))[1]).ravel()
                emit(phase="codegen_c", seconds=t_c, runs=1,
                     max_diff=float(np.max(np.abs(got - want))))
            finally:
                os.chdir(cwd)
    emit(event="done")


if __name__ == "__main__":
    main(sys.argv[1:])
