"""Disk caches of CasADi Functions: serialized model graphs, and optional native compilation.

:func:`cached_function` keeps a built Function on disk (``Function.save``/``load``) under a key of
the package and CasADi versions and the caller's options: loading takes ~3 ms where building the
GHV graph takes ~80 ms, which matters for the CLI's start-up.  ``GHV_CASADI_NO_CACHE=1`` disables it.

CasADi evaluates SX Functions in a virtual machine (a few ns per instruction).  For heavy work
(long simulations, Monte Carlo, maps over many points) the same Function can be generated as C,
compiled once with the system C compiler and loaded with ``casadi.external``.  The shared library
is cached under ``$GHV_CASADI_CACHE`` (default ``~/.cache/ghv_casadi``) by a hash of the generated
code, so each distinct model compiles once per machine.

Without a C compiler (``$CC`` or ``cc``/``gcc`` on the PATH) :func:`compile_function` warns once
and returns the Function unchanged: results are identical, only slower.

A build can be *upgraded*: compiled quickly now (``-O0``: seconds) and with optimisation in a
detached background process for the runs that follow (``upgrade=("-O1",)``: ~10x the time, ~2x the
speed), which use it as soon as it is in the cache.  The generated code does the same IEEE
operations in the same order at every level (no fast-math; x86-64 has no fused multiply-add at its
baseline), so the virtual machine and both builds give bit-identical results (tested): an upgrade
changes the speed, never a result.  ``GHV_CASADI_BACKGROUND_COMPILE=0`` turns the background
builds off (the test suite does).
"""
import hashlib
import os
import shutil
import subprocess
import tempfile
import time
import warnings
from pathlib import Path

import casadi as ca

from .interrupt import check

_WARNED = False


def cache_dir():
    """The cache folder: ``$GHV_CASADI_CACHE``, default ``~/.cache/ghv_casadi``."""
    return Path(os.environ.get("GHV_CASADI_CACHE", Path.home() / ".cache" / "ghv_casadi"))


_SOURCE_HASH = []


def source_hash():
    """A hash of the library's own source files: a cached model is rebuilt when the code that builds
    it changes, not only when the version number does."""
    if not _SOURCE_HASH:
        h = hashlib.sha256()
        root = Path(__file__).resolve().parent.parent
        for path in sorted(root.rglob("*.py")):
            h.update(path.read_bytes())
        _SOURCE_HASH.append(h.hexdigest())
    return _SOURCE_HASH[0]


def cached_function(name, key_parts, make):
    """``make()`` -> casadi.Function, cached on disk under a hash of ``key_parts`` (with the package
    and CasADi versions and :func:`source_hash`).  A damaged cache file is rebuilt; an unwritable
    cache folder only costs speed."""
    from .._version import __version__
    if os.environ.get("GHV_CASADI_NO_CACHE"):
        return make()
    h = hashlib.sha256(repr((__version__, ca.__version__, source_hash(), key_parts)).encode())
    path = cache_dir() / f"{name}_{h.hexdigest()[:20]}.casadi"
    if path.exists():
        try:
            return ca.Function.load(str(path))
        except RuntimeError:
            pass   # a damaged cache file: rebuild it
    f = make()
    check("while building the model")   # a signal swallowed while the graph was built: no cache file of it
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        f.save(str(tmp))
        os.replace(tmp, path)
    except (OSError, RuntimeError):   # CasADi reports an unwritable file as RuntimeError
        pass
    return f


def find_compiler():
    """Path of the C compiler to use, or None."""
    cc = os.environ.get("CC")
    if cc and shutil.which(cc):
        return shutil.which(cc)
    for name in ("cc", "gcc", "clang"):
        if shutil.which(name):
            return shutil.which(name)
    return None


#: a background build's marker older than this [s] is taken as left by a build that died
STALE_BUILD_S = 900.0


