"""Aerodynamic tables in, with provenance: reading, generating and merging them.

A table is a set of points ``(regime, coefficient, part, mach, alpha_deg, deflection_deg) -> value``,
each with its ``source``.  ``part`` is a term of the build-up of :mod:`.keshmiri` (``basic``,
``beta``, ``right_elevon``, ``left_elevon``, ``rudder``, ``p``, ``q``, ``r``): the value of a
``basic`` part is the coefficient of the undeflected vehicle, of a surface part its increment,
of ``beta`` / ``p`` / ``q`` / ``r`` the derivative with respect to sideslip [1/rad] or the
normalised rate.  Keshmiri et al. (AIAA 2006-8087) built the GHV database so, from wind-tunnel data,
APAS and STARS CFD, merged and fitted.

Inputs:

* **long-format CSV** (:func:`read_csv`), one point a row, with the columns ``regime, coefficient,
  part, mach, alpha_deg, deflection_deg, value, source`` (``deflection_deg`` empty or 0 for the
  parts without a surface) and a header comment that states the conventions::

      # ghv_casadi aero table
      # angles: deg
      # deflections: trailing edge up positive (elevons), trailing edge left positive (rudder)
      regime,coefficient,part,mach,alpha_deg,deflection_deg,value,source

  A missing angle-unit line, a missing column, a non-numeric or non-finite value, an unknown
  regime / coefficient / part, or two rows at the same point with different values from the same
  source: a :class:`~ghv_casadi.errors.DataFileError` naming the file, the row and the column.
* **the NASA-breakpoint JSON** of the project (``models/ghv/aero_tables_nasa_breakpoints.json``,
  :func:`read_breakpoint_json`): the whole blended database at the TM-102610 breakpoints; each Mach
  is given to the regime whose range holds it (:data:`REGIME_MACH`).
* **a polynomial file** evaluated at a grid (:func:`tables_from_polynomials`), e.g. to test a refit.

:func:`merge` ranks the sources (``priority``, e.g. wind tunnel > CFD > engineering code), keeps at
each point the value of the best source that has it, and records which source gave it;
:func:`coverage` says which source supplies which (Mach, alpha) cells.
"""
import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...core.data import load_json, models_dir
from ...errors import DataFileError
from .aero import COEFFICIENTS, CONTROL_PARTS, PARTS, REGIMES

COLUMNS = ("regime", "coefficient", "part", "mach", "alpha_deg", "deflection_deg", "value", "source")
#: the Mach range each regime is fitted over when a table carries no regime (the K05 regimes)
REGIME_MACH = {"subsonic": (0.0, 1.25), "supersonic": (1.25, 4.0), "hypersonic": (4.0, 30.0)}
MAX_TABLE_BYTES = 50_000_000
#: the angles a table may hold [deg]: the build-up (body-axis coefficients, linear beta and rate
#: derivatives, one surface at a time) is a small-to-moderate-angle model; beyond these it is not one
ALPHA_RANGE_DEG = (-45.0, 45.0)
DEFLECTION_RANGE_DEG = (-45.0, 45.0)


@dataclass
class Points:
    """The points of one (regime, coefficient, part): arrays of Mach, alpha [deg], deflection [deg],
    value, and the source of each point."""

    mach: np.ndarray
    alpha_deg: np.ndarray
    deflection_deg: np.ndarray
    value: np.ndarray
    source: list = field(default_factory=list)

    def __len__(self):
        return len(self.value)


@dataclass
class AeroTables:
    """Tables keyed by (regime, coefficient, part) -> :class:`Points`; ``origin``: where they came from."""

    points: dict
    origin: str = ""

    def keys(self):
        return sorted(self.points, key=lambda k: (REGIMES.index(k[0]), COEFFICIENTS.index(k[1]), PARTS.index(k[2])))

    def sources(self):
        return sorted({s for p in self.points.values() for s in p.source})

    def __len__(self):
        return sum(len(p) for p in self.points.values())


def _key(regime, coefficient, part):
    return (regime, coefficient, part)


