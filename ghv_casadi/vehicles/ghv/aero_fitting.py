"""Least-squares polynomial fits of aerodynamic tables, written as a coefficient file the model flies.

Keshmiri et al. (AIAA 2006-8087) fit each of the GHV's 80+ tables with a multivariable polynomial of
up to 7th order, its terms chosen by the sum of squared errors.  Here, per (regime, coefficient,
part) of :class:`~.database.AeroTables`:

* the design matrix of monomials in Mach, alpha [deg], the deflection [deg] (surface parts) and,
  for the published structure, the regime's basic lift CLa (as :mod:`.keshmiri` evaluates it);
* each column scaled to unit maximum magnitude, then ``numpy.linalg.lstsq`` (an SVD) with one step
  of iterative refinement: the condition number reported is that of the scaled matrix;
* the terms, by ``select``:

  - ``'published'``: the term structure of a template coefficient file (default the shipped K05 file);
  - ``'cv'``: every monomial of total order <= n (each variable's power below its number of distinct
    values in the data), for n = 0 .. ``max_order``; ``folds``-fold cross-validated mean squared error
    (folds drawn with a fixed seed), and the lowest order within one standard error of the least
    (the one-standard-error rule: a guard against fitting the noise);
  - ``'aic'``: the same candidates, the order minimising Akaike's criterion with its small-sample
    correction, AICc = n ln(SSE/n) + 2k + 2k(k+1)/(n-k-1) (Hurvich & Tsai, 1989);

* ``zero_at_zero_deflection`` (default True, automatic selection only): a surface increment keeps
  only monomials with a power of the deflection, so it is exactly zero undeflected (the TM's
  definition of an increment).

The result is a ``ghv_casadi.aero_polynomials/1`` document, the schema of
``models/ghv/aero_keshmiri2005.json``, with a fit report per table (terms, SSE, RMS and maximum
error, condition number, points, order); the GHV model loads it (``aero = "file:PATH"``, ``--aero
PATH``) with the same regime blends and validity policy as the published set.
"""
import copy
from dataclasses import dataclass
from itertools import product

import numpy as np

from ...core.data import load_json, models_dir, resolve_in
from ...errors import DataFileError, GHVInputError
from ...physics.aero.polynomial import Polynomial
from .aero import COEFFICIENTS, CONTROL_PARTS, DEFAULT_FILE, REGIMES

SELECTIONS = ("cv", "aic", "published")
SCHEMA = "ghv_casadi.aero_polynomials/1"
ORDER = ("mach", "alpha", "delta", "CLa")


def monomial_text(powers):
    """``{'mach': 2, 'alpha': 1}`` -> ``'mach^2 alpha'`` (the data files' form)."""
    out = []
    for name in ORDER:
        k = powers.get(name, 0)
        if k:
            out.append(name if k == 1 else f"{name}^{k}")
    return " ".join(out)


@dataclass
class FitReport:
    """One fitted table: its key, the terms ``[(coefficient, {factor: power})]``, and the fit's quality."""

    regime: str
    coefficient: str
    part: str
    terms: list
    points: int
    sse: float
    rms: float
    max_error: float
    condition: float
    order: int
    selection: str
    cv_mse: float = None

    def as_dict(self):
        return {"regime": self.regime, "coefficient": self.coefficient, "part": self.part,
                "terms": [monomial_text(p) or "1" for _, p in self.terms], "points": self.points, "sse": self.sse,
                "rms": self.rms, "max_error": self.max_error, "condition": self.condition, "order": self.order,
                "selection": self.selection, "cv_mse": self.cv_mse}


def _columns(points, monomials, cla=None):
    vars_ = {"mach": points.mach, "alpha": points.alpha_deg, "delta": points.deflection_deg}
    if cla is not None:
        vars_["CLa"] = cla
    X = np.ones((len(points), len(monomials)))
    for j, powers in enumerate(monomials):
        for name, k in powers.items():
            if name not in vars_:
                raise GHVInputError(f"fit: the term {monomial_text(powers)!r} needs {name!r}, which the table lacks")
            X[:, j] *= vars_[name] ** k
    return X