def _library(f, code, flags):
    """The cache path of ``f``'s shared library built from ``code`` with ``flags``."""
    digest = hashlib.sha256(code + " ".join(flags).encode() + ca.__version__.encode()).hexdigest()[:16]
    return cache_dir() / f"{f.name()}_{digest}.so"


def _build_later(cc, code, lib, flags):
    """Start the build of ``lib`` from ``code`` in a detached process (nothing waits for it; its
    ``.building`` marker keeps a second one from starting); the library appears atomically when done."""
    lock = lib.with_suffix(".building")
    try:
        lib.parent.mkdir(parents=True, exist_ok=True)
        if lock.exists() and time.time() - lock.stat().st_mtime > STALE_BUILD_S:
            lock.unlink()
        os.close(os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except OSError:              # being built by another process, or an unwritable cache: no upgrade
        return
    src = lib.with_suffix(".c")
    src.write_bytes(code)
    # sh backgrounds the build and returns at once: the build is nobody's child, never a zombie
    script = ('( "$0" -shared -fPIC ' + " ".join(flags) + ' -o "$1.$$" "$2" -lm && mv "$1.$$" "$1"; '
              'rm -f "$1.$$" "$2" "$3" ) >/dev/null 2>&1 </dev/null &')
    try:
        subprocess.run(["sh", "-c", script, cc, str(lib), str(src), str(lock)], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False, start_new_session=True)
    except OSError:              # no POSIX shell: no upgrade (the quick build serves)
        for path in (src, lock):
            path.unlink(missing_ok=True)


def compile_function(f, flags=("-O2",), with_jacobian=False, upgrade=None):
    """A natively compiled equivalent of ``f`` (same name, inputs and outputs), or ``f`` itself.

    Parameters
    ----------
    f : casadi.Function
    flags : sequence of str
        Compiler optimisation flags (default ``-O2``).
    with_jacobian : bool
        Compile its Jacobian too (``jac_<name>``), so CasADi can differentiate the compiled function.
    upgrade : sequence of str, optional
        Flags of a better build: used if the cache has it, else built in the background for the next
        runs (unless ``GHV_CASADI_BACKGROUND_COMPILE=0``) while this one uses the ``flags`` build.
    """
    global _WARNED
    cc = find_compiler()
    if cc is None:
        if not _WARNED:
            warnings.warn("no C compiler found (set CC): using CasADi's virtual machine instead", stacklevel=2)
            _WARNED = True
        return f
    with tempfile.TemporaryDirectory() as tmp:
        cname = f"{f.name()}.c"
        gen = ca.CodeGenerator(cname, {"with_header": False})
        gen.add(f)
        if with_jacobian:
            gen.add(f.jacobian())
        gen.generate(tmp + os.sep)
        code = Path(tmp, cname).read_bytes()
        out_dir = cache_dir()
        if upgrade:
            better = _library(f, code, upgrade)
            if better.exists():
                return ca.external(f.name(), str(better))
        lib = _library(f, code, flags)
        if not lib.exists():
            out_dir.mkdir(parents=True, exist_ok=True)
            tmp_lib = Path(tmp, lib.name)
            cmd = [cc, "-shared", "-fPIC", *flags, "-o", str(tmp_lib), str(Path(tmp, cname)), "-lm"]
            # a signal that came during the code generation (inside CasADi: recorded, not raised) stops
            # here, not after a compile of a second or more
            check("while compiling")
            res = subprocess.run(cmd, capture_output=True, text=True)
            check("while compiling")
            if res.returncode != 0:
                warnings.warn(f"compiling {f.name()} failed ({res.stderr.strip()[:200]}); using the VM", stacklevel=2)
                return f
            shutil.move(str(tmp_lib), lib.with_suffix(".tmp"))
            os.replace(lib.with_suffix(".tmp"), lib)
        if upgrade and os.environ.get("GHV_CASADI_BACKGROUND_COMPILE", "1") != "0":
            _build_later(cc, code, better, upgrade)            # after this build: it is the one waited for
    return ca.external(f.name(), str(lib))