def read_csv(path):
    """Read a long-format table (see the module docstring) -> :class:`AeroTables`."""
    path = Path(path)
    if not path.is_file():
        raise DataFileError(path, "<file>", "file not found")
    if path.stat().st_size > MAX_TABLE_BYTES:
        raise DataFileError(path, "<file>", f"larger than a table may be ({MAX_TABLE_BYTES:,} bytes)")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise DataFileError(path, "<file>", f"not UTF-8 text (byte {exc.start})") from None
    header = [ln for ln in text.splitlines() if ln.startswith("#")]
    angles = [ln.split(":", 1)[1].strip() for ln in header if ln.lstrip("# ").lower().startswith("angles:")]
    if not angles:
        raise DataFileError(path, "<header>", "angle units missing: add a line '# angles: deg'")
    if angles[0] != "deg":
        raise DataFileError(path, "<header>", f"angles: {angles[0]!r}; the tables take degrees ('# angles: deg')")
    body = [ln for ln in text.splitlines() if not ln.startswith("#")]
    reader = csv.DictReader(io.StringIO("\n".join(body)))
    if reader.fieldnames is None:
        raise DataFileError(path, "<header>", f"no column header; need {', '.join(COLUMNS)}")
    missing = [c for c in COLUMNS if c not in reader.fieldnames]
    if missing:
        raise DataFileError(path, "<header>", f"missing column(s) {', '.join(missing)}; need {', '.join(COLUMNS)}")
    extra = [c for c in reader.fieldnames if c not in COLUMNS]
    if extra or len(set(reader.fieldnames)) != len(reader.fieldnames):
        raise DataFileError(path, "<header>", f"unknown or repeated column(s) {', '.join(extra) or 'repeated'}; "
                            f"the columns are {', '.join(COLUMNS)}")
    line_of = [i + 1 for i, ln in enumerate(text.splitlines()) if not ln.startswith("#")][1:]
    acc = {}
    seen = {}
    for n, row in enumerate(reader):
        line = line_of[n] if n < len(line_of) else n + 2

        def bad(col, why, line=line):
            raise DataFileError(path, f"row {line}, column {col}", why)

        regime, coeff, part = row["regime"].strip(), row["coefficient"].strip(), row["part"].strip()
        if regime not in REGIMES:
            bad("regime", f"{regime!r} is not one of {', '.join(REGIMES)}")
        if coeff not in COEFFICIENTS:
            bad("coefficient", f"{coeff!r} is not one of {', '.join(COEFFICIENTS)}")
        if part not in PARTS:
            bad("part", f"{part!r} is not one of {', '.join(PARTS)}")
        nums = {}
        for col in ("mach", "alpha_deg", "deflection_deg", "value"):
            raw = (row[col] or "").strip()
            if raw == "" and col == "deflection_deg" and part not in CONTROL_PARTS:
                nums[col] = 0.0
                continue
            try:
                v = float(raw)
            except ValueError:
                bad(col, f"{raw!r} is not a number")
            if not math.isfinite(v):
                bad(col, f"{raw!r} is not finite")
            nums[col] = v
        if None in row:                  # more cells than columns
            bad("value", f"{len(row[None])} cell(s) beyond the {len(COLUMNS)} columns")
        why = check_point(regime, part, nums["mach"], nums["alpha_deg"], nums["deflection_deg"])
        if why:
            bad(why[0], why[1])
        source = (row["source"] or "").strip()
        if not source:
            bad("source", "empty: every point names its source")
        point = (regime, coeff, part, nums["mach"], nums["alpha_deg"], nums["deflection_deg"], source)
        if point in seen and seen[point][0] != nums["value"]:
            bad("value", f"{nums['value']!r} differs from row {seen[point][1]} ({seen[point][0]!r}) at the same "
                         "point and source")
        seen[point] = (nums["value"], line)
        acc.setdefault(_key(regime, coeff, part), []).append(
            (nums["mach"], nums["alpha_deg"], nums["deflection_deg"], nums["value"], source))
    if not acc:
        raise DataFileError(path, "<file>", "no data rows")
    return AeroTables({k: _points(v) for k, v in acc.items()}, str(path))


def check_point(regime, part, mach, alpha_deg, deflection_deg):
    """None, or (column, why) when a table point is not one the model can hold: its Mach outside its
    regime's range (:data:`REGIME_MACH`), an angle outside :data:`ALPHA_RANGE_DEG` /
    :data:`DEFLECTION_RANGE_DEG`, or a deflection on a part that is not a surface's."""
    lo, hi = REGIME_MACH[regime]
    if not lo <= mach <= hi:
        return "mach", f"{mach:g} is outside the {regime} range [{lo:g}, {hi:g}]"
    if not ALPHA_RANGE_DEG[0] <= alpha_deg <= ALPHA_RANGE_DEG[1]:
        return "alpha_deg", f"{alpha_deg:g} deg is outside [{ALPHA_RANGE_DEG[0]:g}, {ALPHA_RANGE_DEG[1]:g}] deg"
    if part not in CONTROL_PARTS and deflection_deg != 0.0:
        return "deflection_deg", f"{deflection_deg:g}: the part {part!r} has no deflection (leave it empty)"
    if not DEFLECTION_RANGE_DEG[0] <= deflection_deg <= DEFLECTION_RANGE_DEG[1]:
        return "deflection_deg", (f"{deflection_deg:g} deg is outside [{DEFLECTION_RANGE_DEG[0]:g}, "
                                  f"{DEFLECTION_RANGE_DEG[1]:g}] deg")
    return None


