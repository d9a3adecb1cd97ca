"""Convert the Keshmiri (AIAA 2005-6257) polynomial tables (tests/data/keshmiri2005_polynomials.md) to JSON.

Developer tool, run once to create ``models/ghv/aero_keshmiri2005.json``; the JSON (not this script)
is the project's data.  Usage::

    python tools/extract_keshmiri_fits.py tests/data/keshmiri2005_polynomials.md models/ghv/aero_keshmiri2005.json

Only the numbers and the term structure are taken from the markdown; each term is stored as
``[coefficient, "factor^power factor ..."]`` with the factors ``alpha`` (deg), ``mach``,
``delta`` (the surface's own deflection, deg) and ``CLa`` (basic-vehicle lift of the same regime).
"""
import json
import re
import sys

KEYS = {
    "C_L,a": ("CL", "basic"), "C_L,δa": ("CL", "right_elevon"), "C_L,δe": ("CL", "left_elevon"),
    "C_D,a": ("CD", "basic"), "C_D,δa": ("CD", "right_elevon"), "C_D,δe": ("CD", "left_elevon"),
    "C_D,δr": ("CD", "rudder"),
    "C_Yβ": ("CY", "beta"), "C_Y,δa": ("CY", "right_elevon"), "C_Y,δe": ("CY", "left_elevon"),
    "C_Y,δr": ("CY", "rudder"),
    "C_lβ": ("Cl", "beta"), "C_l,δa": ("Cl", "right_elevon"), "C_l,δe": ("Cl", "left_elevon"),
    "C_l,δr": ("Cl", "rudder"), "C_lr": ("Cl", "r"), "C_lp": ("Cl", "p"),
    "C_m,a": ("Cm", "basic"), "C_m,δa": ("Cm", "right_elevon"), "C_m,δe": ("Cm", "left_elevon"),
    "C_m,δr": ("Cm", "rudder"), "C_mq": ("Cm", "q"),
    "C_nβ": ("Cn", "beta"), "C_n,δa": ("Cn", "right_elevon"), "C_n,δe": ("Cn", "left_elevon"),
    "C_n,δr": ("Cn", "rudder"), "C_np": ("Cn", "p"), "C_nr": ("Cn", "r"),
}
FACTOR = {"α": "alpha", "M": "mach", "δa": "delta", "δe": "delta", "δr": "delta", "C_La": "CLa"}
TERM = re.compile(r"([+-−]?)\s*(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?)((?:·(?:C_La|δa|δe|δr|α|M)(?:\^\d+)?)*)")


def parse_poly(text):
    text = text.replace("−", "-").strip()
    terms, pos = [], 0
    for m in TERM.finditer(text):
        if text[pos:m.start()].strip():
            raise ValueError(f"unparsed text {text[pos:m.start()]!r} in {text!r}")
        sign = -1.0 if m.group(1) == "-" else 1.0
        factors = []
        for f in m.group(3).split("·")[1:]:
            name, _, power = f.partition("^")
            factors.append(FACTOR[name] + (f"^{power}" if power and power != "1" else ""))
        terms.append([sign * float(m.group(2)), " ".join(factors)])
        pos = m.end()
    if text[pos:].strip():
        raise ValueError(f"unparsed tail {text[pos:]!r}")
    return terms


def main(src, dst):
    regime, out = None, {}
    for line in open(src, encoding="utf-8"):
        h = re.match(r"#### (Subsonic|Supersonic|Hypersonic) set", line)
        if h:
            regime = h.group(1).lower()
            out[regime] = {}
            continue
        if line.startswith("### 2.5"):
            break
        m = re.match(r"- \*\*(\S+)[^*]*\*\* = (.*)", line.strip())
        if not (regime and m):
            continue
        coeff, part = KEYS[m.group(1)]
        body = m.group(2).strip()
        entry = out[regime].setdefault(coeff, {})
        if body.startswith("identical to"):
            entry[part] = {"mirror_of": "right_elevon", "sign": 1}
        elif body.startswith("−(") or body.startswith("-("):
            entry[part] = {"mirror_of": "right_elevon", "sign": -1}
        else:
            entry[part] = {"terms": parse_poly(body)}
    doc = {
        "schema": "ghv_casadi.aero_polynomials/1",
        "name": "keshmiri2005",
        "source": ("Keshmiri, Colgren, Mirmirani, 'Development of an Aerodynamic Database for a Generic "
                   "Hypersonic Air Vehicle', AIAA 2005-6257, section IV; transcribed from the paper's tables "
                   "(read on the page images, where the text layer loses the Greek letters) and cross-checked "
                   "against the GHV_open MATLAB code and an independent C++ transcription; the reference text "
                   "is tests/data/keshmiri2005_polynomials.md."),
        "units": {"alpha": "deg", "delta": "deg (the surface's own deflection, trailing edge up / "
                  "rudder trailing edge left positive)", "mach": "-", "CLa": "basic-vehicle lift of the same regime",
                  "beta": "rad (the 'beta' parts multiply sideslip in rad)",
                  "rates": "'p','r' parts multiply pb/2V, 'q' multiplies qc/2V"},
        "notes": [
            "Subsonic C_m,delta_a alpha^2 coefficient: K05 prints 92.660E-05 (typo, page image confirms); 2.660E-05 is used, as GHV_open and the C++ transcription do.",
            "Subsonic C_L,delta has the term -9.788E-05 M^2 alpha^2 twice and subsonic C_n,delta two delta^3 terms (1.1000e-07, 1.11e-07); both are in K05 itself and are kept.",
            "Hypersonic C_Y,beta leading term read as -2.9253e-01*M (the reading that reproduces NASA TM-102610 Fig. 11).",
            "Left-elevon increments are the right-elevon polynomials in the left deflection; for CY, Cl and Cn with the sign changed (K05).",
        ],
        "regimes": out,
    }
    with open(dst, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main(*sys.argv[1:3])