def _lstsq(X, y):
    """Column-scaled least squares -> (coefficients, condition number of the scaled matrix)."""
    scale = np.max(np.abs(X), axis=0)
    scale[scale == 0] = 1.0
    Xs = X / scale
    c, *_ = np.linalg.lstsq(Xs, y, rcond=None)
    dc, *_ = np.linalg.lstsq(Xs, y - Xs @ c, rcond=None)      # one step of iterative refinement
    c = c + dc
    sv = np.linalg.svd(Xs, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else float("inf")
    return c / scale, cond


def candidates(points, order, surface, zero_at_zero=True):
    """The monomials of total order <= ``order`` in Mach, alpha (and the deflection for a surface),
    each variable's power below its number of distinct values in ``points``."""
    limits = {"mach": len(np.unique(points.mach)) - 1, "alpha": len(np.unique(points.alpha_deg)) - 1}
    if surface:
        limits["delta"] = len(np.unique(points.deflection_deg)) - 1
    names = list(limits)
    out = []
    for powers in product(*[range(min(order, limits[n]) + 1) for n in names]):
        if sum(powers) > order:
            continue
        p = {n: k for n, k in zip(names, powers) if k}
        if surface and zero_at_zero and p.get("delta", 0) == 0:
            continue
        out.append(p)
    out.sort(key=lambda p: (sum(p.values()), [-p.get(n, 0) for n in ORDER]))
    return out


def _folds(n, folds, seed):
    rng = np.random.default_rng(seed)
    idx = rng.permutation(n)
    return np.array_split(idx, min(folds, n))


def _cv_mse(X, y, folds, seed):
    """(mean, standard error) of the held-out mean squared error over the folds."""
    errs = []
    for test in _folds(len(y), folds, seed):
        train = np.setdiff1d(np.arange(len(y)), test)
        if len(train) < X.shape[1]:
            return np.inf, 0.0
        c, _ = _lstsq(X[train], y[train])
        errs.append(float(np.mean((X[test] @ c - y[test]) ** 2)))
    errs = np.array(errs)
    return float(errs.mean()), float(errs.std(ddof=1) / np.sqrt(len(errs))) if len(errs) > 1 else 0.0


def fit_points(points, key, select="cv", max_order=7, template_terms=None, cla=None, zero_at_zero=True, folds=5,
               seed=0):
    """Fit one table -> :class:`FitReport`."""
    regime, coeff, part = key
    surface = part in CONTROL_PARTS
    y = points.value
    if select == "published":
        if not template_terms:
            raise GHVInputError(f"fit: the template has no {regime}.{coeff}.{part} to take the terms from")
        monomials = [p for _, p in template_terms]
        X = _columns(points, monomials, cla)
        c, cond = _lstsq(X, y)
        order = max((sum(p.values()) for p in monomials), default=0)
        cv = None
    else:
        scored = []
        for n in range(0, max_order + 1):
            monomials = candidates(points, n, surface, zero_at_zero)
            if not monomials or len(monomials) >= len(y):
                continue
            X = _columns(points, monomials)
            if select == "cv":
                score, se = _cv_mse(X, y, folds, seed)
            else:
                c, _ = _lstsq(X, y)
                sse = float(np.sum((X @ c - y) ** 2))
                k, nn = len(monomials), len(y)
                corr = 2 * k * (k + 1) / (nn - k - 1) if nn - k - 1 > 0 else np.inf
                score, se = nn * np.log(max(sse, 1e-300) / nn) + 2 * k + corr, 0.0
            scored.append((score, se, n, monomials))
            best = min(scored, key=lambda t: t[0])
            if n - best[2] >= 2:
                break                       # two orders without improvement: stop
        if not scored:
            raise GHVInputError(f"fit: {regime}.{coeff}.{part}: too few points ({len(y)}) for any polynomial")
        best = min(scored, key=lambda t: t[0])
        if select == "cv":
            # the one-standard-error rule: the lowest order within one standard error of the best
            best = next(t for t in scored if t[0] <= best[0] + best[1])
        score, _, order, monomials = best
        X = _columns(points, monomials)
        c, cond = _lstsq(X, y)
        cv = score if select == "cv" else None
    r = X @ c - y
    return FitReport(regime, coeff, part, [(float(ci), p) for ci, p in zip(c, monomials)], len(y),
                     float(np.sum(r ** 2)), float(np.sqrt(np.mean(r ** 2))), float(np.max(np.abs(r))), cond, order,
                     select, cv)


def _template(path):
    """(document, {(regime, coefficient, part): terms or ("mirror", of, sign)}) of a coefficient file;
    a file that is not one is a :class:`DataFileError` naming it."""
    doc = load_json(path)
    regimes = doc.get("regimes") if isinstance(doc, dict) else None
    if not isinstance(regimes, dict) or not regimes:
        raise DataFileError(path, "regimes", "missing: not a coefficient file (regimes.REGIME.COEFFICIENT.PART)")
    out = {}
    for regime, coeffs in regimes.items():
        for coeff, parts in (coeffs.items() if isinstance(coeffs, dict) else [(None, None)]):
            for part, entry in (parts.items() if isinstance(parts, dict) else [(None, None)]):
                key = f"regimes.{regime}.{coeff}.{part}"
                if not isinstance(entry, dict) or not ("terms" in entry or "mirror_of" in entry):
                    raise DataFileError(path, key, "an object with 'terms' (or 'mirror_of') is required")
                if "terms" in entry:
                    out[(regime, coeff, part)] = Polynomial.from_data(entry["terms"], path, key).terms
                else:
                    out[(regime, coeff, part)] = ("mirror", entry["mirror_of"], entry.get("sign", 1))
    return doc, out


def fit_tables(tables, select="cv", max_order=7, template=None, zero_at_zero_deflection=True, folds=5, seed=0,
               name="fitted", progress=None):
    """Fit every table of ``tables`` -> (coefficient document, [FitReport]).

    ``template``: the coefficient file whose term structure ``'published'`` uses and whose units,
    notes and mirrored parts (the left elevon as the right one) the result keeps (default the shipped
    K05 file).  Tables the template mirrors (``mirror_of``) are written as mirrors, not fitted.
    """
    if select not in SELECTIONS:
        raise GHVInputError(f"select: {select!r} is not one of {', '.join(SELECTIONS)}")
    if not (isinstance(max_order, int) and 1 <= max_order <= 7):
        raise GHVInputError(f"max_order: an integer in 1..7 is required, got {max_order!r}")
    tpath = template or (models_dir() / DEFAULT_FILE)
    tdoc, tterms = _template(tpath)
    regimes = {}
    reports = []
    keys = tables.keys()
    # the basic lift first: the published structure's CLa factor is the regime's fitted basic CL
    keys = sorted(keys, key=lambda k: (k[0], (k[1], k[2]) != ("CL", "basic")))
    cl_fit = {}
    for i, key in enumerate(keys):
        regime, coeff, part = key
        t = tterms.get(key)
        if isinstance(t, tuple) and t and t[0] == "mirror":
            regimes.setdefault(regime, {}).setdefault(coeff, {})[part] = {"mirror_of": t[1], "sign": t[2]}
            continue
        pts = tables.points[key]
        cla = None
        if select == "published" and t and any("CLa" in p for _, p in t):
            if regime not in cl_fit:
                raise GHVInputError(f"fit: {regime}.{coeff}.{part} uses CLa but {regime}.CL.basic was not fitted")
            cla = Polynomial(cl_fit[regime])(mach=pts.mach, alpha=pts.alpha_deg)
        rep = fit_points(pts, key, select, max_order, t if select == "published" else None, cla,
                         zero_at_zero_deflection, folds, seed)
        if (coeff, part) == ("CL", "basic"):
            cl_fit[regime] = rep.terms
        reports.append(rep)
        regimes.setdefault(regime, {}).setdefault(coeff, {})[part] = {
            "terms": [[c, monomial_text(p)] for c, p in rep.terms]}
        if progress is not None:
            progress(i + 1, len(keys), key)
    # the template's mirrors of a fitted part
    for key, t in tterms.items():
        regime, coeff, part = key
        if isinstance(t, tuple) and t and t[0] == "mirror" and regime in regimes and coeff in regimes[regime]:
            if t[1] in regimes[regime][coeff]:
                regimes[regime][coeff].setdefault(part, {"mirror_of": t[1], "sign": t[2]})
    ordered = {r: {c: regimes[r][c] for c in COEFFICIENTS if c in regimes[r]} for r in REGIMES if r in regimes}
    doc = {"schema": SCHEMA, "name": name,
           "source": f"least-squares fit ({select}, max order {max_order}) of {tables.origin} by ghv_casadi",
           "units": copy.deepcopy(tdoc.get("units", {})),
           "notes": [f"fitted from the sources {', '.join(tables.sources())}; term structure "
                     + ("of " + str(tpath) if select == "published" else f"chosen by {select}")],
           "regimes": ordered, "fit_report": [r.as_dict() for r in reports]}
    return doc, reports


def missing_for_a_model(doc):
    """What a fitted document lacks to be flown (every regime, coefficient, and CL/CD/Cm basic)."""
    out = []
    for regime in REGIMES:
        reg = doc["regimes"].get(regime)
        if reg is None:
            out.append(regime)
            continue
        for coeff in COEFFICIENTS:
            if coeff not in reg:
                out.append(f"{regime}.{coeff}")
            elif coeff in ("CL", "CD", "Cm") and "basic" not in reg[coeff]:
                out.append(f"{regime}.{coeff}.basic")
    return out


@dataclass
class AeroFit:
    """A fit from files: the coefficient document, the per-table reports, the merged tables."""

    doc: dict
    reports: list
    tables: object

    @property
    def missing(self):
        """What the document lacks to be flown (see :func:`missing_for_a_model`)."""
        return missing_for_a_model(self.doc)

    def residuals(self, coefficient):
        """``[(regime, part, alpha_deg array, mach array, fit - data array)]`` of ``coefficient``'s tables
        (those whose structure uses CLa are evaluated with the regime's fitted basic lift)."""
        cl = {r.regime: r.terms for r in self.reports if (r.coefficient, r.part) == ("CL", "basic")}
        out = []
        for rep in self.reports:
            if rep.coefficient != coefficient:
                continue
            pts = self.tables.points[(rep.regime, rep.coefficient, rep.part)]
            mons = [p for _, p in rep.terms]
            cla = Polynomial(cl[rep.regime])(mach=pts.mach, alpha=pts.alpha_deg) \
                if any("CLa" in p for p in mons) and rep.regime in cl else None
            X = _columns(pts, mons, cla)
            out.append((rep.regime, rep.part, pts.alpha_deg, pts.mach, X @ np.array([c for c, _ in rep.terms])
                        - pts.value))
        return out

    def coverage(self):
        from .aero_database import coverage
        return coverage(self.tables)


def fit_files(paths, select="cv", max_order=7, priority=None, template=None, keep_residuals=False, name="fitted",
              progress=None):
    """Read tables (``.csv`` long format, ``.json`` breakpoint tables), merge them by ``priority`` and fit
    them -> :class:`AeroFit`.  A bare name of a shipped table (``models/ghv/``) works.  ``progress``:
    called with one line once every input is read and checked, before the fitting starts."""

    from .aero_database import merge, read_breakpoint_json, read_csv
    tabs = []
    for f in paths:
        path = resolve_in(f, models_dir() / "ghv")
        if path.suffix.lower() == ".json":
            tabs.append(read_breakpoint_json(path))
        elif path.suffix.lower() == ".csv":
            tabs.append(read_csv(path))
        else:
            raise GHVInputError(f"tables: {f!r} must be a .csv (long format) or .json (breakpoint tables)")
    merged = merge(tabs, priority) if len(tabs) > 1 or priority else tabs[0]
    _template(template or (models_dir() / DEFAULT_FILE))          # checked before the work
    if progress is not None:
        progress(f"fitting {len(merged.keys())} tables ({len(merged):,} points) of {', '.join(map(str, paths))} "
                 f"by {select} (max order {max_order})")
    doc, reports = fit_tables(merged, select, max_order, template, zero_at_zero_deflection=not keep_residuals,
                              name=name)
    return AeroFit(doc, reports, merged)