def _points(rows):
    arr = np.array([r[:4] for r in rows], float)
    return Points(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], [r[4] for r in rows])


def csv_text(tables):
    """The long-format CSV text of ``tables``."""
    buf = io.StringIO()
    buf.write("# ghv_casadi aero table\n# angles: deg\n"
              "# deflections: trailing edge up positive (elevons), trailing edge left positive (rudder)\n")
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(COLUMNS)
    for k in tables.keys():
        p = tables.points[k]
        for i in range(len(p)):
            wr.writerow([*k, repr(float(p.mach[i])), repr(float(p.alpha_deg[i])), repr(float(p.deflection_deg[i])),
                         repr(float(p.value[i])), p.source[i]])
    return buf.getvalue()


def read_breakpoint_json(path):
    """The project's NASA-breakpoint tables (``ghv_casadi.aero_tables/1``) -> :class:`AeroTables`, each
    Mach given to the regime of :data:`REGIME_MACH` that holds it (the regimes' shared breakpoints,
    Mach 1.25 and 4.0, go to both)."""
    path = Path(path)
    doc = load_json(path)
    if doc.get("schema") != "ghv_casadi.aero_tables/1":
        raise DataFileError(path, "schema", f"expected 'ghv_casadi.aero_tables/1', got {doc.get('schema')!r}")
    bp = doc.get("breakpoints") or {}
    try:
        machs = np.asarray(bp["mach"], float)
        alphas = np.asarray(bp["alpha_deg"], float)
        defl = np.asarray(bp["deflection_deg"], float)
    except (KeyError, TypeError, ValueError):
        raise DataFileError(path, "breakpoints", "need mach, alpha_deg and deflection_deg lists") from None
    for name, axis, (lo, hi) in (("mach", machs, (0.0, REGIME_MACH["hypersonic"][1])),
                                 ("alpha_deg", alphas, ALPHA_RANGE_DEG),
                                 ("deflection_deg", defl, DEFLECTION_RANGE_DEG)):
        if axis.ndim != 1 or not axis.size or not np.all(np.isfinite(axis)) or np.any(np.diff(axis) <= 0):
            raise DataFileError(path, f"breakpoints.{name}",
                                "a non-empty list of finite, increasing numbers is required")
        if axis[0] < lo or axis[-1] > hi:
            raise DataFileError(path, f"breakpoints.{name}", f"{axis[0]:g}..{axis[-1]:g} is outside [{lo:g}, {hi:g}]")
    source = str(doc.get("name", path.stem))
    acc = {}
    tables = doc.get("tables") or {}
    if not isinstance(tables, dict) or not all(isinstance(v, dict) for v in tables.values()):
        raise DataFileError(path, "tables", "an object {coefficient: {part: values}} is required")
    for coeff, parts in tables.items():
        if coeff not in COEFFICIENTS:
            raise DataFileError(path, f"tables.{coeff}", f"not one of {', '.join(COEFFICIENTS)}")
        for part, values in parts.items():
            if part not in PARTS:
                raise DataFileError(path, f"tables.{coeff}.{part}", f"not one of {', '.join(PARTS)}")
            try:
                v = np.asarray(values, float)
            except (TypeError, ValueError):
                raise DataFileError(path, f"tables.{coeff}.{part}", "not a rectangular array of numbers "
                                    "(ragged rows or a value that is not a number)") from None
            surface = part in CONTROL_PARTS
            want = (len(machs), len(alphas), len(defl)) if surface else (len(machs), len(alphas))
            if v.shape != want:
                raise DataFileError(path, f"tables.{coeff}.{part}", f"shape {v.shape}, expected {want}")
            if not np.all(np.isfinite(v)):
                raise DataFileError(path, f"tables.{coeff}.{part}", "non-finite values")
            for regime, (lo, hi) in REGIME_MACH.items():
                sel = [i for i, m in enumerate(machs) if lo <= m <= hi]
                rows = []
                for i in sel:
                    for j, a in enumerate(alphas):
                        if surface:
                            rows += [(machs[i], a, d, v[i, j, k], source) for k, d in enumerate(defl)]
                        else:
                            rows.append((machs[i], a, 0.0, v[i, j], source))
                if rows:
                    acc[_key(regime, coeff, part)] = rows
    if not acc:
        raise DataFileError(path, "tables", "no tables")
    return AeroTables({k: _points(r) for k, r in acc.items()}, str(path))


