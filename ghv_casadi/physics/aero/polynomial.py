"""Polynomial coefficient fits stored as data, evaluated as CasADi expressions.

A polynomial is a list of terms ``[coefficient, "factor^power factor ..."]``; the factors name the
arguments (``alpha``, ``mach``, ``delta``, ``CLa``).  Loading checks every term and names the file
and the key of any malformed one.
"""
import math

from ...errors import DataFileError

FACTORS = ("alpha", "mach", "delta", "CLa")


class Polynomial:
    """A sparse multivariate polynomial: sum_k c_k prod_j x_j^p_kj.

    Parameters
    ----------
    terms : list of (float, dict)
        Coefficient and ``{factor: power}`` of each term.
    """

    def __init__(self, terms):
        self.terms = tuple((float(c), dict(p)) for c, p in terms)

    @classmethod
    def from_data(cls, raw, path, key):
        """Parse ``[[c, "mach^2 alpha"], ...]`` as stored in a data file."""
        if not isinstance(raw, list) or not raw:
            raise DataFileError(path, key, "expected a non-empty list of [coefficient, monomial] terms")
        terms = []
        for i, term in enumerate(raw):
            where = f"{key}[{i}]"
            if not (isinstance(term, list) and len(term) == 2 and isinstance(term[1], str)):
                raise DataFileError(path, where, f"expected [coefficient, 'monomial'], got {term!r}")
            c = term[0]
            if isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c):
                raise DataFileError(path, where, f"coefficient must be a finite number, got {c!r}")
            powers = {}
            for factor in term[1].split():
                name, _, power = factor.partition("^")
                if name not in FACTORS:
                    raise DataFileError(path, where, f"unknown factor {name!r}; valid: {', '.join(FACTORS)}")
                if power and not power.isdigit():
                    raise DataFileError(path, where, f"power of {name!r} must be a positive integer")
                powers[name] = powers.get(name, 0) + (int(power) if power else 1)
            terms.append((float(c), powers))
        return cls(terms)

    def without_constant_in(self, name):
        """The polynomial minus its value at ``name = 0``: only the terms containing ``name``."""
        return Polynomial([(c, p) for c, p in self.terms if p.get(name, 0) > 0])

    def __call__(self, powers=None, **args):
        """Evaluate with keyword arguments (CasADi expressions or floats).

        ``powers`` may be a :class:`Powers` shared between polynomials with the same arguments,
        so that each power is formed once.
        """
        if powers is None:
            powers = Powers(args)
        elif args:
            powers = powers.bind(**args)
        total = 0.0
        for c, exps in self.terms:
            total = total + c * powers.monomial(exps) if exps else total + c
        return total


class Powers:
    """A cache of x^k for the named arguments, shared by the polynomials of one evaluation."""

    def __init__(self, args, parent=None):
        self.args, self.parent, self.cache, self.monomials = dict(args), parent, {}, {}

    def bind(self, **args):
        """A child cache with some arguments added or replaced; the rest stay shared."""
        return Powers(args, parent=self)

    def __call__(self, name, k):
        if name not in self.args:
            if self.parent is None:
                raise KeyError(f"polynomial argument {name!r} not given")
            return self.parent(name, k)
        key = (name, k)
        if key not in self.cache:
            self.cache[key] = self.args[name] if k == 1 else self(name, k - 1) * self.args[name]
        return self.cache[key]

    def monomial(self, exps):
        """prod x^k over ``exps`` ({name: k}), each distinct monomial formed once (from a shorter one)."""
        key = tuple(sorted(exps.items()))
        if key not in self.monomials:
            *head, (name, k) = key
            self.monomials[key] = self(name, k) if not head else self.monomial(dict(head)) * self(name, k)
        return self.monomials[key]