def tables_from_polynomials(path=None, machs=None, alphas_deg=None, deflections_deg=None, source="polynomials",
                            regimes=REGIMES, machs_per_regime=12):
    """Each regime's polynomials of a coefficient file (default the shipped K05 file) evaluated, as
    printed (no blend, no clipping, zero-deflection residuals kept), on a grid: the NASA TM-102610
    alpha and deflection breakpoints (9 and 5), and in Mach (unless ``machs`` is given) the NASA Mach
    breakpoints inside the regime's range (:data:`REGIME_MACH`, within the data's 0.3-24.2) together
    with ``machs_per_regime`` evenly spaced ones: the NASA grid alone has 3 Machs in each of the
    subsonic and supersonic ranges, too few to identify their 5th-power Mach terms."""
    from .aero import MACH_RANGE, AeroOptions, KeshmiriAero
    aero = KeshmiriAero(AeroOptions.as_published(transonic_drag="rise"), path)
    bp = load_json(models_dir() / "ghv" / "aero_tables_nasa_breakpoints.json")["breakpoints"]
    alphas = np.asarray(alphas_deg if alphas_deg is not None else bp["alpha_deg"], float)
    defl = np.asarray(deflections_deg if deflections_deg is not None else bp["deflection_deg"], float)
    acc = {}
    for regime in regimes:
        if machs is not None:
            grid = np.asarray(machs, float)
        else:
            lo, hi = max(REGIME_MACH[regime][0], MACH_RANGE[0]), min(REGIME_MACH[regime][1], MACH_RANGE[1])
            nasa = [m for m in bp["mach"] if lo <= m <= hi]
            grid = np.unique(np.round(np.concatenate([nasa, np.linspace(lo, hi, machs_per_regime)]), 12))
        for coeff in COEFFICIENTS:
            for part, (sign, poly) in aero.fits[regime][coeff].items():
                rows = []
                for m in grid:
                    for a in alphas:
                        cla = aero.fits[regime]["CL"]["basic"][1](alpha=a, mach=m)
                        if part in CONTROL_PARTS:
                            for d in defl:
                                rows.append((m, a, d, sign * float(poly(alpha=a, mach=m, delta=d, CLa=cla)), source))
                        else:
                            rows.append((m, a, 0.0, sign * float(poly(alpha=a, mach=m, CLa=cla)), source))
                acc[_key(regime, coeff, part)] = rows
    return AeroTables({k: _points(r) for k, r in acc.items()}, f"{source}: {aero.path}")


def merge(tables, priority=None):
    """Merge several :class:`AeroTables` point by point: at each (regime, coefficient, part, Mach,
    alpha, deflection) the value of the highest-priority source that has it (``priority``: source
    names, best first; default the order of ``tables``' sources as given), its source kept.  Gaps in
    a better source are filled from the next."""
    all_sources = []
    for t in tables:
        for s in t.sources():
            if s not in all_sources:
                all_sources.append(s)
    order = list(priority or all_sources)
    for s in all_sources:
        if s not in order:
            raise DataFileError("<merge>", "priority", f"source {s!r} has no rank; ranked: {', '.join(order)}")
    rank = {s: i for i, s in enumerate(order)}
    best = {}
    for t in tables:
        for k, p in t.points.items():
            for i in range(len(p)):
                pt = (k, float(p.mach[i]), float(p.alpha_deg[i]), float(p.deflection_deg[i]))
                cand = (rank[p.source[i]], float(p.value[i]), p.source[i])
                if pt not in best or cand[0] < best[pt][0]:
                    best[pt] = cand
    acc = {}
    for (k, m, a, d), (_, v, s) in sorted(best.items(), key=lambda kv: (kv[0][0], kv[0][1:])):
        acc.setdefault(k, []).append((m, a, d, v, s))
    return AeroTables({k: _points(r) for k, r in acc.items()}, " + ".join(t.origin for t in tables))


def coverage(tables):
    """Rows ``{regime, coefficient, part, mach, alpha_deg, source, points}``: which source supplies
    which (Mach, alpha) cell of each table."""
    rows = {}
    for k, p in tables.points.items():
        for i in range(len(p)):
            cell = (*k, float(p.mach[i]), float(p.alpha_deg[i]), p.source[i])
            rows[cell] = rows.get(cell, 0) + 1
    return [{"regime": r, "coefficient": c, "part": pt, "mach": m, "alpha_deg": a, "source": s, "points": n}
            for (r, c, pt, m, a, s), n in sorted(rows.items())]
